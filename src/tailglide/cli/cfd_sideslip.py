"""``tailglide cfd run --dimension 3 --beta ...``: the full 3-D model in sideslip, its side force,
rolling and yawing moments, and the derivatives beside the vortex lattice's
(:mod:`tailglide.cfd.sideslip3d`)."""

from __future__ import annotations

from pathlib import Path

import typer


def sideslip3d(*, out: Path, tail, angles, betas, level: str, procs: int, speed: float, altitude: float, plate,
               rule, resume: bool, on_poll) -> None:
    from rich.console import Console
    from rich.table import Table

    from tailglide.cfd.case import Numerics
    from tailglide.cfd.sideslip3d import run_sideslip3d

    def progress(i, n, r, lat):
        lateral = (f", CY {lat['CY']:+.4f}, Cl {lat['Cl']:+.5f}, Cn {lat['Cn']:+.5f}" if lat else "")
        typer.echo(f"[{i + 1}/{n}] alpha = {r.alpha_deg:g} deg, beta = {betas[i % len(betas)]:g} deg: {r.status} "
                   f"after {r.iterations} iterations ({r.wall_time_s:.0f} s): CL {r.CL:.4f}, CD {r.CD:.5f}{lateral}")

    try:
        summary = run_sideslip3d(out, angles, betas, tail=tail, speed_m_s=speed, altitude_m=altitude, level=level,
                                 plate=plate, numerics=Numerics(n_procs=procs), rule=rule, resume=resume,
                                 progress=progress, on_poll=on_poll)
    except KeyboardInterrupt:
        typer.echo(f"stopped; the solver wrote its last iteration: run the same command with --resume to go on "
                   f"({out})", err=True)
        raise typer.Exit(code=130) from None
    console = Console(width=max(140, Console().width))
    table = Table(title="3-D RANS, full model: body axes about the reference point, on S = b c and b")
    for col in ("alpha [deg]", "beta [deg]", "status", "iter", "CL", "CD", "CY", "Cl", "Cn", "time [s]"):
        table.add_column(col, justify="right")
    for p in summary["points"]:
        table.add_row(f"{p['alpha_deg']:g}", f"{p['beta_deg']:g}", p["status"], str(p["iterations"]),
                      *(f"{p[k]:.4f}" for k in ("CL", "CD", "CY", "Cl", "Cn")), f"{p['wall_time_s']:.0f}")
    console.print(table)
    if summary["derivatives"]:
        deriv = Table(title="sideslip derivatives [1/rad]: 3-D RANS against the vortex lattice (tailglide.aero."
                            "lateral) about the same point")
        for col in ("alpha [deg]", "betas [deg]", "CY_beta RANS", "lattice", "Cl_beta RANS", "lattice",
                    "Cn_beta RANS", "lattice"):
            deriv.add_column(col, justify="right")
        for d in summary["derivatives"]:
            lat = summary["lattice"][f"{d['alpha_deg']:g}"]
            deriv.add_row(f"{d['alpha_deg']:g}", f"{d['beta_low_deg']:g} / {d['beta_high_deg']:g}",
                          *(f"{v:+.4f}" for k in ("CY_beta", "Cl_beta", "Cn_beta") for v in (d[k], lat[k])))
        console.print(deriv)
    typer.echo(f"mesh: {summary['mesh']['quality'].get('cells')} cells (full model); wrote {out / 'lateral.csv'}, "
               f"{out / 'derivatives.csv'}, {out / 'summary.json'}")
    if any(p["status"] != "converged" for p in summary["points"]):
        raise typer.Exit(code=1)

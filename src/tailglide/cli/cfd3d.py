"""The 3-D branch of ``tailglide cfd run | mesh | mesh-study`` (``--dimension 3``): half model of the
duct with side plates, snappyHexMesh, the same runner, convergence rule and table format as 2-D.

Everything is checked before anything is written: the angles (steady range), the level, the
plate (thinner than the sections' clearance), the output folder, the tools.
"""

from __future__ import annotations

import time
from pathlib import Path

import typer

from tailglide.cli.cfd_options import mesh_level
from tailglide.errors import ScenarioError

#: Steady RANS: the angles a 3-D run accepts [deg] (past stall the flow is unsteady).
ALPHA_RANGE_DEG = (-20.0, 20.0)


def check_dimension(dimension: int) -> int:
    if dimension not in (2, 3):
        raise ScenarioError(f"--dimension = {dimension!r}: allowed: 2 or 3")
    return dimension


def check_angles(angles: list[float]) -> list[float]:
    lo, hi = ALPHA_RANGE_DEG
    for a in angles:
        if not lo <= a <= hi:
            raise ScenarioError(f"--alpha: {a:g} deg: allowed for a steady 3-D RANS: {lo:g} to {hi:g} deg")
    return angles


def check_betas(betas: list[float]) -> list[float]:
    from tailglide.cfd.sideslip3d import BETA_RANGE_DEG

    lo, hi = BETA_RANGE_DEG
    for b in betas:
        if not lo <= b <= hi:
            raise ScenarioError(f"--beta: {b:g} deg: allowed for a steady 3-D RANS: {lo:g} to {hi:g} deg")
    return betas


def plate_for(tail, thickness_mm: float | None, edge: str | None, shape=None):
    """The side plate: ``--plate-thickness`` [mm] and ``--plate-edge`` where given, else the scenario's
    ``[shape] plate_thickness_m`` and ``plate_edge`` (``shape``, when there is one), else the default
    (0.025 c, round); checked against the tail, the error naming where the bad value came from."""
    from tailglide.cfd.geometry3d import check_plate, default_plate

    from_cli = thickness_mm is not None or edge is not None
    if thickness_mm is not None:
        thickness_m = thickness_mm * 1e-3
    else:
        thickness_m = None if shape is None else shape.plate_thickness_m
    if edge is None:
        edge = "round" if shape is None else shape.plate_edge
    try:
        plate = default_plate(tail, thickness_m, edge)
        check_plate(tail, plate)
    except ValueError as exc:
        where = "--plate-thickness / --plate-edge" if from_cli else "[shape] plate_thickness_m / plate_edge"
        raise ScenarioError(f"{where}: {exc}") from None
    return plate


class Progress:
    """A line on stderr every ``every_s`` seconds while the solver runs: iteration, CL and CD so far,
    the latest initial residuals, seconds per iteration and an upper bound on the time left."""

    def __init__(self, max_iterations: int, every_s: float = 10.0) -> None:
        self.max_iterations, self.every_s, self.last = max_iterations, every_s, 0.0
        self.first: dict = {}  # per angle: (iteration, elapsed_s) at the first poll of this run

    def seconds_per_iteration(self, alpha, iteration: float, elapsed_s: float) -> float:
        """Measured in this run (a resumed case's history starts runs earlier, so counting its
        iterations against this run's time would understate the cost)."""
        i0, e0 = self.first.setdefault(alpha, (iteration, elapsed_s))
        if iteration > i0:
            return (elapsed_s - e0) / (iteration - i0)
        return elapsed_s / max(iteration, 1)

    def __call__(self, alpha, iteration, hist, verdict, elapsed_s) -> None:
        if iteration <= 0:
            return
        per_it = self.seconds_per_iteration(alpha, iteration, elapsed_s)
        now = time.monotonic()
        if now - self.last < self.every_s:
            return
        self.last = now
        from tailglide.cfd.results import last_residuals

        case = Path(hist.get("case_dir", "")) if isinstance(hist, dict) else None
        res = last_residuals(case / "log.simpleFoam") if case else {}
        left = (self.max_iterations - iteration) * per_it
        shown = ", ".join(f"{k} {v:.1e}" for k, v in res.items() if k in ("Ux", "Uz", "p", "k", "omega"))
        typer.echo(f"alpha = {alpha:g} deg: iteration {iteration}, CL {hist['Cl'][-1]:.4f}, CD {hist['Cd'][-1]:.5f}"
                   f"{'; residuals ' + shown if shown else ''}; {per_it:.2f} s/iteration, at most "
                   f"{left / 60:.0f} min left", err=True)


def run3d(*, scenario, angles, out: Path, level: str, procs: int, speed, altitude, plate_thickness, plate_edge,
          rule, resume: bool, betas=None) -> None:
    """``tailglide cfd run --dimension 3`` (``betas``: the full model in sideslip, :func:`sideslip3d`)."""
    from tailglide.cfd.case import Numerics
    from tailglide.cfd.polar3d import run_polar3d
    from tailglide.cli.cfd_common import _print_points, _require_tools, _shape
    from tailglide.io.paths import check_output_dir

    mesh_level(level, 3)
    check_angles(angles)
    if betas is not None:
        check_betas(betas)
    sc, tail = _shape(scenario)
    plate = plate_for(tail, plate_thickness, plate_edge, sc.shape)
    _require_tools()
    check_output_dir(out, "--out", probe_name="summary.json")
    if betas is not None:
        from tailglide.cli.cfd_sideslip import sideslip3d

        return sideslip3d(out=out, tail=tail, angles=angles, betas=betas, level=level, procs=procs,
                          speed=speed or sc.deployment.speed_m_s,
                          altitude=altitude if altitude is not None else sc.deployment.altitude_m, plate=plate,
                          rule=rule, resume=resume, on_poll=Progress(rule.max_iterations))

    def progress(i, n, r):
        typer.echo(f"[{i + 1}/{n}] alpha = {r.alpha_deg:g} deg: {r.status} after {r.iterations} iterations "
                   f"({r.wall_time_s:.0f} s): CL {r.CL:.4f}, CD {r.CD:.5f}, Cm {r.Cm:.4f}")

    try:
        polar = run_polar3d(out, angles, tail=tail, speed_m_s=speed or sc.deployment.speed_m_s,
                            altitude_m=altitude if altitude is not None else sc.deployment.altitude_m, level=level,
                            plate=plate, numerics=Numerics(n_procs=procs), rule=rule, resume=resume,
                            progress=progress, on_poll=Progress(rule.max_iterations))
    except KeyboardInterrupt:
        typer.echo(f"stopped; the solver wrote its last iteration: run the same command with --resume to go on "
                   f"({out})", err=True)
        raise typer.Exit(code=130) from None
    typer.echo(f"mesh: {polar.mesh.summary()}")
    _print_points(polar.results, title="3-D RANS, whole tail on S = b c (half model; total = sum of elements)")
    typer.echo(f"wrote {out / 'table.csv'} ({len(polar.converged)} of {len(polar.results)} points), "
               f"{out / 'points.csv'}, {out / 'summary.json'}")
    if len(polar.converged) < len(polar.results):
        raise typer.Exit(code=1)


def mesh3d(*, scenario, out: Path, level: str, speed, altitude, y_plus: float, plate_thickness, plate_edge) -> None:
    """``tailglide cfd mesh --dimension 3``."""
    from tailglide.cfd.case import Freestream
    from tailglide.cfd.snappy import SnappySpec, build_mesh3d
    from tailglide.cli.cfd_common import _require_tools, _shape
    from tailglide.io.paths import check_output_dir

    mesh_level(level, 3)
    sc, tail = _shape(scenario)
    plate = plate_for(tail, plate_thickness, plate_edge, sc.shape)
    _require_tools()
    check_output_dir(out, "--out", probe_name="mesh.json")
    fs = Freestream.from_flight(speed or sc.deployment.speed_m_s,
                                altitude if altitude is not None else sc.deployment.altitude_m, 0.0, tail.chord_m)
    report = build_mesh3d(out, tail, SnappySpec(reynolds=fs.reynolds, level=level, y_plus=y_plus), plate)
    typer.echo(f"{out}: {report.summary()}")


def _print_study(result: dict, title: str) -> None:
    from rich.console import Console
    from rich.table import Table

    from tailglide.cfd.study import COLUMNS
    from tailglide.cfd.study3d import LEVEL_COLUMNS

    console = Console(width=max(240, Console().width))
    levels = Table(title="3-D mesh levels")
    for col in LEVEL_COLUMNS:
        levels.add_column(col, justify="right")
    for row in result["levels"]:
        levels.add_row(*(f"{v:.4g}" if isinstance(v, float) else str(v) for v in (row[c] for c in LEVEL_COLUMNS)))
    console.print(levels)
    if result["rows"]:
        table = Table(title=title)
        for col in COLUMNS:
            table.add_column(col, justify="right")
        for row in result["rows"]:
            table.add_row(*row)
        console.print(table)


def study3d(*, out: Path, alpha: float, speed: float, altitude: float, procs: int, levels: str, plate_thickness,
            plate_edge, rule, resume: bool, summary: bool, data_dir) -> None:
    """``tailglide cfd mesh-study --dimension 3`` (``--summary``: only read the finished levels)."""
    from tailglide.cfd.study3d import STUDY_LEVELS, run_mesh_study3d, summarize_study3d
    from tailglide.cli.cfd_common import _require_tools
    from tailglide.geometry import DuctedTail
    from tailglide.io.paths import check_output_dir

    names = [v.strip() for v in levels.split(",") if v.strip()]
    for name in names:
        mesh_level(name, 3)
    if not names:
        raise ScenarioError(f"--levels = {levels!r}: allowed: a comma list of mesh levels")
    check_angles([alpha])
    tail = DuctedTail()
    plate = plate_for(tail, plate_thickness, plate_edge)
    title = (f"3-D mesh study, alpha = {alpha:g} deg, {speed:g} m/s, {altitude:g} m: whole tail on S = b c beside "
             "the paper's Table 4 (3-D Fluent on S = b c)")
    if summary:
        if data_dir is not None:
            check_output_dir(data_dir, "--data-dir", probe_name="mesh_levels.csv")
        result = summarize_study3d(out, levels=STUDY_LEVELS, data_dir=data_dir)
        _print_study(result, title)
        typer.echo(f"wrote {Path(data_dir or out) / 'mesh_levels.csv'}"
                   + (f", {Path(data_dir or out) / 'mesh_study.csv'}" if result["rows"] else
                      " (mesh_study.csv needs all three levels converged)"))
        return
    from tailglide.cfd.case import Numerics

    _require_tools()
    check_output_dir(out, "--out", probe_name="mesh_levels.csv")
    try:
        result = run_mesh_study3d(out, tail=tail, alpha_deg=alpha, speed_m_s=speed, altitude_m=altitude, plate=plate,
                                  levels=names, numerics=Numerics(n_procs=procs), rule=rule, resume=resume,
                                  progress=lambda lvl, r, p: typer.echo(f"{lvl}: {p.mesh.summary()}; {r.status}, "
                                                                        f"CL {r.CL:.4f}, CD {r.CD:.5f}"),
                                  on_poll=Progress(rule.max_iterations, every_s=60.0))
    except KeyboardInterrupt:
        typer.echo(f"stopped; run the same command with --resume to go on ({out})", err=True)
        raise typer.Exit(code=130) from None
    _print_study(result, title)
    typer.echo(f"wrote {out / 'mesh_levels.csv'}" + (f", {out / 'mesh_study.csv'}" if result["rows"] else ""))


def fields3d(summary: dict, wanted) -> None:
    """``tailglide cfd fields`` of a 3-D polar: POLAR_DIR/alpha_*/fields3d.png per converged point."""
    from tailglide.geometry import DuctedTail
    from tailglide.plots.cfd3d import fields_figure

    tail = DuctedTail(**summary["geometry"]["tail"])
    speed = float(summary["freestream"]["speed_m_s"])
    done = 0
    for point in summary["points"]:
        if point["status"] != "converged" or (wanted is not None and round(point["alpha_deg"], 6) not in wanted):
            continue
        case = Path(point["case_dir"])
        png = fields_figure(case, case / "fields3d.png", tail, speed_m_s=speed, alpha_deg=float(point["alpha_deg"]),
                            title=f"3-D RANS, alpha = {point['alpha_deg']:g} deg, L1 = {tail.gap_chords:.3g} c, "
                                  f"L2 = {tail.stagger_chords:.3g} c, Re = {point['reynolds']:.3g}")
        typer.echo(f"wrote {png}")
        done += 1
    if done == 0:
        raise ValueError("no converged 3-D case matches --alpha")

"""Command line: ``tailglide simulate | sweep | aero | montecarlo | optimize | surrogate | cfd | gui``.

User errors (bad scenario, bad table) print one clear message and exit with code 2, never a
traceback.
"""

from __future__ import annotations

import functools
import math
import sys
from pathlib import Path
from typing import Optional

import typer

from tailglide.errors import TailglideError

app = typer.Typer(add_completion=False, no_args_is_help=True, help="Design and simulation of a gliding tail decoy.")


def _user_errors(func):
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except TailglideError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(code=2) from None

    return wrapper


def _scenario(path: Optional[Path]):
    from tailglide.config import Scenario, load_scenario

    return Scenario(name="paper_baseline") if path is None else load_scenario(path)


ScenarioArg = typer.Argument(None, help="Scenario TOML file; omitted: the paper's baseline (built-in defaults).")


@app.command()
@_user_errors
def simulate(
    scenario: Optional[Path] = ScenarioArg,
    out: Path = typer.Option(Path("results"), "--out", "-o", help="Directory for trajectory.nc, .csv and .png."),
    plot: bool = typer.Option(True, help="Write trajectory.png."),
) -> None:
    """Fly one trajectory and write trajectory.nc, trajectory.csv and trajectory.png."""
    from tailglide.io import save_csv, save_figure, save_netcdf
    from tailglide.simulate import simulate as run

    sc = _scenario(scenario)
    ds = run(sc)
    save_netcdf(ds, out / "trajectory.nc")
    save_csv(ds, out / "trajectory.csv")
    if plot:
        from tailglide.plots import trajectory_figure

        dep = sc.deployment
        fig = trajectory_figure([ds], [f"V1 = {dep.speed_m_s:g} m/s, posture {dep.posture_deg:g} deg"], title=sc.name)
        save_figure(fig, out / "trajectory.png", dpi=110)
    a = ds.attrs
    typer.echo(_summary(sc, a))
    typer.echo(f"wrote {out / 'trajectory.nc'}, {out / 'trajectory.csv'}" + (f", {out / 'trajectory.png'}" if plot else ""))


def _summary(sc, a) -> str:
    yes = {1: "yes", 0: "NO"}
    lines = [
        f"scenario            {sc.name}",
        f"aerodynamics        {a['aero_source']}",
        f"crossing time T_b   {a['crossing_time_s']:.3f} s",
        f"range at T_b        {a['range_at_crossing_m']:.1f} m   (zone chord {a['chord_length_m']:.1f} m)",
        f"altitude at T_b     {a['height_at_crossing_m']:.1f} m   (released at {sc.deployment.altitude_m:g} m)",
        f"minimum speed       {a['min_airspeed_m_s']:.2f} m/s",
        f"above ground        {yes[a['above_ground']]}",
        f"inside zone chord   {yes[a['inside_chord']]}",
        f"not above release   {yes[a['below_release']]}",
        f"largest |alpha|     {a['alpha_max_deg']:.2f} deg",
    ]
    lo, hi = a["table_alpha_range_deg"]
    if a["alpha_max_deg"] > min(abs(lo), hi):  # |alpha| only: either end may have been passed
        lines.append(f"warning: |alpha| reached {a['alpha_max_deg']:.2f} deg, beyond an end of the table range "
                     f"[{lo:g}, {hi:g}] deg; coefficients there were clamped")
    return "\n".join(lines)


def _number_list(text: str, option: str, field: str, unit: str) -> list[float]:
    """Comma-separated numbers for ``Deployment.<field>``, each checked against that field's bounds."""
    from pydantic import ValidationError

    from tailglide.config.scenario import Deployment
    from tailglide.errors import ScenarioError

    limits = [f"{sym} {getattr(m, k):g}" for m in Deployment.model_fields[field].metadata
              for k, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")) if getattr(m, k, None) is not None]
    allowed = f"allowed: distinct comma-separated numbers, each {' and '.join(limits)} {unit}"
    values = []
    for item in text.split(","):
        try:
            value = float(item)
            Deployment(**{field: value})
        except (ValueError, ValidationError):  # not a number, NaN, inf or out of bounds
            raise ScenarioError(f"{option} = {text!r}: {item.strip()!r} is not allowed; {allowed}") from None
        if value in values:
            raise ScenarioError(f"{option} = {text!r}: {item.strip()!r} is given twice; {allowed}")
        values.append(value)
    return values


@app.command()
@_user_errors
def sweep(
    scenario: Optional[Path] = ScenarioArg,
    out: Path = typer.Option(Path("results/sweep"), "--out", "-o", help="Directory: one folder per study and comparison.md."),
    study: str = typer.Option("all", help="Which study: all, posture, speed4 or speed8."),
    postures: Optional[str] = typer.Option(None, help='Posture angles of the posture study in deg, e.g. "-8,-4,0" (default: -8,-4,0,4,8,12).'),
    speeds: Optional[str] = typer.Option(None, help='Release speeds of the speed studies in m/s, e.g. "30,50,80" (default: 30,40,...,80).'),
) -> None:
    """The paper's deployment study (Section 4.2, Figures 6-8): posture and release-speed sweeps.

    Each study flies as one batch and writes DIR/<study>/sweep.nc, summary.csv and figure.png.

    DIR/comparison.md sets our numbers beside the paper's quoted figures.

    All but the release speed and posture (shape, mass, aerodynamics, altitude, solver) come from the scenario.
    """
    import numpy as np
    from rich.console import Console
    from rich.markup import escape
    from rich.progress import Progress
    from rich.table import Table

    from tailglide import sweep as sw
    from tailglide.errors import ScenarioError
    from tailglide.io import write_atomic

    if study not in ("all",) + sw.STUDY_NAMES:
        raise ScenarioError(f"--study = {study!r}: allowed: all, {', '.join(sw.STUDY_NAMES)}")
    studies = sw.paper_studies(
        _number_list(postures, "--postures", "posture_deg", "deg") if postures is not None else None,
        _number_list(speeds, "--speeds", "speed_m_s", "m/s") if speeds is not None else None,
    )
    names = sw.STUDY_NAMES if study == "all" else (study,)
    for given, option, used_by in ((postures, "--postures", "posture"), (speeds, "--speeds", "speed")):
        if given is not None and not any(n.startswith(used_by) for n in names):
            typer.echo(f"note: {option} applies to the {used_by} studies only; ignored for --study {study}", err=True)
    sc = _scenario(scenario)
    console = Console()
    results, written = {}, []
    with Progress(console=console, transient=True) as progress:
        task = progress.add_task("deployment study", total=len(names))
        for name in names:
            progress.update(task, description=f"{name}: {len(studies[name].cases)} cases")
            results[name] = sw.run_study(sc, studies[name])
            written += sw.write_study(results[name], out / name)
            progress.advance(task)
    comparison = out / "comparison.md"
    text = sw.comparison_markdown(results, sc)
    written.append(write_atomic(comparison, lambda tmp: tmp.write_text(text)))
    for name, ds in results.items():
        table = Table(title=escape(f"{name}: {ds.attrs['study_title']}"), title_justify="left")
        for col in ("case", "range at T_b [m]", "altitude at T_b [m]", "min V_x [m/s]", "turned back", "above ground", "inside chord"):
            table.add_column(escape(col), justify="left" if col == "case" else "right")
        for i, label in enumerate(ds["label"].values):
            v = {k: ds[k].values[i] for k in ("range_at_crossing_m", "height_at_crossing_m", "min_vx_m_s", "turn_back_time_s",
                                              "above_ground", "inside_chord")}
            table.add_row(escape(str(label)), f"{v['range_at_crossing_m']:.1f}", f"{v['height_at_crossing_m']:.1f}", f"{v['min_vx_m_s']:.1f}",
                          "no" if np.isnan(v["turn_back_time_s"]) else f"at {v['turn_back_time_s']:.2f} s",
                          "yes" if v["above_ground"] else "NO", "yes" if v["inside_chord"] else "NO")
        console.print(table)
    a = next(iter(results.values())).attrs
    console.print(f"{a['mass_properties_note']}: cg x = {a['cg_x_m'] * 1e3:.2f} mm, I_y = {a['iy_kg_m2']:.4f} kg m^2, "
                  f"Cm_q = {a['cmq_per_rad']:.3f} /rad; T_b = {a['crossing_time_s']:.3f} s", highlight=False, markup=False)
    rows = sw.comparison_rows(results)
    agree = sum(r[4].startswith("agrees") for r in rows)
    console.print(f"against the paper: {agree} of {len(rows)} quoted figures agree (see {comparison})", highlight=False, markup=False)
    typer.echo("wrote " + ", ".join(str(p) for p in written))


@app.command()
@_user_errors
def aero(
    scenario: Optional[Path] = ScenarioArg,
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Write the table (.csv or .nc)."),
    span_model: Optional[str] = typer.Option(None, help="Override aero.span_model: 3d or 2d."),
    alpha_deg: float = typer.Option(8.0, help="Print the coefficients at this angle of attack [deg]."),
) -> None:
    """Build (or load) the scenario's aerodynamic table and print it at one angle."""
    from tailglide.atmosphere import standard_atmosphere
    from tailglide.flight import resolve_aero

    sc = _scenario(scenario)
    if span_model is not None:
        from tailglide.errors import ScenarioError

        if span_model not in ("3d", "2d"):
            raise ScenarioError(f"--span-model = {span_model!r}: allowed: '3d' or '2d'")
        sc = sc.replace(aero={"span_model": span_model})
    table, x_np, cg = resolve_aero(sc)
    dep = sc.deployment
    air = standard_atmosphere(dep.altitude_m)
    re = float(air.density_kg_m3 * dep.speed_m_s * sc.shape.chord_m / air.dynamic_viscosity_pa_s)
    cl, cd, cm = (float(c[0]) for c in table.coefficients([math.radians(alpha_deg)], [re] if table.log10_reynolds.size > 1 else None))
    typer.echo(f"source            {table.source}")
    typer.echo(f"reference area    {table.reference_area_m2:g} m^2, chord {table.reference_chord_m:g} m")
    typer.echo(f"at alpha = {alpha_deg:g} deg, Re = {re:.3g}:  CL = {cl:.4f}  CD = {cd:.4f}  Cm = {cm:.4f}")
    typer.echo(f"neutral point     x = {x_np:.4f} m; cg = ({cg[0]:.4f}, {cg[1]:.4f}) m; Cm_q = {table.cmq_per_rad:.3f} /rad")
    if out is not None:
        from tailglide.aero.loader import save_table_csv, save_table_netcdf

        (save_table_netcdf if out.suffix == ".nc" else save_table_csv)(table, out)
        typer.echo(f"wrote {out}")


@app.command()
@_user_errors
def gui(scenario: Optional[Path] = ScenarioArg) -> None:
    """Open the desktop application (forms, runs, figures, files) on the scenario.

    Needs the 'gui' extra: pip install "tailglide[gui]".
    """
    if scenario is not None:
        _scenario(scenario)  # a bad file is reported here, as by the other commands
    try:
        import PySide6.QtWidgets  # noqa: F401

        from tailglide.gui.app import main as gui_main
    except ImportError as exc:
        typer.echo(f"error: the desktop application needs PySide6 ({exc}); install it with: pip install \"tailglide[gui]\"", err=True)
        raise typer.Exit(code=2) from None
    raise typer.Exit(code=gui_main(scenario))


@app.command()
@_user_errors
def montecarlo(
    scenario: Optional[Path] = ScenarioArg,
    n: int = typer.Option(1000, "-n", "--samples", help="Number of flights."),
    out: Path = typer.Option(Path("results/montecarlo"), "--out", "-o", help="Directory for montecarlo.nc, statistics.json, figures."),
    chunk_size: int = typer.Option(2000, help="Flights per chunk: one compiled batch, one file in DIR/chunks."),
    workers: int = typer.Option(1, help="Processes of the local Dask cluster: one Dask thread and cores/workers numba threads each."),
    scheduler: Optional[str] = typer.Option(None, help="Address of a running Dask scheduler (tcp://host:port), or 'inprocess'."),
    resume: bool = typer.Option(False, "--resume", help="Continue the campaign in DIR from its finished chunks."),
    output_interval: float = typer.Option(0.2, help="Interval of the stored trajectories, in seconds."),
    keep_chunks: bool = typer.Option(False, "--keep-chunks", help="Keep DIR/chunks after montecarlo.nc is written."),
    plot: bool = typer.Option(True, help="Write dispersion.png and footprint.png."),
) -> None:
    """Monte Carlo campaign over the scenario's deviations: N flights, in chunks, on Dask workers.

    Writes DIR/montecarlo.nc and DIR/statistics.json (and the figures); an interrupted run keeps
    its finished chunks in DIR/chunks and continues with --resume.
    """
    import time

    from rich.console import Console

    from tailglide import montecarlo as mc
    from tailglide.statistics import statistics_table, summarize

    sc = _scenario(scenario)
    t0, flown = time.perf_counter(), []
    try:
        ds = mc.run_campaign(sc, n, out_dir=out, chunk_size=chunk_size, workers=workers, scheduler=scheduler, resume=resume,
                             output_interval_s=output_interval, keep_chunks=keep_chunks, progress=True,
                             on_chunk=lambda start, stop: flown.append(stop - start))
    except KeyboardInterrupt:
        typer.echo(f"interrupted: finished chunks are kept in {out / 'chunks'}; run again with --resume to continue", err=True)
        raise typer.Exit(code=130) from None
    except mc.CampaignIncomplete as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=1) from None
    elapsed = time.perf_counter() - t0
    written = [out / "montecarlo.nc", out / "statistics.json"]
    if plot:
        from tailglide.io import save_figure
        from tailglide.plots import dispersion_figure, footprint_figure

        written.append(save_figure(dispersion_figure(ds), out / "dispersion.png", dpi=100))
        written.append(save_figure(footprint_figure(ds), out / "footprint.png", dpi=100))
    console = Console()
    console.print(statistics_table(summarize(ds), title=f"{sc.name}: {ds.sizes['sample']:,} Monte Carlo flights"))
    new = sum(flown)
    steps = new * math.ceil(ds.attrs["t_end_s"] / ds.attrs["dt_s"] - 1e-9)
    typer.echo(f"{new:,} flights flown in {elapsed:.1f} s ({steps / elapsed / 1e6:.2f} M sample-steps/s, end to end)"
               + (f"; {ds.sizes['sample'] - new:,} from the earlier run" if new < ds.sizes["sample"] else ""))
    typer.echo("wrote " + ", ".join(str(p) for p in written))


def _add_cfd() -> None:
    from tailglide.aero.cfd.cli_commands import cfd_app

    app.add_typer(cfd_app, name="cfd", help="2-D RANS polars with OpenFOAM (gmsh meshes): run, mesh, mesh-study, fields.")


def _add_optimize() -> None:
    from tailglide.optimize.cli_commands import optimize_command, surrogate_command

    app.command("optimize")(_user_errors(optimize_command))
    app.command("surrogate")(_user_errors(surrogate_command))


_add_cfd()
_add_optimize()


def main() -> None:  # pragma: no cover - console entry point
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

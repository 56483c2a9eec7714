"""``tailglide optimize`` and ``tailglide surrogate`` (registered by :mod:`tailglide.cli`)."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Optional

import numpy as np
import typer

from tailglide.cli.app import Number, count, numbers
from tailglide.geometry.tail import PAPER_OPTIMUM_C

ScenarioArg = typer.Argument(None, help="Scenario TOML file ([optimize] section); omitted: the built-in defaults.")
MIN_TRAINING_SAMPLES = 6  #: a Kriging fit with a linear trend in 4 inputs needs more samples than its 5 terms
PAPER_GAIN = 0.042  #: range gain of the paper's optimisation (Section 4.3)
_LABELS = {"l1_c": "L1 [c]", "l2_c": "L2 [c]", "speed_m_s": "V1 [m/s]", "posture_deg": "theta0 [deg]"}


def _scenario(path: Optional[Path]):
    from tailglide.cli.app import scenario_or_default

    return scenario_or_default(path, default_name="default")


@numbers(workers=count())
def optimize_command(
    scenario: Optional[Path] = ScenarioArg,
    out: Path = typer.Option(Path("results/optimize"), "--out", "-o", help="Directory for the results and figures."),
    method: Optional[str] = typer.Option(None, help="Override optimize.method: grid, de or both."),
    resume: bool = typer.Option(False, "--resume", help="Continue the optimisation in DIR from its evaluations."),
    workers: int = typer.Option(2, help="Processes of the local Dask cluster."),
    scheduler: Optional[str] = typer.Option(
        None, help="Address of a running Dask scheduler (tcp://host:port), or 'inprocess'."),
    plot: bool = typer.Option(
        True, help="Write range_map.png, trajectory_before_after.png, coefficients_before_after.png."),
) -> None:
    """Optimise the tail's shape (and release) for range under eq 5 (paper's Sections 3.4 and 4.3).

    Writes DIR/optimization.json, evaluations.nc, range_map.nc, optimum.toml, summary.md and the
    figures; an interrupted run continues with --resume.
    """
    from tailglide.errors import ScenarioError
    from tailglide.studies.optimize.run import run_optimization

    sc = _scenario(scenario)
    if method is not None:
        if method not in ("grid", "de", "both"):
            raise ScenarioError(f"--method = {method!r}: allowed: 'grid', 'de' or 'both'")
        sc = sc.replace(optimize={"method": method})
    from tailglide.cli.progress import ctrl_c_cancels, progress_bar
    from tailglide.cluster import SchedulerLost
    from tailglide.io.paths import check_output_dir
    from tailglide.progress import Cancelled

    check_output_dir(out, "--out", probe_name="coefficients_before_after.png")
    t0 = time.perf_counter()
    try:
        with ctrl_c_cancels() as cancelled, progress_bar("optimisation") as progress:
            summary = run_optimization(sc, out_dir=out, resume=resume, scheduler=scheduler, workers=workers,
                                       progress=progress, cancelled=cancelled)
    except (KeyboardInterrupt, Cancelled):
        typer.echo(f"interrupted: the designs flown are kept in {out / 'evaluations_*.nc'}; run again with --resume",
                   err=True)
        raise typer.Exit(code=130) from None
    except SchedulerLost as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=1) from None
    elapsed = time.perf_counter() - t0
    text = summary_markdown(summary)
    from tailglide.io import save_text

    written = [out / "optimization.json", *sorted(out.glob("evaluations_*.nc")), *sorted(out.glob("surrogate_*.nc")),
               out / "range_map.nc"]
    written.append(save_text(out / "summary.md", text))
    if "best" in summary:
        written.append(out / "optimum.toml")
        if plot:
            written += write_figures(sc, summary, out)
    typer.echo(text)
    on_surrogate = f"{summary['designs_flown']} on surrogates, " if summary["designs_flown"] else ""
    typer.echo(f"designs flown: {on_surrogate}{summary['designs_flown_own_source']} with {summary['own_source']}; "
               f"{elapsed:.1f} s")
    typer.echo("wrote " + ", ".join(str(p) for p in written))
    if "best" not in summary:
        typer.echo("error: no design met every constraint (see summary.md)", err=True)
        raise typer.Exit(code=1)


def summary_markdown(summary: dict) -> str:
    """The Table 3 analogue: baseline, each method's optimum (search and re-check), the paper's."""
    names = summary["variables"]
    head = ("| design | " + " | ".join(_LABELS[n] for n in names)
            + " | objective, search [m] | objective, re-flown [m] | range [m] | height at T_b [m] | feasible |")
    lines = [head, "|" + "---|" * (len(names) + 6)]

    def row(label, x, search, checked):
        cells = [f"{v:.4g}" for v in x]
        chk = checked or {}
        return (f"| {label} | " + " | ".join(cells)
                + f" | {_num(search)} | {_num(chk.get('objective'))} | {_num(chk.get('range_m'))} | "
                f"{_num(chk.get('height_m'))} | {'yes' if chk.get('feasible') else 'NO' if chk else '—'} |")

    b = summary["baseline"]
    lines.append(row("before (scenario's shape)", b["x"], None, b))
    for method, e in summary["methods"].items():
        name = {"grid": "paper's grid method", "de": "differential evolution"}[method]
        if e["recheck_x"] is None:
            lines.append(row(f"{name}: no feasible design", e["search_x"] or [float("nan")] * len(names),
                             e["search_objective"], None))
            continue
        first = e["recheck_rank"] == 0
        note = "" if first else f" (its #{e['recheck_rank'] + 1} candidate: the best failed the re-check)"
        lines.append(row(f"{name}{note}", e["recheck_x"], e["search_objective"] if first else None, e["recheck"]))
    p = summary.get("paper_optimum")
    if p is not None:
        lines.append(row("paper's optimum (Table 3), flown here", p["x"], None, p))
    lines.append("")
    lines.append(f"Objective: {summary['objective']}; searched on: {summary['search_source']}; "
                 f"re-flown with: {summary['own_source']}.")
    if "best" in summary:
        best = summary["best"]
        lines.append(f"Gain of the optimum ({best['method']}) over the scenario's shape: {100 * best['gain']:+.1f} % "
                     f"(paper: {100 * PAPER_GAIN:+.1f} % with L1 = {PAPER_OPTIMUM_C[0]} c, "
                     f"L2 = {PAPER_OPTIMUM_C[1]} c).")
    for method, e in summary["methods"].items():
        lines.append(f"{method}: {e['message']}; {e['evaluations']} evaluations.")
    if len(summary["rounds"]) > 1 or summary["search_source"] != summary["own_source"]:
        lines.append("")
        lines.append("| search round | designs | "
                     + " | ".join(f"{m}: search / re-flown [m]" for m in summary["methods"]) + " |")
        lines.append("|---|---|" + "---|" * len(summary["methods"]))
        for r in summary["rounds"]:
            cells = [f"{_num(r['search_objective'][m])} / {_num(r['recheck_objective'][m])}"
                     for m in summary["methods"]]
            lines.append(f"| {r['round']} ({r['search_source']}) | {r['designs']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _num(v) -> str:
    return "—" if v is None else f"{v:.1f}"


def write_figures(sc, summary: dict, out: Path) -> list[Path]:
    """Range map, trajectories and coefficients before and after (scenario's own source)."""
    from tailglide.config import load_scenario
    from tailglide.flight.setup import prepare, release_reynolds
    from tailglide.io import load_netcdf, save_figure
    from tailglide.plots.optimize import comparison_figures, range_map_figure
    from tailglide.studies.simulate import simulate

    points = {"before": tuple(summary["baseline"]["x"][:2])}
    for method, e in summary["methods"].items():
        if e["recheck_x"] is not None:
            points[f"{method} optimum"] = tuple(e["recheck_x"][:2])
    written = [save_figure(range_map_figure(load_netcdf(out / "range_map.nc"), points), out / "range_map.png", dpi=110)]
    after = load_scenario(out / "optimum.toml")
    b = summary["best"]["x"]
    labels = (f"before: L1 = {sc.shape.l1_c:.3g} c, L2 = {sc.shape.l2_c:.3g} c",
              f"after: L1 = {b[0]:.3g} c, L2 = {b[1]:.3g} c")
    tables = [(s.table.with_moment_reference(np.asarray(s.cg_m))) for s in (prepare(sc), prepare(after))]
    traj, coef = comparison_figures(simulate(sc), simulate(after), *tables, release_reynolds(sc), labels)
    written.append(save_figure(traj, out / "trajectory_before_after.png", dpi=100))
    written.append(save_figure(coef, out / "coefficients_before_after.png", dpi=100))
    return written


@numbers(shapes=count(1, 100_000), flow_points=count(1, 1000), seed=Number(0, 2**32 - 1, integer=True))
def surrogate_command(
    scenario: Optional[Path] = ScenarioArg,
    out: Path = typer.Option(Path("results/surrogate.nc"), "--out", "-o", help="Surrogate file to write (NetCDF)."),
    shapes: int = typer.Option(60, help="Shapes of the Latin hypercube over the [optimize] bounds of L1 and L2."),
    flow_points: int = typer.Option(8, help="Flow conditions (alpha, V, H) per shape."),
    method: str = typer.Option("KRG", help="SMT model: KRG or KPLS."),
    seed: int = typer.Option(0, help="Seed of the design of experiments."),
) -> None:
    """Fit a Kriging surrogate of the built-in model over the scenario's [optimize] bounds.

    The flow ranges cover the flight (tailglide.studies.optimize.infill.surrogate_bounds); the file is used
    with [aero] source = "surrogate", surrogate = FILE.
    """
    from rich.console import Console
    from rich.progress import Progress

    from tailglide.errors import ScenarioError
    from tailglide.io.paths import check_output_file
    from tailglide.studies.optimize.infill import surrogate_bounds
    from tailglide.surrogate import doe
    from tailglide.surrogate.kriging import KrigingSurrogate

    sc = _scenario(scenario)
    if method not in ("KRG", "KPLS"):
        raise ScenarioError(f"--method = {method!r}: allowed: 'KRG' or 'KPLS'")
    folds = min(5, shapes)  # KrigingSurrogate.fit cross-validates in 5 folds by shape
    train_shapes = shapes - -(-shapes // folds)
    if train_shapes < 3 or train_shapes * flow_points < MIN_TRAINING_SAMPLES:
        raise ScenarioError(f"--shapes = {shapes}, --flow-points = {flow_points}: {train_shapes} shapes, "
                            f"{train_shapes * flow_points} samples would train each cross-validation fold; allowed: at "
                            f"least 3 shapes (--shapes >= 4) and {MIN_TRAINING_SAMPLES} samples (the linear trend "
                            "over L1, L2, alpha and Re has 5 terms)")
    check_output_file(out, "--out", suffixes=(".nc",))
    bounds = surrogate_bounds(sc)
    design = doe.latin_hypercube(bounds, shapes, flow_points=flow_points, seed=seed)
    s = sc.shape
    builtin = doe.builtin_source(**sc.aero.builtin_options())
    console = Console(stderr=True)
    with Progress(console=console, transient=True) as progress:
        task = progress.add_task("built-in model, shape by shape", total=shapes)

        def source(tail):
            table = builtin(tail)
            progress.advance(task)
            return table

        source.name = getattr(builtin, "name", "built-in model")
        samples = doe.evaluate(design, source, airfoil=s.airfoil, chord_m=s.chord_m, span_m=s.span_m)
    with console.status(f"fitting Kriging ({method}) to {samples.sizes['sample']} samples and cross-validating"):
        try:
            model = KrigingSurrogate.fit(samples, method=method, seed=seed)
        except Exception as exc:  # SMT raises bare Exception for an ill-posed fit
            if type(exc) is not Exception:
                raise
            from tailglide.errors import AeroDataError

            raise AeroDataError(f"the Kriging fit of {samples.sizes['sample']} samples failed (SMT: {exc}); allowed: "
                                "more --shapes or --flow-points") from None
    model.save(out)
    typer.echo("bounds: " + json.dumps(json.loads(bounds.to_json())))
    typer.echo(f"wrote {out}")

"""``tailglide cfd campaign | mfk``: designs of experiments as CFD campaigns, and the multi-fidelity
surrogate built on them (registered on :data:`tailglide.cli.cfd.cfd_app`)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from tailglide.cli import cfd as _cfd
from tailglide.cli.app import Number, count, numbers
from tailglide.cli.cfd_options import (
    ALTITUDE,
    DIMENSION,
    FARFIELD,
    ITERATIONS,
    PROCS,
    SEED,
    TOLERANCE,
    angle_list,
    number_pair,
    shape_list,
)
from tailglide.errors import ScenarioError


@_cfd.cfd_app.command("campaign")
@_cfd._user_errors
@numbers(lhs=count(1, 100_000), grid=count(1, 30), flow_points=count(1, 1000), altitude=ALTITUDE, seed=SEED,
         farfield=FARFIELD, procs=PROCS, max_iter=ITERATIONS, tolerance=TOLERANCE, window=ITERATIONS,
         workers=count(1, 1024), dimension=DIMENSION, plate_thickness=_cfd.PLATE_MM)
def campaign_command(
    scenario: Optional[Path] = typer.Argument(
        None, help="Scenario TOML: its [shape] airfoil, chord_m, span_m and (3-D) plate_thickness_m, plate_edge; "
        "omitted: the paper's baseline."),
    out: Path = typer.Option(
        ..., "--out", "-o", help="Campaign directory (manifest, one folder per shape and case, samples.nc)."),
    shapes: Optional[str] = typer.Option(
        None, "--shapes", help="Explicit shapes 'L1,L2;L1,L2' [chords], each at every --alpha and --speed."),
    alpha: str = typer.Option("0:12:4", "--alpha", help="Angles [deg] for --shapes: '0,4,8' or start:stop:step."),
    speed: str = typer.Option("60", "--speed", help="Airspeeds [m/s] for --shapes: '40,60'."),
    lhs: Optional[int] = typer.Option(
        None, "--lhs", help="Latin hypercube of this many shapes over --l1 x --l2 (tailglide.surrogate.doe)."),
    grid: Optional[int] = typer.Option(
        None, "--full-grid", help="Full grid: each of L1, L2, alpha, V cut into this many equal parts."),
    flow_points: int = typer.Option(3, "--flow-points", help="Conditions (alpha, V) per shape of --lhs."),
    l1: str = typer.Option("0.3,1.2", "--l1", help="L1 / c bounds lo,hi for --lhs / --full-grid."),
    l2: str = typer.Option("-1.0,1.0", "--l2", help="L2 / c bounds lo,hi for --lhs / --full-grid."),
    alpha_bounds: str = typer.Option(
        "-4,12", "--alpha-bounds", help="Angle bounds [deg] lo,hi for --lhs / --full-grid."),
    speed_bounds: str = typer.Option(
        "60,60", "--speed-bounds", help="Speed bounds [m/s] lo,hi for --lhs / --full-grid."),
    altitude: float = typer.Option(500.0, "--altitude", help="Height of every case [m]."),
    seed: int = typer.Option(0, "--seed", help="Seed of the Latin hypercube."),
    level: str = typer.Option("coarse", "--level", help="Mesh level: coarse, medium or fine."),
    farfield: float = _cfd.FarOpt,
    procs: int = _cfd.ProcsOpt,
    max_iter: int = typer.Option(3000, "--max-iter", help="Iteration limit per case."),
    tolerance: float = typer.Option(
        1e-3, "--tol", help="Relative spread of CL and CD over the window that counts as converged."),
    window: int = typer.Option(100, "--window", help="Convergence window [iterations]."),
    scheduler: Optional[str] = typer.Option(
        None, "--scheduler", help="Dask scheduler address (tcp://host:port), or 'inprocess'; default a LocalCluster."),
    workers: int = typer.Option(
        1, "--workers", help="LocalCluster workers (cases at once), each with --procs MPI ranks."),
    resume: bool = typer.Option(
        False, "--resume", help="Continue the campaign in --out: run only the cases without a record."),
    dimension: int = _cfd.DimOpt,
    plate_thickness: Optional[float] = _cfd.PlateOpt,
    plate_edge: Optional[str] = _cfd.EdgeOpt,
) -> None:
    """A design of experiments over (L1, L2, alpha, V) as independent 2-D (or 3-D) RANS cases on Dask; resumable.

    Writes OUT/samples.nc (the converged cases, in the samples format KrigingSurrogate.fit and
    `tailglide cfd mfk` read) and OUT/cases.csv (every case, its status and times)."""
    import json

    from tailglide.cfd.campaign import Settings, run_campaign
    from tailglide.cfd.campaign_data import grid_design
    from tailglide.errors import CampaignError
    from tailglide.surrogate.doe import DesignBounds, full_grid, latin_hypercube

    chosen = [name for name, v in (("--shapes", shapes), ("--lhs", lhs), ("--full-grid", grid)) if v is not None]
    if len(chosen) != 1:
        raise CampaignError(f"design: {' and '.join(chosen) or 'none given'}; "
                            "allowed: exactly one of --shapes, --lhs, --full-grid")
    from tailglide.cli.cfd3d import check_dimension
    from tailglide.cli.cfd_common import _shape

    sc, base = _shape(scenario)
    if check_dimension(dimension) == 2 and (plate_thickness is not None or plate_edge is not None):
        raise ScenarioError("--plate-thickness / --plate-edge: allowed only with --dimension 3")
    settings = Settings(level=level, farfield_chords=farfield, max_iterations=max_iter, tolerance=tolerance,
                        window=window, procs=procs)
    if shapes is not None:
        speeds = angle_list(speed, "--speed", "m/s")
        if min(speeds) <= 0 or max(speeds) > 340:
            raise ScenarioError(f"--speed = {speed!r}: allowed: speeds in (0, 340] m/s")
        design = grid_design(shape_list(shapes), angle_list(alpha), speeds, altitude)
    else:
        bounds = DesignBounds(l1_c=number_pair(l1, "--l1"), l2_c=number_pair(l2, "--l2"),
                              alpha_deg=number_pair(alpha_bounds, "--alpha-bounds"),
                              speed_m_s=number_pair(speed_bounds, "--speed-bounds"), altitude_m=(altitude, altitude))
        if lhs is not None:
            if lhs < 1 or flow_points < 1:
                raise CampaignError(f"--lhs {lhs}, --flow-points {flow_points}: allowed: whole numbers >= 1")
            design = latin_hypercube(bounds, lhs, flow_points=flow_points, seed=seed)
        else:
            if grid < 1:
                raise CampaignError(f"--full-grid {grid}: allowed: a whole number >= 1")
            parts = {"l1_c": grid, "l2_c": grid, "alpha_deg": grid, "speed_m_s": grid, "altitude_m": 1}
            design = full_grid(bounds, parts)
    runner = None if dimension == 2 else _runner3d(design, sc.shape, base, plate_thickness, plate_edge)
    n = design.sizes["sample"]
    if scheduler is None or scheduler == "inprocess":
        _cfd._require_tools()
    from tailglide.io.paths import check_output_dir

    check_output_dir(out, "--out", probe_name="samples.nc")
    typer.echo(f"{n} cases ({design.attrs['design']}), {level} mesh, far field {farfield:g} c, "
               f"{procs} MPI rank(s) per case")

    def on_case(rec) -> None:
        if rec["status"] != "converged":
            typer.echo(f"case {rec['index']} (L1 = {rec['l1_c']:.4g} c, L2 = {rec['l2_c']:.4g} c, alpha = "
                       f"{rec['alpha_deg']:.4g} deg, V = {rec['speed_m_s']:.4g} m/s): {rec['status']}: "
                       f"{rec['message']}", err=True)

    from tailglide.cli.progress import ctrl_c_cancels, progress_bar
    from tailglide.cluster import SchedulerLost
    from tailglide.progress import Cancelled

    try:
        with ctrl_c_cancels() as cancelled, progress_bar("CFD cases") as progress:
            ds = run_campaign(out, design, settings=settings, runner=runner, airfoil=base.airfoil, chord_m=base.chord_m,
                              span_m=base.span_m, scheduler=scheduler, workers=workers,
                              resume=resume, progress=progress, cancelled=cancelled, on_case=on_case)
    except (KeyboardInterrupt, Cancelled):
        typer.echo(f"interrupted: finished cases are kept in {out / 'records'}; run again with --resume", err=True)
        raise typer.Exit(code=130) from None
    except SchedulerLost as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=1) from None
    _print_campaign(out, dimension)
    excluded = json.loads(ds.attrs["excluded_cases"])
    typer.echo(f"wrote {out / 'samples.nc'} ({ds.sizes['sample']} of {n} cases converged), {out / 'cases.csv'}")
    for e in excluded:
        typer.echo(f"excluded: case {e['index']} (L1 = {e['l1_c']:.4g} c, L2 = {e['l2_c']:.4g} c, alpha = "
                   f"{e['alpha_deg']:.4g} deg, V = {e['speed_m_s']:.4g} m/s): {e['status']}", err=True)
    if excluded:
        raise typer.Exit(code=1)


def _runner3d(design, shape, base, plate_thickness_mm, plate_edge):
    """The 3-D runner with the side plate of ``--plate-thickness`` / ``--plate-edge``, else of the
    scenario's ``[shape] plate_thickness_m`` / ``plate_edge`` (else 0.025 c, round); checked against
    every shape of the design before anything is written (the error names where the plate came from)."""
    from tailglide.cfd.campaign3d import OpenFoam3DRunner
    from tailglide.cli.cfd3d import plate_for
    from tailglide.surrogate.doe import design_shapes

    _, _, tails, _ = design_shapes(design["l1_c"].values, design["l2_c"].values, airfoil=base.airfoil,
                                   chord_m=base.chord_m, span_m=base.span_m)
    for tail in tails.values():
        plate_for(tail, plate_thickness_mm, plate_edge, shape)
    thickness_m = plate_thickness_mm * 1e-3 if plate_thickness_mm is not None else shape.plate_thickness_m
    return OpenFoam3DRunner(None if thickness_m is None else thickness_m / base.chord_m,
                            plate_edge if plate_edge is not None else shape.plate_edge)


def _print_campaign(out: Path, dimension: int = 2) -> None:
    import csv

    from rich.console import Console
    from rich.table import Table

    with open(out / "cases.csv") as fh:
        rows = list(csv.DictReader(fh))
    what = "3-D RANS, whole tail on S = b c" if dimension == 3 else "2-D RANS per unit span on c"
    table = Table(title=f"CFD campaign {out}: {what} (sum of elements)")
    for col in ("case", "L1/c", "L2/c", "alpha", "V", "status", "iter", "CL", "CD", "Cm", "solver [s]", "case [s]"):
        table.add_column(col, justify="right")
    for r in rows:
        def f(k, fmt, r=r):
            return format(float(r[k]), fmt) if r[k] else ""
        table.add_row(r["index"], f("l1_c", ".4g"), f("l2_c", ".4g"), f("alpha_deg", ".4g"), f("speed_m_s", ".4g"),
                      r["status"], r["iterations"], f("CL", ".4f"), f("CD", ".5f"), f("Cm", ".4f"),
                      f("solver_time_s", ".0f"), f("case_time_s", ".0f"))
    Console(width=max(120, Console().width)).print(table)


def high_fidelity_samples(dirs, dimension: int = 2):
    """CFD samples of campaign directories (``samples.nc``), ``cfd run`` polars (``summary.json``) and
    shipped polar tables (``*.csv`` listed in ``polars.json`` beside them), merged; every set must be
    of ``dimension`` (2-D per unit span, or 3-D whole tail: they are not the same quantity)."""
    from tailglide.cfd.campaign_data import merge_samples, polar_samples
    from tailglide.errors import CampaignError
    from tailglide.io import load_netcdf

    sets = []
    for d in dirs:
        if d.suffix == ".csv" and d.is_file():
            sets.append(polar_samples(d))
        elif (d / "samples.nc").exists():
            sets.append(load_netcdf(d / "samples.nc"))
        elif (d / "summary.json").exists():
            sets.append(polar_samples(d))
        else:
            raise CampaignError(f"{d}: neither samples.nc (a finished `tailglide cfd campaign`) nor summary.json "
                                "(`tailglide cfd run`) nor a polar table (.csv); allowed: those")
        got = int(sets[-1].attrs.get("dimension", 2))
        if got != dimension:
            raise CampaignError(f"{d}: {got}-D CFD samples; allowed with --dimension {dimension}: {dimension}-D ones")
    return merge_samples(sets)


#: Default lower bound of the MFK hyper-parameters per dimension: with 1e-6 the discrepancy of the 8
#: shipped 3-D samples runs to the bound (a trend-only fit, CFD points missed by 3.4 % of the CD range);
#: 1e-4 reproduces them (< 0.01 %). 2-D keeps 1e-6, the setting of its measured error table.
THETA_MIN = {2: 1e-6, 3: 1e-4}


@_cfd.cfd_app.command("mfk")
@_cfd._user_errors
@numbers(lf_shapes=count(1, 100_000), lf_flow=count(1, 1000), n_start=count(1, 1000), seed=SEED, dimension=DIMENSION,
         theta_min=Number(1e-9, 1.0))
def mfk_command(
    dirs: list[Path] = typer.Argument(
        ..., help="Campaign directories (samples.nc), `cfd run` polar directories and/or shipped polar tables "
        "(docs/data/cfd3d/polar_*.csv, listed in polars.json beside them)."),
    out: Path = typer.Option(
        Path("results/mfk.nc"), "--out", "-o", help="Surrogate file (NetCDF: both sample sets, hyper-parameters)."),
    lf_shapes: int = typer.Option(40, "--lf-shapes", help="Shapes of the built-in (2-D) Latin hypercube."),
    lf_flow: int = typer.Option(8, "--lf-flow-points", help="Conditions per built-in shape."),
    n_start: int = typer.Option(5, "--n-start", help="Starts of the hyper-parameter search."),
    seed: int = typer.Option(0, "--seed", help="Seed of the built-in design and the search."),
    dimension: int = typer.Option(
        2, "--dimension", "-d", help="2: 2-D CFD samples, built-in 2-D model; 3: 3-D CFD, built-in 3-D model."),
    transition: str = typer.Option(
        "free", "--transition", help="Section data of the built-in model: free or turbulent (like the RANS)."),
    coupling: str = typer.Option(
        "none", "--coupling", help="Built-in model: none, circulation (the pair coupled viscously) or viscous "
        "(the pair's viscous-inviscid interaction; with --transition turbulent)."),
    section_data: str = typer.Option(
        "neuralfoil", "--section-data", help="Built-in model: neuralfoil, or rans (NACA 0012; with --transition "
        "turbulent)."),
    holdout: str = typer.Option(
        "shape", "--holdout", help="Error table: leave one shape out, or one point (held-out angles): shape, point."),
    theta_min: Optional[float] = typer.Option(
        None, "--theta-min", help="Lower bound of the Kriging hyper-parameters (1e-9 to 1); default 1e-6 with "
        "--dimension 2, 1e-4 with 3 (so that MFK reproduces the few 3-D samples)."),
) -> None:
    """Multi-fidelity surrogate (SMT MFK): the built-in model (many points) + the CFD samples (few);
    prints the leave-one-shape-out (or --holdout point) error table of built-in alone, Kriging on CFD alone and MFK."""
    from tailglide.aero.settings import check_options
    from tailglide.cli.cfd3d import check_dimension
    from tailglide.io import save_text
    from tailglide.io.paths import check_output_file
    from tailglide.surrogate.multifidelity import MultiFidelitySurrogate, low_fidelity_samples

    check_dimension(dimension)
    try:
        check_options(transition=transition, coupling=coupling, section_data=section_data)
    except ValueError as exc:  # the keys are the options --transition, --coupling, --section-data
        raise ScenarioError(f"--{str(exc).replace('section_data', 'section-data')}") from None
    if holdout not in ("shape", "point"):
        raise ScenarioError(f"--holdout = {holdout!r}: allowed: shape, point")
    check_output_file(out, "--out", suffixes=(".nc",))
    high = high_fidelity_samples(dirs, dimension)
    from rich.console import Console

    mode = f"{dimension}d"
    with Console(stderr=True).status(f"built-in ({mode}) samples of {lf_shapes} shapes and the MFK fit"):
        low = low_fidelity_samples(high, n_shapes=lf_shapes, flow_points=lf_flow, seed=seed, span_model=mode,
                                   transition=transition, coupling=coupling, section_data=section_data)
        model = MultiFidelitySurrogate.fit(low, high, n_start=n_start, seed=seed, holdout=holdout,
                                           theta_min=theta_min if theta_min is not None else THETA_MIN[dimension])
    model.save(out)
    table = out.with_suffix(".md")
    save_text(table, str(model.errors) + "\n")
    typer.echo(f"MFK: {low.sizes['sample']} {low.attrs['source']} + {high.sizes['sample']} CFD samples, "
               "inputs "
               f"{', '.join(model.features.names)}; trained in {model.train_time_s:.1f} s")
    typer.echo(str(model.errors))
    typer.echo(f"wrote {out}, {table}")

"""``tailglide cfd run | mesh | mesh-study | fields``: the CFD commands, as a Typer sub-application
(``campaign`` and ``mfk`` in :mod:`tailglide.cli.cfd_campaign`).

Wire into the main command line with::

    from tailglide.cli.cfd import cfd_app
    app.add_typer(cfd_app, name="cfd")

Importing this module is cheap (Typer only); gmsh and OpenFOAM are used when a command runs.
Exit codes: 0 all points converged, 1 some point diverged or did not converge (the converged ones
are still written), 2 bad input or a missing tool.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Optional

import typer

from tailglide.cli.app import Number, numbers, user_errors
from tailglide.cli.cfd_common import _print_points, _require_tools, _shape, bounding_notes  # noqa: F401
from tailglide.cli.cfd_options import (
    ALTITUDE,
    DIMENSION,
    FARFIELD,
    ITERATIONS,
    PROCS,
    SPEED,
    TOLERANCE,
    angle_list,
    finite_number,
    mesh_level,
)
from tailglide.errors import ScenarioError

cfd_app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                      help="RANS (OpenFOAM simpleFoam, k-omega SST) of the tail: 2-D sections, or "
                      "the 3-D duct with side plates (--dimension 3).")


def _user_errors(func):
    """:func:`tailglide.cli.app.user_errors`, and a missing tool (ImportError) or a refused value
    of the CFD code (ValueError) as a user error too: one ``error:`` line, exit code 2."""
    inner = user_errors(func)

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return inner(*args, **kwargs)
        except (ImportError, ValueError) as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(code=2) from None

    return wrapper


ScenarioArg = typer.Argument(None, help="Scenario TOML ([shape], [deployment]); omitted: the paper's baseline.")
LevelOpt = typer.Option("medium", "--level", help="Mesh level: coarse, medium or fine (3-D also smoke).")
FarOpt = typer.Option(400.0, "--farfield", help="Far-field radius [chords].")
ProcsOpt = typer.Option(2, "--procs", "-n", help="MPI ranks (1 = serial).")
PLATE_MM = Number(0.0, 1000.0, "mm", low_open=True)
DimOpt = typer.Option(2, "--dimension", "-d", help="2: sections in 2-D flow; 3: the duct with side plates "
                      "(half model, snappyHexMesh; levels smoke, coarse, medium, fine).")
PlateOpt = typer.Option(None, "--plate-thickness", help="3-D: side-plate thickness [mm]; default the scenario's "
                        "shape.plate_thickness_m, else 0.025 c (5 mm).")
EdgeOpt = typer.Option(None, "--plate-edge", help="3-D: side-plate rim, round or square; default the scenario's "
                       "shape.plate_edge, else round.")
ResumeOpt = typer.Option(False, "--resume", help="3-D: keep finished cases and go on from where a run stopped.")


@cfd_app.command("run")
@_user_errors
@numbers(farfield=FARFIELD, procs=PROCS, speed=SPEED, altitude=ALTITUDE, reynolds=Number(0, 1e10, low_open=True),
         max_iter=ITERATIONS, tolerance=TOLERANCE, window=ITERATIONS, plate_thickness=PLATE_MM,
         dimension=DIMENSION)
def run_command(
    scenario: Optional[Path] = ScenarioArg,
    alpha: str = typer.Option("0:12:2", "--alpha", help="Angles [deg]: '0,4,8' or start:stop:step."),
    out: Path = typer.Option(Path("results/cfd"), "--out", "-o", help="Directory of the cases and table.csv."),
    level: str = LevelOpt,
    farfield: float = FarOpt,
    procs: int = ProcsOpt,
    speed: Optional[float] = typer.Option(
        None, "--speed", help="Airspeed [m/s]; default: the scenario's release speed."),
    altitude: Optional[float] = typer.Option(
        None, "--altitude", help="Height [m]; default: the scenario's release height."),
    airfoil: Optional[str] = typer.Option(
        None, "--single", help="Mesh one section of this NACA code instead of the pair."),
    reynolds: Optional[float] = typer.Option(
        None, "--reynolds", help="Chord Reynolds number instead of the air at --altitude."),
    max_iter: int = typer.Option(3000, "--max-iter", help="Iteration limit per angle."),
    tolerance: float = typer.Option(
        1e-3, "--tol", help="Relative spread of CL and CD over the window that counts as converged."),
    window: int = typer.Option(100, "--window", help="Convergence window [iterations]."),
    dimension: int = DimOpt,
    plate_thickness: Optional[float] = PlateOpt,
    plate_edge: Optional[str] = EdgeOpt,
    resume: bool = ResumeOpt,
    beta: Optional[str] = typer.Option(
        None, "--beta", help="3-D: sideslip angles [deg], '4,-4': the full model (both plates), with side force, "
        "rolling and yawing moments (OUT/lateral.csv, OUT/derivatives.csv)."),
) -> None:
    """Run one shape over a list of angles; write OUT/table.csv in the format `[aero] source = "table"` reads."""
    from tailglide.cfd.case import Numerics
    from tailglide.cfd.polar import run_polar
    from tailglide.cfd.run import Convergence
    from tailglide.cli.cfd3d import check_dimension, run3d
    from tailglide.io.paths import check_output_dir

    angles = angle_list(alpha)
    if window > max_iter:
        raise ScenarioError(f"--window = {window}: allowed: at most --max-iter ({max_iter})")
    rule = Convergence(window=window, tolerance=tolerance, min_iterations=min(200, max_iter), max_iterations=max_iter)
    if beta is not None and dimension != 3:
        raise ScenarioError("--beta: allowed only with --dimension 3 (sideslip needs the full 3-D model)")
    if check_dimension(dimension) == 3:
        if airfoil or reynolds is not None:
            raise ScenarioError("--single / --reynolds: allowed only with --dimension 2")
        run3d(scenario=scenario, angles=angles, out=out, level=level, procs=procs, speed=speed, altitude=altitude,
              plate_thickness=plate_thickness, plate_edge=plate_edge, rule=rule, resume=resume,
              betas=None if beta is None else angle_list(beta, "--beta"))
        return
    mesh_level(level)
    sc, tail = _shape(scenario)
    _require_tools()
    check_output_dir(out, "--out", probe_name="summary.json")

    def progress(i, n, r):
        typer.echo(f"[{i + 1}/{n}] alpha = {r.alpha_deg:g} deg: {r.status} after {r.iterations} iterations "
                   f"({r.wall_time_s:.0f} s): CL {r.CL:.4f}, CD {r.CD:.5f}, Cm {r.Cm:.4f}")

    polar = run_polar(out, angles, speed_m_s=speed or sc.deployment.speed_m_s,
                      altitude_m=altitude if altitude is not None else sc.deployment.altitude_m,
                      tail=None if airfoil else tail, airfoil=airfoil, chord_m=tail.chord_m, reynolds=reynolds,
                      level=level, farfield_chords=farfield, numerics=Numerics(n_procs=procs), rule=rule,
                      progress=progress)
    typer.echo(f"mesh: {polar.mesh.summary()}")
    _print_points(polar.results)
    typer.echo(f"wrote {out / 'table.csv'} ({len(polar.converged)} of {len(polar.results)} points), "
               f"{out / 'points.csv'}, {out / 'summary.json'}")
    if len(polar.converged) < len(polar.results):
        raise typer.Exit(code=1)


@cfd_app.command("mesh")
@_user_errors
@numbers(farfield=FARFIELD, speed=SPEED, altitude=ALTITUDE, y_plus=Number(0, 1000, low_open=True),
         plate_thickness=PLATE_MM, dimension=DIMENSION)
def mesh_command(
    scenario: Optional[Path] = ScenarioArg,
    out: Path = typer.Option(Path("results/cfd-mesh"), "--out", "-o", help="Case directory of the mesh."),
    level: str = LevelOpt,
    farfield: float = FarOpt,
    speed: Optional[float] = typer.Option(None, "--speed", help="Airspeed [m/s] for the first cell height."),
    altitude: Optional[float] = typer.Option(None, "--altitude", help="Height [m] for the first cell height."),
    y_plus: Optional[float] = typer.Option(None, "--y-plus", help="Target y+ of the first cell (2-D 1, 3-D 50)."),
    dimension: int = DimOpt,
    plate_thickness: Optional[float] = PlateOpt,
    plate_edge: Optional[str] = EdgeOpt,
) -> None:
    """Mesh the shape (gmsh -> OUT/constant/polyMesh) and report checkMesh's verdict (when OpenFOAM is there)."""
    from tailglide.cfd.case import Freestream
    from tailglide.cfd.mesh import MeshSpec
    from tailglide.cfd.polar import build_mesh, shape_elements
    from tailglide.cli.cfd3d import check_dimension, mesh3d
    from tailglide.io.paths import check_output_dir

    if check_dimension(dimension) == 3:
        mesh3d(scenario=scenario, out=out, level=level, speed=speed, altitude=altitude,
               y_plus=50.0 if y_plus is None else y_plus, plate_thickness=plate_thickness, plate_edge=plate_edge)
        return
    y_plus = 1.0 if y_plus is None else y_plus
    mesh_level(level)
    sc, tail = _shape(scenario)
    _require_tools(openfoam=False)
    check_output_dir(out, "--out", probe_name="mesh.json")
    fs = Freestream.from_flight(speed or sc.deployment.speed_m_s,
                                altitude if altitude is not None else sc.deployment.altitude_m, 0.0, tail.chord_m)
    spec = MeshSpec(reynolds=fs.reynolds, level=level, farfield_chords=farfield, y_plus=y_plus)
    report = build_mesh(out, shape_elements(tail, None, tail.chord_m, spec), spec)
    typer.echo(f"{out}: {report.summary()}")


@cfd_app.command("mesh-study")
@_user_errors
@numbers(alpha=Number(-180.0, 180.0, "deg"), speed=SPEED, altitude=ALTITUDE, farfield=FARFIELD, procs=PROCS,
         max_iter=ITERATIONS, plate_thickness=PLATE_MM, dimension=DIMENSION)
def mesh_study_command(
    out: Path = typer.Option(Path("results/cfd-mesh-study"), "--out", "-o", help="Directory of the three polars."),
    alpha: float = typer.Option(8.0, "--alpha", help="Angle of attack [deg]."),
    speed: float = typer.Option(60.0, "--speed", help="Airspeed [m/s]."),
    altitude: float = typer.Option(500.0, "--altitude", help="Height [m]."),
    farfield: float = FarOpt,
    procs: int = ProcsOpt,
    dimension: int = DimOpt,
    plate_thickness: Optional[float] = PlateOpt,
    plate_edge: Optional[str] = EdgeOpt,
    resume: bool = ResumeOpt,
    levels: str = typer.Option("coarse,medium,fine", "--levels", help="3-D: the levels to run, in this order."),
    max_iter: int = typer.Option(3000, "--max-iter", help="3-D: iteration limit per level."),
    summary: bool = typer.Option(
        False, "--summary", help="3-D: run nothing; read the finished levels in OUT and write the tables."),
    data_dir: Optional[Path] = typer.Option(
        None, "--data-dir", help="3-D with --summary: folder of mesh_levels.csv and mesh_study.csv (default OUT)."),
) -> None:
    """Coarse/medium/fine at the paper's check point (L1 = c, L2 = 0), Richardson + GCI, beside its Table 4."""
    from rich.console import Console
    from rich.table import Table

    from tailglide.cfd.case import Numerics
    from tailglide.cfd.study import run_mesh_study
    from tailglide.cli.cfd3d import check_dimension, study3d
    from tailglide.io.paths import check_output_dir

    if check_dimension(dimension) == 3:
        from tailglide.cfd.run import Convergence

        if max_iter < 200:
            raise ScenarioError(f"--max-iter = {max_iter}: allowed for the 3-D study: at least 200")
        study3d(out=out, alpha=alpha, speed=speed, altitude=altitude, procs=procs, levels=levels,
                plate_thickness=plate_thickness, plate_edge=plate_edge,
                rule=Convergence(max_iterations=max_iter), resume=resume, summary=summary, data_dir=data_dir)
        return
    _require_tools()
    check_output_dir(out, "--out", probe_name="mesh_study.csv")
    study = run_mesh_study(out, alpha_deg=alpha, speed_m_s=speed, altitude_m=altitude, farfield_chords=farfield,
                           numerics=Numerics(n_procs=procs),
                           progress=lambda lvl, r, p: typer.echo(f"{lvl}: {p.mesh.summary()}; "
                                                                 f"CL {r.CL:.4f}, CD {r.CD:.5f}"))
    from tailglide.cfd.study import COLUMNS

    table = Table(title=f"Mesh study, alpha = {alpha:g} deg, {speed:g} m/s, {altitude:g} m: 2-D RANS of the pair "
                        "per unit span on c (sum of elements) beside the paper's Table 4 (3-D Fluent on S = b c)")
    for col in COLUMNS:
        table.add_column(col, justify="right")
    for row in study["rows"]:
        table.add_row(*row)
    Console(width=max(100, Console().width)).print(table)
    typer.echo(f"wrote {out / 'mesh_study.csv'}")


@cfd_app.command("fields")
@_user_errors
def fields_command(
    polar_dir: Path = typer.Argument(..., help="Output directory of `tailglide cfd run`."),
    alpha: Optional[str] = typer.Option(None, "--alpha", help="Angles [deg] to map; default: every converged one."),
    window: str = typer.Option(
        "-1,2,-1.2,1.2", "--window", help="x_min,x_max,z_min,z_max [chords] about the reference point."),
) -> None:
    """Velocity-magnitude maps (PNG) of finished cases: POLAR_DIR/alpha_*/velocity.png (3-D: fields3d.png)."""
    import json

    from tailglide.cfd.polar import contours_from_summary
    from tailglide.plots.cfd import velocity_map

    wanted = None if alpha is None else {round(a, 6) for a in angle_list(alpha)}
    allowed = "four finite numbers x_min,x_max,z_min,z_max with x_min < x_max and z_min < z_max"
    box = tuple(finite_number(v, "--window", window, allowed) for v in window.split(","))
    if len(box) != 4 or not (box[0] < box[1] and box[2] < box[3]):
        raise ScenarioError(f"--window = {window!r}: allowed: {allowed}")
    path = polar_dir / "summary.json"
    if not path.is_file():
        raise ScenarioError(f"POLAR_DIR = {str(polar_dir)!r} holds no summary.json; allowed: an output directory "
                            "of `tailglide cfd run`")
    try:
        summary = json.loads(path.read_text())
        if summary.get("dimension") == 3:
            from tailglide.cli.cfd3d import fields3d

            fields3d(summary, wanted)
            return
        contours = contours_from_summary(summary)
        points, chord = list(summary["points"]), float(summary["freestream"]["chord_m"])
    except (ValueError, KeyError, TypeError) as exc:
        raise ScenarioError(f"{path}: not a summary written by `tailglide cfd run` ({exc!r}); "
                            "allowed: the file as `tailglide cfd run` writes it") from None
    done = 0
    for point in points:
        if point["status"] != "converged" or (wanted is not None and round(point["alpha_deg"], 6) not in wanted):
            continue
        case = Path(point["case_dir"])
        png = velocity_map(case, case / "velocity.png", contours, window_chords=box, chord_m=chord,
                           title=f"|U| at alpha = {point['alpha_deg']:g} deg, Re = {point['reynolds']:.3g}")
        typer.echo(f"wrote {png}")
        done += 1
    if done == 0:
        raise ValueError(f"{polar_dir}: no converged case matches --alpha {alpha}")

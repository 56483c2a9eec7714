"""A 3-D CFD polar of the ducted tail (half model, snappyHexMesh): the 3-D counterpart of
:func:`tailglide.cfd.polar.run_polar`, with the same folder layout, result records, convergence
rule, runner and table format.

Folder layout of ``out_dir``::

    mesh/            constant/triSurface/tail.stl, constant/polyMesh, log.blockMesh,
                     log.snappyHexMesh, log.checkMesh, mesh.json (sizes, layers, checkMesh numbers)
    alpha_+8.00/     a simpleFoam case: 0/, constant/, system/, log.*, postProcessing/, result.json
    table.csv        converged points, alpha_deg, CL, CD, Cm of the full tail on S = b c
    points.csv       every point with status, per-element coefficients, y+ and run time
    summary.json     inputs, mesh report and every point's result

``resume=True`` keeps what is there: a mesh whose ``mesh.json`` matches the level and plate, a
converged case's ``result.json``, and a stopped case's latest iteration (the solver goes on from it).
"""

from __future__ import annotations

import json
import shutil
from dataclasses import asdict
from pathlib import Path

from tailglide.cfd.case import Freestream, Numerics
from tailglide.cfd.case3d import write_case3d
from tailglide.cfd.geometry3d import Plate, default_plate
from tailglide.cfd.polar import Polar, case_result
from tailglide.cfd.polymesh import copy_polymesh
from tailglide.cfd.results import CaseResult, write_points_csv, write_table_csv
from tailglide.cfd.run import Convergence, latest_iteration, run_solver
from tailglide.cfd.snappy import Mesh3DReport, SnappySpec, build_mesh3d, load_report
from tailglide.geometry import DuctedTail
from tailglide.io import save_text

#: Fields are written every so many iterations, so that a killed run can resume.
WRITE_EVERY = 100


def write_interval(max_iterations: int) -> int:
    """The largest divisor of ``max_iterations`` up to :data:`WRITE_EVERY`: fields are written
    periodically and at the iteration limit itself, so a stopped case can always go on."""
    n = int(max_iterations)
    return next(d for d in range(min(WRITE_EVERY, n), 0, -1) if n % d == 0)


def _reusable_mesh(mesh_dir: Path, spec: SnappySpec, plate: Plate) -> Mesh3DReport | None:
    try:
        report = load_report(mesh_dir)
    except (OSError, ValueError, TypeError):
        return None
    same = report.info.get("level") == spec.level and report.info.get("plate") == asdict(plate) \
        and report.info.get("full", False) == spec.full and report.quality.get("ok")
    return report if same else None


def mesh_for(out: Path, tail: DuctedTail, spec: SnappySpec, plate: Plate, resume: bool) -> Mesh3DReport:
    """``out/mesh`` (reused on resume when it matches), else meshed anew."""
    if resume:
        report = _reusable_mesh(out / "mesh", spec, plate)
        if report is not None:
            return report
    if (out / "mesh").exists():
        shutil.rmtree(out / "mesh")
    return build_mesh3d(out / "mesh", tail, spec, plate)


def run_case3d(case_dir: str | Path, mesh: Mesh3DReport, fs: Freestream, tail: DuctedTail, *,
               numerics: Numerics = Numerics(), rule: Convergence = Convergence(), resume: bool = False,
               on_poll=None, timeout_s: float | None = None, beta_deg: float = 0.0) -> CaseResult:
    """Set up and run one angle on ``mesh`` (or go on with it, ``resume``); writes ``result.json``.
    ``beta_deg``: sideslip, on a full-model mesh (``mesh.info["full"]``)."""
    case = Path(case_dir)
    done = case / "result.json"
    if resume and done.is_file():
        try:
            old = CaseResult.from_json(done)
        except (ValueError, TypeError):
            old = None
        if old is not None and old.ok:
            return old
    go_on = resume and latest_iteration(case) > 0
    before_s = 0.0  # solver time of the earlier runs of a resumed case
    if go_on and done.is_file():
        try:
            before_s = float(CaseResult.from_json(done).wall_time_s)
        except (ValueError, TypeError):
            before_s = 0.0
        before_s = before_s if before_s == before_s else 0.0
    if not go_on:
        if case.exists():
            shutil.rmtree(case)
        copy_polymesh(mesh.mesh_dir, case)
        write_case3d(case, mesh.walls, fs, tail,
                     numerics=Numerics(**{**asdict(numerics), "max_iterations": rule.max_iterations}),
                     beta_deg=beta_deg, full=bool(mesh.info.get("full", False)))
    poll = None if on_poll is None else (lambda it, h, v, e: on_poll(it, {**h, "case_dir": str(case)}, v, e))
    run = run_solver(case, rule, n_procs=numerics.n_procs, resume=go_on,
                     write_every=write_interval(rule.max_iterations), on_poll=poll, timeout_s=timeout_s)
    result = case_result(case, fs, run, mesh.walls, rule.window, before_s + run.wall_time_s)
    result.to_json(done)
    return result


def run_polar3d(out_dir: str | Path, alphas_deg, *, tail: DuctedTail | None = None, speed_m_s: float = 60.0,
                altitude_m: float = 500.0, level: str = "coarse", plate: Plate | None = None, y_plus: float = 50.0,
                numerics: Numerics = Numerics(), rule: Convergence = Convergence(), resume: bool = False,
                progress=None, on_poll=None) -> Polar:
    """Mesh once, run every angle, write ``table.csv``, ``points.csv`` and ``summary.json``.

    ``progress(i, n, result)`` after each angle; ``on_poll(alpha_deg, iteration, history, verdict,
    elapsed_s)`` while the solver runs. Coefficients: the full tail of span b on S = b c.
    """
    tail = tail or DuctedTail()
    plate = plate or default_plate(tail)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    alphas = [float(a) for a in alphas_deg]
    if not alphas:
        raise ValueError("alphas_deg: allowed: at least one angle")
    c = tail.chord_m

    def freestream(alpha: float) -> Freestream:
        return Freestream.from_flight(speed_m_s, altitude_m, alpha, c)

    re = freestream(alphas[0]).reynolds
    spec = SnappySpec(reynolds=re, level=level, y_plus=y_plus)
    mesh = mesh_for(out, tail, spec, plate, resume)
    polar = Polar(str(out), mesh)
    for i, alpha in enumerate(alphas):
        poll = None if on_poll is None else (lambda *a, _alpha=alpha: on_poll(_alpha, *a))
        result = run_case3d(out / f"alpha_{alpha:+06.2f}", mesh, freestream(alpha), tail, numerics=numerics,
                            rule=rule, resume=resume, on_poll=poll)
        polar.results.append(result)
        if progress is not None:
            progress(i, len(alphas), result)
    write_outputs3d(polar, tail, plate, speed_m_s, altitude_m, re, level, rule, numerics, freestream(alphas[0]))
    return polar


def source_text(tail: DuctedTail, plate: Plate, speed_m_s: float, altitude_m: float, re: float, level: str,
                cells) -> str:
    return (f"3-D RANS (half model, symmetry at mid-span), NACA {tail.airfoil} pair, L1 = {tail.gap_chords:.4g} c, "
            f"L2 = {tail.stagger_chords:.4g} c, chord {tail.chord_m:g} m, span {tail.span_m:g} m, side plates "
            f"{plate.thickness_m * 1e3:.3g} mm {plate.edge}-edged, V = {speed_m_s:g} m/s, H = {altitude_m:g} m "
            f"(Re = {re:.4g}), {level} mesh ({cells} cells), wall functions")


def write_outputs3d(polar: Polar, tail, plate, speed_m_s, altitude_m, re, level, rule, numerics, fs) -> None:
    out = Path(polar.out_dir)
    mesh = polar.mesh
    source = source_text(tail, plate, speed_m_s, altitude_m, re, level, mesh.quality.get("cells", "?"))
    write_table_csv(polar.results, out / "table.csv", source=source, chord_m=tail.chord_m, slab_m=0.0,
                    dimension=3, span_m=tail.span_m)
    write_points_csv(polar.results, out / "points.csv")
    summary = {"source": source, "dimension": 3, "geometry": {"tail": asdict(tail), "plate": asdict(plate)},
               "mesh": asdict(mesh), "convergence": asdict(rule), "numerics": asdict(numerics),
               "freestream": fs.as_dict(), "points": [asdict(r) for r in polar.results]}
    save_text(out / "summary.json", json.dumps(summary, indent=2, default=float) + "\n")

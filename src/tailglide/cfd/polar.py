"""A CFD polar: one mesh per shape, one case per angle of attack, a table the simulator can fly.

Folder layout of ``out_dir``::

    mesh/            constant/polyMesh, log.checkMesh, mesh.json (sizes, checkMesh numbers, time)
    alpha_+4.00/     a simpleFoam case: 0/, constant/, system/, log.*, postProcessing/, result.json
    ...
    table.csv        converged points, columns alpha_deg, CL, CD, Cm (tailglide.aero.loader format)
    points.csv       every point with status, per-element coefficients, y+ and run time
    summary.json     inputs, mesh report and every point's result
"""

from __future__ import annotations

import json
import math
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from tailglide.cfd import foam
from tailglide.cfd.case import Freestream, Numerics, write_case
from tailglide.cfd.mesh import Element, MeshSpec, generate, single_section, tail_elements
from tailglide.cfd.polymesh import copy_polymesh, extrude, write
from tailglide.cfd.results import CaseResult, read_yplus, window_means, write_points_csv, write_table_csv
from tailglide.cfd.run import CONVERGED, Convergence, run_solver
from tailglide.errors import AeroDataError
from tailglide.geometry import DuctedTail
from tailglide.io import save_text

#: Thickness of the 2-D slab as a fraction of chord (any value gives the same coefficients).
SLAB_CHORDS = 0.1


@dataclass
class MeshReport:
    """What was meshed and what checkMesh said."""

    mesh_dir: str
    walls: list
    info: dict
    quality: dict
    mesh_time_s: float
    check_time_s: float
    slab_m: float

    def summary(self) -> str:
        q = self.quality
        verdict = "Mesh OK" if q.get("ok") else f"{q.get('failed_checks')} failed check(s)"
        return (f"{q.get('cells')} cells ({self.info['n_quads']} quads, {self.info['n_triangles']} triangles), "
                f"level {self.info['level']}, far field {self.info['farfield_radius_m']:.4g} m, first cell "
                f"{self.info['first_cell_height_m']:.3g} m; non-orthogonality max "
                f"{q.get('max_non_orthogonality_deg', math.nan):.1f} deg, skewness max "
                f"{q.get('max_skewness', math.nan):.3g}: "
                f"{verdict}; meshed in {self.mesh_time_s:.1f} s")


def shape_elements(tail: DuctedTail | None, airfoil: str | None, chord_m: float, spec: MeshSpec) -> list[Element]:
    """The tail's two sections, or one ``airfoil`` section (single-section validation mode)."""
    n = spec.surface_nodes_per_side()
    if tail is not None:
        return tail_elements(tail, n)
    if airfoil is None:
        raise ValueError("give a tail or an airfoil")
    return single_section(airfoil, chord_m, n)


def build_mesh(out_dir: str | Path, elements: list[Element], spec: MeshSpec, *, check: bool = True) -> MeshReport:
    """Mesh ``elements`` into ``out_dir/constant/polyMesh`` and run checkMesh on it.

    Raises :class:`AeroDataError` when checkMesh fails the mesh.
    """
    from tailglide.cfd.case import write_mesh_case

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    mesh2d = generate(elements, spec)
    slab = round(SLAB_CHORDS * elements[0].chord_m, 12)
    write(extrude(mesh2d, slab), out)
    t1 = time.monotonic()
    write_mesh_case(out)
    quality = {}
    if check and foam.have_openfoam():
        q = foam.check_mesh(out)
        quality = asdict(q)
        if not q.ok:
            raise AeroDataError(f"checkMesh failed the mesh in {out}: {q.summary()}; see {out / 'log.checkMesh'}")
    t2 = time.monotonic()
    report = MeshReport(str(out), [e.name for e in elements], mesh2d.info, quality, t1 - t0, t2 - t1, slab)
    save_text(out / "mesh.json", json.dumps(asdict(report), indent=2, default=float) + "\n")
    return report


def run_case(case_dir: str | Path, mesh: MeshReport, fs: Freestream, *, ref_point=(0.0, 0.0),
             numerics: Numerics = Numerics(), rule: Convergence = Convergence(),
             timeout_s: float | None = None) -> CaseResult:
    """Set up and run one angle in ``case_dir`` on the mesh of ``mesh``; writes ``result.json``.

    A point that diverged or did not converge comes back with ``status`` saying so and NaN
    coefficients; it is never passed on as data.
    """
    case = Path(case_dir)
    if case.exists():
        shutil.rmtree(case)
    copy_polymesh(mesh.mesh_dir, case)  # checked: the mesh folder may be a reused one from a campaign folder
    write_case(case, mesh.walls, fs, ref_point=ref_point, thickness_m=mesh.slab_m,
               numerics=Numerics(**{**asdict(numerics), "max_iterations": rule.max_iterations}))
    run = run_solver(case, rule, n_procs=numerics.n_procs, timeout_s=timeout_s)
    result = case_result(case, fs, run, mesh.walls, rule.window, run.wall_time_s)
    result.to_json(case / "result.json")
    return result


def case_result(case: Path, fs: Freestream, run, walls: list[str], window: int, wall_time_s: float) -> CaseResult:
    """The record of a finished solver run in ``case`` (2-D or 3-D): its status, and for a
    converged run the coefficients (total and per wall) averaged over the last ``window``
    iterations, their spreads and y+."""
    result = CaseResult(fs.alpha_deg, run.status, run.message, run.iterations, wall_time_s=wall_time_s,
                        reynolds=fs.reynolds, case_dir=str(case), bounded=run.bounded)
    if run.status == CONVERGED:
        names = {"total": "coeffs_total", **{w: f"coeffs_{w}" for w in walls}}
        means, spreads = window_means(case, names, window)
        total = means.pop("total")
        result.CL, result.CD, result.Cm = total["CL"], total["CD"], total["Cm"]
        result.elements, result.spread = means, spreads
        result.y_plus = read_yplus(case)
    return result


@dataclass
class Polar:
    """Results of :func:`run_polar`."""

    out_dir: str
    mesh: MeshReport
    results: list = field(default_factory=list)

    @property
    def converged(self) -> list:
        return [r for r in self.results if r.ok]


def run_polar(out_dir: str | Path, alphas_deg, *, speed_m_s: float = 60.0, altitude_m: float = 500.0,
              tail: DuctedTail | None = None, airfoil: str | None = None, chord_m: float | None = None,
              reynolds: float | None = None, level: str = "medium", farfield_chords: float = 400.0,
              y_plus: float = 1.0, numerics: Numerics = Numerics(), rule: Convergence = Convergence(),
              freestream_kwargs: dict | None = None, progress=None) -> Polar:
    """Mesh once, run every angle, write ``table.csv``, ``points.csv`` and ``summary.json``.

    Give ``tail`` (two elements, Cm about its reference point) or ``airfoil`` (one section, Cm about
    its quarter chord). ``reynolds`` overrides the air at ``altitude_m`` (sea-level density with the
    viscosity that gives that Reynolds number at ``speed_m_s``). ``progress(i, n, result)`` is called
    after each angle.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    alphas = [float(a) for a in alphas_deg]
    if not alphas:
        raise ValueError("alphas_deg: allowed: at least one angle")
    c = tail.chord_m if tail is not None else float(chord_m or 0.2)
    extra = freestream_kwargs or {}

    def freestream(alpha: float) -> Freestream:
        if reynolds is not None:
            return Freestream.from_reynolds(reynolds, alpha, c, speed_m_s, **extra)
        return Freestream.from_flight(speed_m_s, altitude_m, alpha, c, **extra)

    re = freestream(alphas[0]).reynolds
    wake = tuple(sorted({round(float(np.median(alphas)), 1)}))
    spec = MeshSpec(reynolds=re, level=level, farfield_chords=farfield_chords, y_plus=y_plus, wake_angles_deg=wake)
    mesh = build_mesh(out / "mesh", shape_elements(tail, airfoil, c, spec), spec)
    polar = Polar(str(out), mesh)
    for i, alpha in enumerate(alphas):
        result = run_case(out / f"alpha_{alpha:+06.2f}", mesh, freestream(alpha), numerics=numerics, rule=rule)
        polar.results.append(result)
        if progress is not None:
            progress(i, len(alphas), result)
    shape = (f"NACA {tail.airfoil} pair, L1 = {tail.gap_chords:.4g} c, L2 = {tail.stagger_chords:.4g} c"
             if tail is not None else f"NACA {airfoil} single section")
    source = (f"2-D RANS, {shape}, chord {c:g} m, V = {speed_m_s:g} m/s, "
              + (f"Re = {re:.4g}" if reynolds is not None else f"H = {altitude_m:g} m (Re = {re:.4g})")
              + f", {level} mesh ({mesh.quality.get('cells', mesh.info['n_cells'])} cells), far field "
                f"{farfield_chords:g} c")
    write_table_csv(polar.results, out / "table.csv", source=source, chord_m=c, slab_m=mesh.slab_m)
    write_points_csv(polar.results, out / "points.csv")
    geometry = ({"tail": asdict(tail)} if tail is not None else {"airfoil": airfoil, "chord_m": c})
    summary = {"source": source, "geometry": geometry, "mesh": asdict(mesh), "convergence": asdict(rule),
               "numerics": asdict(numerics),
               "freestream": freestream(alphas[0]).as_dict(), "points": [asdict(r) for r in polar.results]}
    save_text(out / "summary.json", json.dumps(summary, indent=2, default=float) + "\n")
    return polar


def contours_from_summary(summary: dict, n_per_side: int = 200) -> list:
    """The section contours [m] of a polar from its ``summary.json`` contents (for field maps)."""
    geometry = summary["geometry"]
    if "tail" in geometry:
        return list(DuctedTail(**geometry["tail"]).element_coordinates_m(n_per_side))
    return [e.contour_m for e in single_section(geometry["airfoil"], geometry["chord_m"], n_per_side)]

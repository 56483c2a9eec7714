"""Sideslip on the full 3-D model: the lateral check of the vortex lattice's derivatives.

The half model of :mod:`tailglide.cfd.polar3d` is symmetric about mid-span and cannot carry a side
force; here the whole duct is meshed (both plates, y from -4 c to 4 c, no symmetry plane,
:class:`~tailglide.cfd.snappy.SnappySpec` ``full``) and flown at sideslip angles beta.

Conventions (those of :mod:`tailglide.aero.lateral`): tail frame x aft, y right, z up; the
freestream V (cos alpha cos beta, -sin beta, sin alpha cos beta), beta > 0 with the wind from the
right. Forces F and moments M about the table's reference point (the origin of the 3-D case, the
tail reference point at mid-span) are the sums of the walls' ``forces`` objects, averaged over the
convergence window, and turned to body axes (x forward, y right, z down: x and z flip):

    C_Y = F_y / (qbar S),  C_l = -M_x / (qbar S b),  C_m = M_y / (qbar S c),  C_n = -M_z / (qbar S b)

on S = b c. Derivatives per rad: the central difference of a +beta / -beta pair, else the slope
between the two angles nearest zero. The convergence rule watches CL and CD (as in every case);
the window spread of C_Y, C_l and C_n is written beside them so that it can be judged.

Folder layout of ``out_dir``: ``mesh/`` (full model), ``alpha_+00.00_beta_+04.00/`` (a case with
``result.json`` and ``lateral.json``), ``lateral.csv`` (every point), ``derivatives.csv``,
``summary.json``.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np

from tailglide.cfd.case import Freestream, Numerics
from tailglide.cfd.geometry3d import Plate, default_plate
from tailglide.cfd.polar3d import mesh_for, run_case3d
from tailglide.cfd.results import read_moments
from tailglide.cfd.run import Convergence
from tailglide.cfd.snappy import SnappySpec
from tailglide.geometry import DuctedTail
from tailglide.io import save_text

#: Sideslip angles a run accepts [deg] (steady flow; the duct's plates stall beyond).
BETA_RANGE_DEG = (-15.0, 15.0)
COEFFICIENTS = ("CX", "CY", "CZ", "Cl", "Cm", "Cn")
LATERAL_COLUMNS = ("alpha_deg", "beta_deg", "status", "iterations", "CL", "CD", "Cm", "CY", "Cl", "Cn",
                   "CY_spread", "Cl_spread", "Cn_spread", "wall_time_s")


def case_name(alpha_deg: float, beta_deg: float) -> str:
    return f"alpha_{alpha_deg:+06.2f}_beta_{beta_deg:+06.2f}"


def body_coefficients(force_n, moment_n_m, fs: Freestream, tail: DuctedTail) -> dict[str, float]:
    """Body-axis coefficients (see the module docstring) of a tail-frame force [N] and moment [N m]."""
    f, m = np.asarray(force_n, dtype=float), np.asarray(moment_n_m, dtype=float)
    qs = 0.5 * fs.density_kg_m3 * fs.speed_m_s**2 * tail.span_m * tail.chord_m
    flip = np.array([-1.0, 1.0, -1.0])
    cf = f * flip / qs
    cm = m * flip / (qs * np.array([tail.span_m, tail.chord_m, tail.span_m]))
    return dict(zip(COEFFICIENTS, [float(v) + 0.0 for v in (*cf, *cm)]))


def lateral_coefficients(case_dir: str | Path, walls, fs: Freestream, tail: DuctedTail, window: int) -> dict:
    """Window means of the body-axis coefficients of the whole tail (the walls' ``forces`` objects
    summed), and the window spreads (max - min) of ``CY``, ``Cl``, ``Cn``."""
    total_f = total_m = None
    for w in walls:
        got = read_moments(case_dir, f"forces_{w}")
        if got is None or not len(got[0]):
            raise FileNotFoundError(f"{case_dir}: no output of forces_{w}")
        _, f, m = got
        n = len(f) if total_f is None else min(len(f), len(total_f))
        total_f = f[-n:] if total_f is None else total_f[-n:] + f[-n:]
        total_m = m[-n:] if total_m is None else total_m[-n:] + m[-n:]
    k = min(window, len(total_f))
    rows = [body_coefficients(total_f[i], total_m[i], fs, tail) for i in range(len(total_f) - k, len(total_f))]
    out = {c: float(np.mean([r[c] for r in rows])) for c in COEFFICIENTS}
    for c in ("CY", "Cl", "Cn"):
        out[f"{c}_spread"] = float(np.ptp([r[c] for r in rows]))
    return out


def derivatives(points: list[dict], mirror: bool = True) -> list[dict]:
    """Per alpha, ``CY_beta``, ``Cl_beta``, ``Cn_beta`` [1/rad] from the converged points: the central
    difference of the largest +beta / -beta pair, else the slope between the two betas nearest 0,
    else (one beta only, ``mirror``) the central difference with its mirror image, C(-beta) = -C(beta)
    of a left-right symmetric duct (``mirrored`` True in the row)."""
    out = []
    for alpha in sorted({p["alpha_deg"] for p in points}):
        pts = {p["beta_deg"]: p for p in points if p["alpha_deg"] == alpha and p["status"] == "converged"}
        pairs = [b for b in pts if b > 0 and -b in pts]
        mirrored = False
        if pairs:
            b1, b0 = max(pairs), -max(pairs)
        elif len(pts) >= 2:
            b0, b1 = sorted(sorted(pts, key=abs)[:2])
        elif len(pts) == 1 and next(iter(pts)) != 0.0 and mirror:
            (b1,) = pts  # the mirror image: C_Y, C_l, C_n (-beta) = -C (beta) for a left-right symmetric duct
            pts[-b1] = {c: -pts[b1][c] for c in ("CY", "Cl", "Cn")}
            b0, b1 = sorted((b1, -b1))
            mirrored = True
        else:
            continue
        d = math.radians(b1 - b0)
        row = {"alpha_deg": alpha, "beta_low_deg": b0, "beta_high_deg": b1, "mirrored": mirrored}
        row.update({f"{c}_beta": (pts[b1][c] - pts[b0][c]) / d for c in ("CY", "Cl", "Cn")})
        out.append(row)
    return out


def about_point(row: dict, point_m, tail: DuctedTail) -> dict:
    """The beta derivatives of ``row`` (about the origin) moved to ``point_m`` (x, z in the tail
    frame) [1/rad]: M_P = M_O - P x F with dF/dbeta along y alone (C_X and C_Z are even in beta for a
    left-right symmetric duct), so C_l_beta(P) = C_l_beta - z_P C_Y_beta / b and
    C_n_beta(P) = C_n_beta + x_P C_Y_beta / b (body axes: x and z flipped against the tail frame)."""
    x, z = float(point_m[0]), float(point_m[1])
    return {**row, "CY_beta": row["CY_beta"], "Cl_beta": row["Cl_beta"] - z * row["CY_beta"] / tail.span_m,
            "Cn_beta": row["Cn_beta"] + x * row["CY_beta"] / tail.span_m}


def lattice_derivatives(tail: DuctedTail, alpha_deg: float) -> dict[str, float]:
    """The vortex lattice's (:mod:`tailglide.aero.lateral`) derivatives about the CFD's reference
    point (the origin), at ``alpha_deg`` above zero lift (the NACA 00xx pair's geometric alpha)."""
    from tailglide.aero.lateral import duct_lateral_derivatives

    return duct_lateral_derivatives(tail, (0.0, 0.0), math.radians(alpha_deg))


def run_sideslip3d(out_dir: str | Path, alphas_deg, betas_deg, *, tail: DuctedTail | None = None,
                   speed_m_s: float = 60.0, altitude_m: float = 500.0, level: str = "coarse",
                   plate: Plate | None = None, numerics: Numerics = Numerics(), rule: Convergence = Convergence(),
                   resume: bool = False, progress=None, on_poll=None) -> dict:
    """Mesh the full model once, run every (alpha, beta), write the files of the module docstring.
    ``progress(i, n, result, lateral)`` after each case; ``on_poll`` as in
    :func:`~tailglide.cfd.polar3d.run_polar3d`. Returns the summary written."""
    tail = tail or DuctedTail()
    plate = plate or default_plate(tail)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    grid = [(float(a), float(b)) for a in alphas_deg for b in betas_deg]
    if not grid:
        raise ValueError("alphas_deg, betas_deg: allowed: at least one angle each")
    c = tail.chord_m
    re = Freestream.from_flight(speed_m_s, altitude_m, grid[0][0], c).reynolds
    mesh = mesh_for(out, tail, SnappySpec(reynolds=re, level=level, full=True), plate, resume)
    points = []
    for i, (alpha, beta) in enumerate(grid):
        fs = Freestream.from_flight(speed_m_s, altitude_m, alpha, c)
        case = out / case_name(alpha, beta)
        poll = None if on_poll is None else (lambda *a, _alpha=alpha: on_poll(_alpha, *a))
        r = run_case3d(case, mesh, fs, tail, numerics=numerics, rule=rule, resume=resume, on_poll=poll,
                       beta_deg=beta)
        lat = lateral_coefficients(case, mesh.walls, fs, tail, rule.window) if r.ok else {}
        save_text(case / "lateral.json", json.dumps(lat, indent=2) + "\n")
        point = {"alpha_deg": alpha, "beta_deg": beta, "status": r.status, "iterations": r.iterations,
                 "CL": r.CL, "CD": r.CD, "Cm": r.Cm, **{k: lat.get(k, math.nan) for k in LATERAL_COLUMNS[7:13]},
                 "wall_time_s": r.wall_time_s, "elements": r.elements, "y_plus": r.y_plus,
                 "case_dir": str(case)}
        points.append(point)
        if progress is not None:
            progress(i, len(grid), r, lat)
    summary = {"source": f"3-D RANS, full model (both side plates), {level} mesh "
                         f"({mesh.quality.get('cells', '?')} cells), NACA {tail.airfoil} pair, L1 = "
                         f"{tail.gap_chords:.4g} c, L2 = {tail.stagger_chords:.4g} c, V = {speed_m_s:g} m/s, "
                         f"H = {altitude_m:g} m (Re = {re:.4g}); body axes about the reference point, S = b c",
               "dimension": 3, "full": True, "geometry": {"tail": asdict(tail), "plate": asdict(plate)},
               "mesh": asdict(mesh), "convergence": asdict(rule), "numerics": asdict(numerics),
               "points": points, "derivatives": derivatives(points)}
    summary["lattice"] = {f"{a:g}": lattice_derivatives(tail, a) for a in sorted({p[0] for p in grid})}
    write_outputs(out, summary)
    return summary


def _csv(rows: list[dict], columns) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([f"{r[c]:.6g}" if isinstance(r[c], float) else r[c] for c in columns])
    return buf.getvalue()


def write_outputs(out: Path, summary: dict) -> None:
    save_text(out / "lateral.csv", _csv(summary["points"], LATERAL_COLUMNS))
    save_text(out / "derivatives.csv", _csv(summary["derivatives"], ("alpha_deg", "beta_low_deg", "beta_high_deg",
                                                                     "mirrored", "CY_beta", "Cl_beta", "Cn_beta")))
    save_text(out / "summary.json", json.dumps(summary, indent=2, default=float) + "\n")

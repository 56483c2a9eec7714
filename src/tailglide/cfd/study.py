"""Grid-convergence study: Richardson extrapolation and Roache's grid convergence index (GCI).

Procedure of Celik et al., "Procedure for estimation and reporting of uncertainty due to
discretization in CFD applications", J. Fluids Eng. 130 (2008) 078001, after Roache (1994, 1998):
three meshes, fine (1), medium (2), coarse (3), with representative cell size h = (A / N)^(1/2) in
2-D, (V / N)^(1/3) in 3-D; refinement ratios r21 = h2 / h1, r32 = h3 / h2; apparent order p from

    p = |ln|e32 / e21| + q(p)| / ln r21,  q(p) = ln((r21^p - s) / (r32^p - s)),  s = sign(e32 / e21)

(e21 = phi2 - phi1, e32 = phi3 - phi2), extrapolated value phi_ext = (r21^p phi1 - phi2) / (r21^p - 1),
and GCI_fine = 1.25 |(phi1 - phi2) / phi1| / (r21^p - 1). Convergence is monotonic when
0 < e21 / e32 < 1, oscillatory when the ratio is negative, divergent when it exceeds 1; for the last
two the extrapolation is not meaningful and Roache's fallback is used: p = the formal order (2)
with the safety factor 3.

The paper's check point (its Table 4): H = 500 m, V = 60 m/s, alpha = 8 deg, L1 = c, L2 = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: The paper's Table 4 (3-D Fluent, coefficients on S = b c): (CL, CD) per mesh.
PAPER_TABLE_4 = {"coarse": (0.7732, 0.0397), "medium": (0.7596, 0.0384), "fine": (0.7519, 0.0372)}


@dataclass(frozen=True)
class GridConvergence:
    """Result of :func:`grid_convergence` for one quantity."""

    phi: tuple[float, float, float]  # fine, medium, coarse
    cells: tuple[int, int, int]
    r21: float
    r32: float
    behaviour: str  # "monotonic", "oscillatory", "divergent"
    order: float
    extrapolated: float
    gci_fine: float  # relative, e.g. 0.01 = 1 %
    gci_medium: float


def grid_convergence(phi_fine: float, phi_medium: float, phi_coarse: float, n_fine: int, n_medium: int,
                     n_coarse: int, *, formal_order: float = 2.0, dimension: int = 2) -> GridConvergence:
    """Richardson extrapolation and GCI of one quantity on three meshes of ``dimension`` 2 or 3
    (see module docstring)."""
    if dimension not in (2, 3):
        raise ValueError(f"dimension = {dimension!r}: allowed: 2 or 3")
    h1, h2, h3 = (float(n) ** (-1.0 / dimension) for n in (n_fine, n_medium, n_coarse))
    r21, r32 = h2 / h1, h3 / h2
    if not (r21 > 1.0 and r32 > 1.0):
        raise ValueError(f"cells {n_fine}, {n_medium}, {n_coarse}: allowed: fine > medium > coarse")
    e21, e32 = phi_medium - phi_fine, phi_coarse - phi_medium
    ratio = e21 / e32 if e32 != 0 else math.inf
    if e21 == 0.0:
        behaviour = "monotonic"  # already converged between fine and medium
    elif 0.0 < ratio < 1.0:
        behaviour = "monotonic"
    elif ratio < 0.0:
        behaviour = "oscillatory"
    else:
        behaviour = "divergent"
    fs = 1.25
    if behaviour == "monotonic" and e21 != 0.0:
        s = 1.0 if e32 / e21 > 0 else -1.0
        p = formal_order
        for _ in range(200):
            q = math.log((r21**p - s) / (r32**p - s))
            p_new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
            if abs(p_new - p) < 1e-12:
                p = p_new
                break
            p = p_new
    else:
        p, fs = formal_order, 3.0
    extrap = (r21**p * phi_fine - phi_medium) / (r21**p - 1.0)
    gci21 = fs * abs(e21 / phi_fine) / (r21**p - 1.0) if phi_fine != 0 else math.nan
    gci32 = fs * abs(e32 / phi_medium) / (r32**p - 1.0) if phi_medium != 0 else math.nan
    return GridConvergence((phi_fine, phi_medium, phi_coarse), (n_fine, n_medium, n_coarse), r21, r32, behaviour,
                           p, extrap, gci21, gci32)


def mesh_study_table(results: dict, cells: dict, dimension: int = 2) -> tuple[list[list[str]], dict]:
    """Rows comparing this study's (CL, CD) per mesh with the paper's Table 4, and the GCI results.

    ``results[level] = (CL, CD)``, ``cells[level] = n``, levels ``coarse, medium, fine``.
    """
    gci = {}
    for j, name in enumerate(("CL", "CD")):
        gci[name] = grid_convergence(results["fine"][j], results["medium"][j], results["coarse"][j],
                                     cells["fine"], cells["medium"], cells["coarse"], dimension=dimension)
    rows = []
    for level in ("coarse", "medium", "fine"):
        cl, cd = results[level]
        pcl, pcd = PAPER_TABLE_4[level]
        rows.append([level, f"{cells[level]}", f"{cl:.4f}", f"{cd:.4f}", f"{pcl:.4f}", f"{pcd:.4f}"])
    rows.append(["extrapolated", "", f"{gci['CL'].extrapolated:.4f}", f"{gci['CD'].extrapolated:.4f}", "", ""])
    rows.append(["GCI fine", "", f"{100 * gci['CL'].gci_fine:.2f} %", f"{100 * gci['CD'].gci_fine:.2f} %", "", ""])
    rows.append(["apparent order", "", f"{gci['CL'].order:.2f}", f"{gci['CD'].order:.2f}", "", ""])
    rows.append(["convergence", "", gci["CL"].behaviour, gci["CD"].behaviour, "", ""])
    return rows, gci


#: Column names of :func:`mesh_study_table`'s rows.
COLUMNS = ("mesh", "cells", "CL", "CD", "paper CL", "paper CD")


def run_mesh_study(out_dir, *, tail=None, alpha_deg: float = 8.0, speed_m_s: float = 60.0, altitude_m: float = 500.0,
                   farfield_chords: float = 400.0, numerics=None, rule=None, progress=None) -> dict:
    """Coarse, medium and fine polars at one angle (the paper's check point by default).

    Returns ``{"results": {level: (CL, CD)}, "cells": {level: n}, "rows": ..., "gci": ...,
    "polars": {level: Polar}}`` and writes the rows to ``out_dir/mesh_study.csv``. Raises
    :class:`~tailglide.errors.AeroDataError` if a level fails.
    """
    from pathlib import Path

    from tailglide.cfd.case import Numerics
    from tailglide.cfd.polar import run_polar
    from tailglide.cfd.run import Convergence
    from tailglide.errors import AeroDataError
    from tailglide.geometry import DuctedTail
    from tailglide.io import save_text

    tail = tail or DuctedTail()
    out = Path(out_dir)
    results, cells, polars = {}, {}, {}
    for level in ("coarse", "medium", "fine"):
        polar = run_polar(out / level, [alpha_deg], tail=tail, speed_m_s=speed_m_s, altitude_m=altitude_m, level=level,
                          farfield_chords=farfield_chords, numerics=numerics or Numerics(), rule=rule or Convergence())
        (r,) = polar.results
        if not r.ok:
            raise AeroDataError(f"mesh study, {level} mesh: {r.status}: {r.message}")
        results[level], cells[level], polars[level] = (r.CL, r.CD), int(polar.mesh.info["n_cells"]), polar
        if progress is not None:
            progress(level, r, polar)
    rows, gci = mesh_study_table(results, cells)
    text = "\n".join([",".join(COLUMNS)] + [",".join(r) for r in rows]) + "\n"
    save_text(out / "mesh_study.csv", text)
    return {"results": results, "cells": cells, "rows": rows, "gci": gci, "polars": polars}

"""The 3-D mesh study at the paper's check point and its summary (Richardson, GCI beside Table 4).

:func:`run_mesh_study3d` runs a 3-D polar of one angle per level (``out/coarse``, ``out/medium``,
``out/fine``; resumable); :func:`summarize_study3d` reads the finished levels back and writes
the tables: ``mesh_study.csv`` (the rows of :func:`tailglide.cfd.study.mesh_study_table`, GCI with
h = N^(-1/3)) and ``mesh_levels.csv`` (cells, checkMesh verdict, layer coverage, y+, iterations,
seconds per iteration, wall time per level), and ``mesh_study_gci.json`` (both, with the
Richardson/GCI numbers of CL and CD). The summary runs on whatever levels are finished; the
GCI rows need all three converged.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from tailglide.cfd.study import COLUMNS, PAPER_TABLE_4, mesh_study_table
from tailglide.errors import AeroDataError
from tailglide.io import save_text

STUDY_LEVELS = ("coarse", "medium", "fine")
LEVEL_COLUMNS = ("mesh", "cells", "checkMesh", "max non-orthogonality [deg]", "layer coverage upper/lower/plate [%]",
                 "y+ mean", "y+ max", "status", "iterations", "s per iteration", "solver wall time [s]",
                 "mesh time [s]", "CL", "CD", "Cm", "CL upper", "CL lower", "CD plate")


def run_mesh_study3d(out_dir, *, tail=None, alpha_deg: float = 8.0, speed_m_s: float = 60.0,
                     altitude_m: float = 500.0, plate=None, levels=STUDY_LEVELS, numerics=None, rule=None,
                     resume: bool = False, progress=None, on_poll=None) -> dict:
    """One 3-D polar of ``alpha_deg`` per level in ``out_dir/<level>``; then :func:`summarize_study3d`.

    Every level is run even when an earlier one did not converge (its status says so)."""
    from tailglide.cfd.case import Numerics
    from tailglide.cfd.polar3d import run_polar3d
    from tailglide.cfd.run import Convergence

    out = Path(out_dir)
    for level in levels:
        polar = run_polar3d(out / level, [alpha_deg], tail=tail, speed_m_s=speed_m_s, altitude_m=altitude_m,
                            level=level, plate=plate, numerics=numerics or Numerics(), rule=rule or Convergence(),
                            resume=resume, on_poll=on_poll)
        if progress is not None:
            progress(level, polar.results[0], polar)
    return summarize_study3d(out, levels=levels)


def _level_row(level: str, summary: dict) -> dict:
    mesh, (point,) = summary["mesh"], summary["points"]
    q, layers = mesh.get("quality", {}), mesh.get("layers", {})
    yp = list(point.get("y_plus", {}).values())
    it = int(point["iterations"])
    els = point.get("elements", {})
    return {"mesh": level, "cells": int(q.get("cells", 0)), "checkMesh": "OK" if q.get("ok") else
            f"{q.get('failed_checks')} failed", "max non-orthogonality [deg]": q.get("max_non_orthogonality_deg",
                                                                                      math.nan),
            "layer coverage upper/lower/plate [%]": "/".join(f"{layers.get(w, {}).get('coverage_pct', math.nan):.0f}"
                                                             for w in ("upper", "lower", "plate")),
            "y+ mean": sum(v["mean"] for v in yp) / len(yp) if yp else math.nan,
            "y+ max": max((v["max"] for v in yp), default=math.nan), "status": point["status"], "iterations": it,
            "s per iteration": point["wall_time_s"] / it if it else math.nan,
            "solver wall time [s]": point["wall_time_s"], "mesh time [s]": mesh.get("mesh_time_s", math.nan),
            "CL": point["CL"], "CD": point["CD"], "Cm": point["Cm"],
            "CL upper": els.get("upper", {}).get("CL", math.nan), "CL lower": els.get("lower", {}).get("CL", math.nan),
            "CD plate": els.get("plate", {}).get("CD", math.nan)}


def _csv(columns, rows) -> str:
    def cell(v):
        if isinstance(v, float):
            return "" if math.isnan(v) else f"{v:.6g}"
        return str(v)

    return "\n".join([",".join(f'"{c}"' if "," in c else c for c in columns)]
                     + [",".join(cell(r[c]) if isinstance(r, dict) else cell(r[i]) for i, c in enumerate(columns))
                        for r in rows]) + "\n"


def summarize_study3d(out_dir, *, levels=STUDY_LEVELS, data_dir=None) -> dict:
    """Read the levels of a 3-D study; write ``mesh_levels.csv`` and (all three converged)
    ``mesh_study.csv`` into ``data_dir`` (default ``out_dir``). Returns ``{"levels": [rows],
    "rows": GCI rows or [], "gci": {...} or {}}``. Raises :class:`AeroDataError` when no level
    has a summary yet."""
    out = Path(out_dir)
    dest = Path(data_dir) if data_dir is not None else out
    rows = []
    for level in levels:
        path = out / level / "summary.json"
        if path.is_file():
            try:
                rows.append(_level_row(level, json.loads(path.read_text())))
            except (ValueError, KeyError, TypeError) as exc:
                raise AeroDataError(f"{path}: not a summary of `tailglide cfd run --dimension 3` ({exc!r})") from None
    if not rows:
        raise AeroDataError(f"{out}: no finished level (no <level>/summary.json of {', '.join(levels)})")
    save_text(dest / "mesh_levels.csv", _csv(LEVEL_COLUMNS, rows))
    done = {r["mesh"]: r for r in rows if r["status"] == "converged"}
    result = {"levels": rows, "rows": [], "gci": {}}
    if all(level in done for level in STUDY_LEVELS):
        table, gci = mesh_study_table({k: (done[k]["CL"], done[k]["CD"]) for k in STUDY_LEVELS},
                                      {k: done[k]["cells"] for k in STUDY_LEVELS}, dimension=3)
        save_text(dest / "mesh_study.csv", "\n".join([",".join(COLUMNS)] + [",".join(r) for r in table]) + "\n")
        from dataclasses import asdict

        data = {"dimension": 3, "paper_table_4": PAPER_TABLE_4, "levels": rows,
                "gci": {k: asdict(v) for k, v in gci.items()}}
        save_text(dest / "mesh_study_gci.json", json.dumps(data, indent=2, default=float) + "\n")
        result["rows"], result["gci"] = table, gci
    return result


__all__ = ["PAPER_TABLE_4", "STUDY_LEVELS", "run_mesh_study3d", "summarize_study3d"]

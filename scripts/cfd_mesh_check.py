"""Is the reference of the error table mesh-converged where the built-in model misses it? The 2-D
RANS of the 16-shape campaign ran on the coarse level; this runs held-out shapes where the model
(turbulent sections + circulation coupling) misses the Cm target at 10 deg, and the isolated
NACA 0012 at 8 and 10 deg, on the medium and fine levels (the levels of the mesh study, same
first cell), and writes them beside the coarse values::

    python scripts/cfd_mesh_check.py --work results/mesh_check            # runs 10 cases, ~20 min on 2 cores
    python scripts/cfd_mesh_check.py --work results/mesh_check --collect  # only gathers what is there

Each case is ``tailglide cfd run SHAPE.toml --alpha A --level L --procs 1`` (the shape's scenario is
``examples/paper_baseline.toml`` with its L1 and L2), two at a time. Writes
``docs/data/cfd_mesh_check.csv`` (``--csv`` to change).
"""

from __future__ import annotations

import argparse
import csv
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: (name, L1 / c, L2 / c, angles): held-out shapes missed at 10 deg, and the isolated section.
CASES = (("shape_1.029_-0.145", 1.029, -0.145, (10.0,)), ("shape_0.395_+0.546", 0.395, 0.546, (10.0,)),
         ("shape_0.302_-0.339", 0.302, -0.339, (10.0,)), ("naca0012", None, None, (8.0, 10.0)))
LEVELS = ("medium", "fine")
COARSE_PAIRS = ROOT / "docs" / "data" / "cfd_16shapes_cases.csv"
COARSE_SINGLE = ROOT / "docs" / "data" / "cfd_polar_naca0012.csv"
FIELDS = ("case", "l1_c", "l2_c", "alpha_deg", "level", "cells", "status", "iterations", "CL", "CD", "Cm")


def _scenario(work: Path, l1: float, l2: float) -> Path:
    text = (ROOT / "examples" / "paper_baseline.toml").read_text()
    text = re.sub(r"(?m)^l1_c = \S+", f"l1_c = {l1}", text)
    text = re.sub(r"(?m)^l2_c = \S+", f"l2_c = {l2}", text)
    path = work / f"shape_{l1}_{l2}.toml"
    path.write_text(text)
    return path


def _run(work: Path, name: str, l1, l2, angles, level: str) -> None:
    out = work / f"{name}_{level}"
    if (out / "points.csv").exists():
        return
    shape = ["--single", "0012"] if l1 is None else [str(_scenario(work, l1, l2))]
    cmd = ["tailglide", "cfd", "run", *shape, "--alpha", ",".join(f"{a:g}" for a in angles), "--level", level,
           "--procs", "1", "--out", str(out)]
    with open(work / f"{name}_{level}.log", "w") as log:
        subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, check=False)


def _cells(work: Path, name: str, level: str) -> str:
    log = work / f"{name}_{level}.log"
    found = re.search(r"mesh: (\d+) cells", log.read_text()) if log.exists() else None
    return found[1] if found else ""


def _coarse(name: str, l1, l2, alpha: float) -> dict:
    if l1 is None:
        rows = [r for r in csv.DictReader(COARSE_SINGLE.open()) if float(r["alpha_deg"]) == alpha]
    else:
        lines = [line for line in COARSE_PAIRS.open() if not line.startswith("#")]
        rows = [r for r in csv.DictReader(lines) if abs(float(r["l1_c"]) - l1) < 1e-9
                and abs(float(r["l2_c"]) - l2) < 1e-9 and float(r["alpha_deg"]) == alpha]
    r = rows[0]
    return {"status": r["status"], "iterations": r["iterations"], "CL": r["CL"], "CD": r["CD"], "Cm": r["Cm"]}


def collect(work: Path) -> list[dict]:
    rows = []
    for name, l1, l2, angles in CASES:
        for alpha in angles:
            rows.append({"case": name, "l1_c": "" if l1 is None else l1, "l2_c": "" if l2 is None else l2,
                         "alpha_deg": alpha, "level": "coarse", "cells": "", **_coarse(name, l1, l2, alpha)})
            for level in LEVELS:
                points = work / f"{name}_{level}" / "points.csv"
                if not points.exists():
                    continue
                for p in csv.DictReader(points.open()):
                    if float(p["alpha_deg"]) == alpha:
                        rows.append({"case": name, "l1_c": rows[-1]["l1_c"], "l2_c": rows[-1]["l2_c"],
                                     "alpha_deg": alpha, "level": level, "cells": _cells(work, name, level),
                                     **{k: p[k] for k in ("status", "iterations", "CL", "CD", "Cm")}})
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, required=True, help="directory of the cases")
    parser.add_argument("--collect", action="store_true", help="do not run: gather the cases already in --work")
    parser.add_argument("--csv", type=Path, default=ROOT / "docs" / "data" / "cfd_mesh_check.csv")
    args = parser.parse_args(argv)
    args.work.mkdir(parents=True, exist_ok=True)
    if not args.collect:
        jobs = [(name, l1, l2, angles, level) for name, l1, l2, angles in CASES for level in LEVELS]
        with ThreadPoolExecutor(2) as pool:
            list(pool.map(lambda job: _run(args.work, *job), jobs))
    rows = collect(args.work)
    from tailglide.io import save_text

    head = ("# 2-D RANS (OpenFOAM v1912 simpleFoam, k-omega SST, fully turbulent), 60 m/s at 500 m, c = 0.2 m,\n"
            "# far field 400 c: the coarse level from the campaign files, medium and fine from\n"
            "# python scripts/cfd_mesh_check.py (Cm of a pair about its reference point, of the section about c/4)\n")
    lines = [",".join(FIELDS)] + [",".join(str(r[k]) for k in FIELDS) for r in rows]
    save_text(args.csv, head + "\n".join(lines) + "\n")
    for r in rows:
        print(f"{r['case']:20s} {float(r['alpha_deg']):4.0f} {r['level']:7s} {r['status']:13s} CL {float(r['CL']):.4f} "
              f"CD {float(r['CD']):.5f} Cm {float(r['Cm']):+.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

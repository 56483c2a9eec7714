"""Polars of the isolated NACA 0012 from the project's own 2-D RANS, for ``[aero] section_data = "rans"``.

The error table of the built-in model (README, "CFD against the built-in model") scores it against
fully turbulent k-omega SST; its section data are NeuralFoil's, whose viscous moment is 1.5-2 times
SST's and whose lift levels off earlier towards stall. This runs the same RANS (OpenFOAM v1912
simpleFoam, k-omega SST, fully turbulent, the coarse level of the 2-D mesh study, far field 400 c)
on the isolated section over alpha 1..16 deg at five chord Reynolds numbers, and writes every case
(failed ones with their status) to ``src/tailglide/aero/data/sections_rans_naca0012.csv``, which
:mod:`tailglide.aero.sections_rans` reads::

    python scripts/make_rans_sections.py --work results/rans_sections            # 80 cases, ~40 min on 2 cores
    python scripts/make_rans_sections.py --work results/rans_sections --collect  # only gathers what is there

Each run is ``tailglide cfd run --single 0012 --alpha A1,A2,... --level coarse --procs 1
--reynolds RE --out WORK/re<RE>_<odd|even>``, two at a time; cases already in ``--work`` (any
``*/alpha_*/result.json``) are not run again. Only the NACA 0012 (symmetric: negative angles are
its mirror image) is shipped.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
AIRFOIL = "0012"
#: Chord Reynolds numbers: factors of two around the campaign's (60 m/s at 500 m, c = 0.2 m).
REYNOLDS = (2.0e5, 4.0e5, 789739.9446515657, 1.6e6, 3.2e6)
ALPHA_DEG = tuple(float(a) for a in range(1, 17))
FIELDS = ("airfoil", "reynolds", "alpha_deg", "status", "iterations", "cl", "cd", "cm")
OUT = ROOT / "src" / "tailglide" / "aero" / "data" / "sections_rans_naca0012.csv"


def _cases(work: Path) -> dict:
    """Every finished case in ``work``: {(Re rounded, alpha): result.json contents}."""
    found = {}
    for path in sorted(work.glob("*/alpha_*/result.json")):
        r = json.loads(path.read_text())
        found[(round(float(r["reynolds"])), float(r["alpha_deg"]))] = r
    return found


def _run(work: Path, reynolds: float, angles: list[float], tag: str) -> None:
    if not angles:
        return
    out = work / f"re{reynolds:.0f}_{tag}"
    cmd = ["tailglide", "cfd", "run", "--single", AIRFOIL, "--alpha", ",".join(f"{a:g}" for a in angles),
           "--level", "coarse", "--procs", "1", "--reynolds", repr(reynolds), "--out", str(out)]
    with open(work / f"re{reynolds:.0f}_{tag}.log", "w") as log:
        subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, check=False)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, required=True, help="directory of the cases")
    parser.add_argument("--collect", action="store_true", help="do not run: gather the cases already in --work")
    parser.add_argument("--csv", type=Path, default=OUT)
    args = parser.parse_args(argv)
    args.work.mkdir(parents=True, exist_ok=True)
    if not args.collect:
        done = _cases(args.work)
        jobs = []
        for re in REYNOLDS:
            missing = [a for a in ALPHA_DEG if (round(re), a) not in done]
            jobs += [(re, missing[0::2], "odd"), (re, missing[1::2], "even")]
        with ThreadPoolExecutor(2) as pool:
            list(pool.map(lambda job: _run(args.work, *job), jobs))
    cases = _cases(args.work)
    rows = [cases[k] for k in sorted(cases) if any(abs(k[0] - re) < 1.0 for re in REYNOLDS) and k[1] in ALPHA_DEG]
    from tailglide.io import save_text

    head = ("# Isolated NACA 0012, 2-D RANS: OpenFOAM v1912 simpleFoam, k-omega SST, fully turbulent, coarse level of\n"
            "# the 2-D mesh study, far field 400 c, c = 0.2 m; cm about the quarter chord, nose-up positive.\n"
            "# Made by python scripts/make_rans_sections.py (read by tailglide.aero.sections_rans).\n")
    lines = [",".join(FIELDS)] + [",".join([AIRFOIL, repr(float(r["reynolds"])), f"{float(r['alpha_deg']):g}",
                                            r["status"], str(r["iterations"]),
                                            *(repr(float(r[k])) for k in ("CL", "CD", "Cm"))]) for r in rows]
    save_text(args.csv, head + "\n".join(lines) + "\n")
    for r in rows:
        print(f"Re {float(r['reynolds']):9.4g} {float(r['alpha_deg']):4.0f} {r['status']:13s} CL {float(r['CL']):.4f} "
              f"CD {float(r['CD']):.5f} Cm {float(r['Cm']):+.4f}")
    missing = [(re, a) for re in REYNOLDS for a in ALPHA_DEG if (round(re), a) not in cases]
    if missing:
        print(f"{len(missing)} of {len(REYNOLDS) * len(ALPHA_DEG)} cases not run yet", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

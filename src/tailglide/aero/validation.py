"""The built-in 2-D model against the shipped 2-D RANS campaign, shape by shape and angle by angle.

Reference: ``docs/data/cfd_16shapes_cases.csv`` (OpenFOAM v1912 simpleFoam, k-omega SST, fully
turbulent, coarse meshes; 16 shapes over L1 0.3-1.2 c, L2 -1..+1 c at alpha 0, 4, 8, 10 deg,
60 m/s, 500 m; the command that made it is in docs/cfd.md). Like for like, the model runs with
``span_model = "2d"`` (per unit span) and, for the turbulent RANS, ``transition = "turbulent"``.

**Split, fixed before any change of the model was scored.** The campaign lists the baseline, the
paper's optimum, then the 14 Latin-hypercube shapes; the baseline and the 1st, 3rd, ... 13th
hypercube shapes are the *design* part (used to look for causes and check fixes), the paper's
optimum and the 2nd, 4th, ... 14th hypercube shapes are *held out* (only scored).

**Target** (pre-stall, alpha <= 10 deg): CL within 5 % (0.03 absolute where |CL| < 0.6), CD within
15 %, Cm about the reference point within 0.01.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from tailglide.geometry import DuctedTail

#: (L1 / c, L2 / c) in the order of the campaign's ``--shapes`` list (docs/cfd.md).
CAMPAIGN_SHAPES = ((1.0, 0.0), (0.389, -0.848), (0.481, -0.806), (1.029, -0.145), (0.984, 0.815),
                   (1.103, -0.542), (1.182, 0.367), (0.395, 0.546), (0.756, 0.596), (0.302, -0.339),
                   (0.516, 0.094), (0.93, -0.889), (0.593, 0.869), (0.707, -0.679), (0.85, 0.234),
                   (0.656, -0.085))
_LHS = CAMPAIGN_SHAPES[2:]
DESIGN_SHAPES = (CAMPAIGN_SHAPES[0], *_LHS[0::2])
HELD_OUT_SHAPES = (CAMPAIGN_SHAPES[1], *_LHS[1::2])
CL_REL, CL_ABS, CL_ABS_BELOW = 0.05, 0.03, 0.6
CD_REL, CM_ABS = 0.15, 0.01
ALPHA_MAX_DEG = 10.0


@dataclass(frozen=True)
class Point:
    """One shape and angle: the RANS and the model's coefficients (Cm about the reference point)."""

    l1_c: float
    l2_c: float
    alpha_deg: float
    part: str  # "design" or "held-out"
    cl_rans: float
    cd_rans: float
    cm_rans: float
    cl: float
    cd: float
    cm: float

    @property
    def cl_ok(self) -> bool:
        d = abs(self.cl - self.cl_rans)
        return d <= CL_ABS if abs(self.cl_rans) < CL_ABS_BELOW else d <= CL_REL * abs(self.cl_rans)

    @property
    def cd_ok(self) -> bool:
        return abs(self.cd - self.cd_rans) <= CD_REL * self.cd_rans

    @property
    def cm_ok(self) -> bool:
        return abs(self.cm - self.cm_rans) <= CM_ABS


def read_cases(path: str | Path) -> list[dict]:
    """Converged rows of a campaign cases CSV (comment lines starting with '#')."""
    with open(path) as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    return [r for r in rows if r["status"] == "converged"]


def _part(l1: float, l2: float) -> str:
    key = (round(l1, 3), round(l2, 3))
    if key in DESIGN_SHAPES:
        return "design"
    if key in HELD_OUT_SHAPES:
        return "held-out"
    raise ValueError(f"shape L1 = {l1} c, L2 = {l2} c: not one of the campaign's 16 shapes")


def compare(cases_csv: str | Path, *, transition: str = "turbulent", coupling: str = "none",
            section_data: str = "neuralfoil", chord_m: float = 0.2) -> list[Point]:
    """The built-in 2-D model (``transition``, ``coupling``, ``section_data``) at every converged
    RANS point with alpha <= 10 deg."""
    from tailglide.aero.builtin import builtin_aero

    points = []
    for r in read_cases(cases_csv):
        alpha = float(r["alpha_deg"])
        if alpha > ALPHA_MAX_DEG:
            continue
        l1, l2 = float(r["l1_c"]), float(r["l2_c"])
        tail = DuctedTail(chord_m=chord_m, gap_m=l1 * chord_m, stagger_m=l2 * chord_m)
        table = builtin_aero(tail, span_model="2d", transition=transition, coupling=coupling,
                             section_data=section_data).table
        cl, cd, cm = (float(v[0]) for v in table.coefficients([math.radians(alpha)], [float(r["reynolds"])]))
        points.append(Point(l1, l2, alpha, _part(l1, l2), float(r["CL"]), float(r["CD"]), float(r["Cm"]), cl, cd, cm))
    return sorted(points, key=lambda p: (p.part != "design", CAMPAIGN_SHAPES.index((p.l1_c, p.l2_c)), p.alpha_deg))


def score(points: list[Point], part: str | None = None) -> dict:
    """Share of points within the target per coefficient, all three at once, and the worst errors
    (CL relative where |CL_RANS| >= 0.6, CL absolute below, CD relative, Cm absolute)."""
    pts = [p for p in points if part is None or p.part == part]
    if not pts:
        raise ValueError(f"part = {part!r}: no points")
    big = [p for p in pts if abs(p.cl_rans) >= CL_ABS_BELOW]
    small = [p for p in pts if abs(p.cl_rans) < CL_ABS_BELOW]
    n = len(pts)
    return {
        "n": n,
        "cl_ok": sum(p.cl_ok for p in pts) / n, "cd_ok": sum(p.cd_ok for p in pts) / n,
        "cm_ok": sum(p.cm_ok for p in pts) / n, "all_ok": sum(p.cl_ok and p.cd_ok and p.cm_ok for p in pts) / n,
        "cl_rel_max": max((abs(p.cl / p.cl_rans - 1) for p in big), default=0.0),
        "cl_abs_max": max((abs(p.cl - p.cl_rans) for p in small), default=0.0),
        "cd_rel_max": max(abs(p.cd / p.cd_rans - 1) for p in pts),
        "cd_rel_mean": sum(p.cd / p.cd_rans - 1 for p in pts) / n,
        "cm_abs_max": max(abs(p.cm - p.cm_rans) for p in pts),
        "cm_abs_rms": math.sqrt(sum((p.cm - p.cm_rans) ** 2 for p in pts) / n),
    }


def _cl_text(p: Point) -> str:
    if abs(p.cl_rans) < CL_ABS_BELOW:
        return f"{p.cl - p.cl_rans:+.3f}"
    return f"{100 * (p.cl / p.cl_rans - 1):+.1f} %"


def markdown_table(points_by_setting: dict[str, list[Point]]) -> str:
    """Per shape and angle: RANS CL, CD, Cm and each setting's CL error (relative, or absolute
    where |CL| < 0.6), CD error [%] and Cm error; a point outside the target is marked *."""
    names = list(points_by_setting)
    head = "| part | L1 / c | L2 / c | α [°] | RANS CL | CD | Cm | " + " | ".join(
        f"{n}: ΔCL | ΔCD | ΔCm" for n in names) + " |"
    lines = [head, "|" + "---|" * (7 + 3 * len(names))]
    for k, p in enumerate(points_by_setting[names[0]]):
        cells = [p.part, f"{p.l1_c:g}", f"{p.l2_c:+g}", f"{p.alpha_deg:g}", f"{p.cl_rans:.3f}", f"{p.cd_rans:.4f}",
                 f"{p.cm_rans:+.4f}"]
        for n in names:
            q = points_by_setting[n][k]
            cells += [_cl_text(q) + ("" if q.cl_ok else " *"),
                      f"{100 * (q.cd / q.cd_rans - 1):+.0f} %" + ("" if q.cd_ok else " *"),
                      f"{q.cm - q.cm_rans:+.4f}" + ("" if q.cm_ok else " *")]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def score_table(points_by_setting: dict[str, list[Point]], parts=("held-out", "design")) -> str:
    """Scores of each setting on ``parts``, as a Markdown table."""
    lines = ["| setting | part | points | CL ok | CD ok | Cm ok | all three | max CL err (rel / abs) | "
             "max CD err | mean CD err | max Cm err | rms Cm err |", "|" + "---|" * 12]
    for name, pts in points_by_setting.items():
        for part in parts:
            s = score(pts, part)
            lines.append(f"| {name} | {part} | {s['n']} | {100 * s['cl_ok']:.0f} % | {100 * s['cd_ok']:.0f} % | "
                         f"{100 * s['cm_ok']:.0f} % | {100 * s['all_ok']:.0f} % | {100 * s['cl_rel_max']:.1f} % / "
                         f"{s['cl_abs_max']:.3f} | {100 * s['cd_rel_max']:.0f} % | {100 * s['cd_rel_mean']:+.0f} % | "
                         f"{s['cm_abs_max']:.4f} | {s['cm_abs_rms']:.4f} |")
    return "\n".join(lines)

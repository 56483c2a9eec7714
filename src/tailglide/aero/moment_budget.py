"""Where the pitching-moment error of the built-in 2-D model comes from, term by term.

The pair's moment about the reference point is, per element i (quarter chord at ``r_i``, on
S c, nose-up positive, x aft and z up):

    Cm = sum_i [ CL_i (-z_i sin a - x_i cos a) + CD_i (z_i cos a - x_i sin a) + cm_i ] / c

* **lift x arm**: the element's lift at its quarter chord;
* **drag x arm**: its streamwise force at its quarter chord (in a 2-D pair this holds the
  inviscid push of one element forward and the other back, which cancel in CD but not in Cm);
* **own moment** ``cm_i``: the element's moment about its own quarter chord (section viscous
  moment and the interference moment in the model).

The RANS campaign (``docs/data/cfd_16shapes_cases.csv``) gives each element's CL, CD and Cm about
the reference point, so its own moment is what is left after the two arms; the model's terms come
from :class:`~tailglide.aero.builtin.BuiltinAero`'s element arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tailglide.geometry import DuctedTail

TERMS = ("lift x arm", "drag x arm", "own moment")


@dataclass(frozen=True)
class Budget:
    """One shape and angle: each term (summed over the elements) of the RANS and of the model."""

    l1_c: float
    l2_c: float
    alpha_deg: float
    part: str
    rans: tuple[float, float, float]
    model: tuple[float, float, float]

    @property
    def error(self) -> tuple[float, float, float]:
        """Model less RANS, per term."""
        return tuple(m - r for m, r in zip(self.model, self.rans))


def arm_terms(tail: DuctedTail, alpha_rad: float, cl, cd) -> tuple[np.ndarray, np.ndarray]:
    """Per element (upper, lower): moment of its lift and of its streamwise force at its quarter
    chord about the reference point, on S c."""
    r = tail.quarter_chord_points_m() / tail.chord_m
    sa, ca = math.sin(alpha_rad), math.cos(alpha_rad)
    cl, cd = np.asarray(cl, dtype=float), np.asarray(cd, dtype=float)
    return cl * (-r[:, 1] * sa - r[:, 0] * ca), cd * (r[:, 1] * ca - r[:, 0] * sa)


def _at(aero, array: np.ndarray, alpha_rad: float, reynolds: float) -> np.ndarray:
    """Element array (n_re, n_alpha, 2) at one angle and Reynolds number (linear in alpha and
    log10 Re, like the table)."""
    t = aero.table
    per_re = np.array([[np.interp(alpha_rad, t.alpha_rad, array[j, :, i]) for i in range(2)]
                       for j in range(t.log10_reynolds.size)])
    return np.array([np.interp(math.log10(reynolds), t.log10_reynolds, per_re[:, i]) for i in range(2)])


def budgets(cases_csv: str | Path, *, transition: str = "turbulent", coupling: str = "none",
            section_data: str = "neuralfoil", chord_m: float = 0.2) -> list[Budget]:
    """The three terms of the RANS and of the built-in 2-D model at every converged point with
    alpha <= 10 deg of the campaign (per element in the RANS: ``CL_upper`` .. ``Cm_lower``)."""
    from tailglide.aero.builtin import builtin_aero
    from tailglide.aero.validation import ALPHA_MAX_DEG, _part, read_cases

    out = []
    for r in read_cases(cases_csv):
        alpha_deg = float(r["alpha_deg"])
        if alpha_deg > ALPHA_MAX_DEG:
            continue
        l1, l2 = float(r["l1_c"]), float(r["l2_c"])
        tail = DuctedTail(chord_m=chord_m, gap_m=l1 * chord_m, stagger_m=l2 * chord_m)
        a, re = math.radians(alpha_deg), float(r["reynolds"])
        cl_r = [float(r["CL_upper"]), float(r["CL_lower"])]
        cd_r = [float(r["CD_upper"]), float(r["CD_lower"])]
        cm_r = np.array([float(r["Cm_upper"]), float(r["Cm_lower"])])
        lift_r, drag_r = arm_terms(tail, a, cl_r, cd_r)
        aero = builtin_aero(tail, span_model="2d", transition=transition, coupling=coupling, section_data=section_data)
        cl_m, cd_m, cm_m = (_at(aero, x, a, re) for x in (aero.element_cl, aero.element_cd, aero.element_cm))
        lift_m, drag_m = arm_terms(tail, a, cl_m, cd_m)
        rans = (float(lift_r.sum()), float(drag_r.sum()), float((cm_r - lift_r - drag_r).sum()))
        model = (float(lift_m.sum()), float(drag_m.sum()), float(cm_m.sum()))
        out.append(Budget(l1, l2, alpha_deg, _part(l1, l2), rans, model))
    return out


def groups(points: list[Budget], alphas=(8.0, 10.0)) -> dict[tuple[str, str], list[Budget]]:
    """The points at ``alphas`` by part and stagger: upper element aft (L2 < 0) or level or ahead."""
    out: dict[tuple[str, str], list[Budget]] = {}
    for p in points:
        if p.alpha_deg in alphas:
            out.setdefault((p.part, "L2 < 0" if p.l2_c < 0 else "L2 >= 0"), []).append(p)
    return dict(sorted(out.items()))


def markdown_table(points_by_setting: dict[str, list[Budget]], alphas=(8.0, 10.0)) -> str:
    """Mean model-less-RANS error of each term and of the total at ``alphas``, per setting, part
    and stagger sign (the total is the error of the model's Cm)."""
    lines = ["| model | part | stagger | points | ΔCm | " + " | ".join(f"Δ {t}" for t in TERMS) + " |",
             "|" + "---|" * (5 + len(TERMS))]
    for name, pts in points_by_setting.items():
        for (part, stagger), grp in groups(pts, alphas).items():
            err = np.array([p.error for p in grp])
            lines.append(f"| {name} | {part} | {stagger.replace('>=', '≥')} | {len(grp)} | "
                         f"{err.sum(axis=1).mean():+.4f} | " + " | ".join(f"{v:+.4f}" for v in err.mean(axis=0)) + " |")
    return "\n".join(lines)

"""Section polars from the project's own 2-D RANS (``[aero] section_data = "rans"``).

The built-in model's section data are NeuralFoil's; the RANS it is scored against (k-omega SST,
fully turbulent) disagrees with NeuralFoil and XFOIL on the isolated section itself: SST's
viscous nose-up moment is 1.7-2.1 times smaller at 8-12 deg (NACA 0012 at Re 7.9e5: cm 0.0078
against 0.0132 at 8 deg) and its lift goes on rising where NeuralFoil's levels off (1.29 against
1.19 at 14 deg).
Neither is known to be the truth for a decoy nobody has tested; for a like-for-like comparison
with the RANS, and for users who trust it more, this module builds the section polar from the
same RANS run on the isolated section (``data/sections_rans_naca0012.csv``, made by
``scripts/make_rans_sections.py``: simpleFoam, coarse level of the 2-D mesh study, alpha 1..16 deg
at five Reynolds numbers 2e5 .. 3.2e6).

Construction, on the grid of the turbulent NeuralFoil polar (which it keeps outside the RANS's
range):

* at each Reynolds number run, the RANS less NeuralFoil at the converged angles from 1 deg up to
  the first that did not converge (or the last run), mirrored to negative angles (the section is
  symmetric: cl and cm odd, cd even; at alpha = 0 the cl and cm increments are 0 and the cd
  increment is the 1 deg one), linear in alpha between them, and faded linearly to zero over
  :data:`FADE_DEG` beyond the last angle on both sides, so post-stall the polar is NeuralFoil's
  (AeroSandbox's 360-degree model) again;
* between Reynolds numbers run, linear in log10 Re; below the lowest and above the highest, the
  increment of the nearest one (the table runs from 3.2e4 to 5.6e6);
* the polar is NeuralFoil plus that increment, looked up at the RANS's own Reynolds numbers, so
  at the RANS's angles and Reynolds numbers it returns the RANS.
"""

from __future__ import annotations

import csv
import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tailglide.aero.sections import SectionPolar, _code, _transition, bilinear, section_polar
from tailglide.errors import AeroDataError

DATA_FILE = Path(__file__).with_name("data") / "sections_rans_naca0012.csv"
#: Section data of the built-in model: NeuralFoil's, or NeuralFoil's corrected to the RANS.
SECTION_DATA = ("neuralfoil", "rans")
#: Angle range [deg] over which the RANS increment fades to zero beyond the last converged angle.
FADE_DEG = 4.0
#: Version of the construction below (part of the built-in model's cache key with the data file).
VERSION = "1"


@functools.lru_cache(maxsize=1)
def read_points(path: str | Path = DATA_FILE) -> dict:
    """The RANS cases of the shipped file: ``{airfoil: {reynolds: {alpha_deg: (cl, cd, cm) or None}}}``
    (``None`` for a case that did not converge)."""
    out: dict = {}
    try:
        with open(path) as fh:
            rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    except OSError as exc:
        raise AeroDataError(f"section_data = 'rans': cannot read {str(path)!r} ({exc.strerror or exc})") from exc
    for n, r in enumerate(rows, start=1):
        try:
            values = (float(r["cl"]), float(r["cd"]), float(r["cm"])) if r["status"] == "converged" else None
            key = float(r["reynolds"]), float(r["alpha_deg"])
        except (KeyError, TypeError, ValueError) as exc:
            raise AeroDataError(f"{str(path)!r}, data row {n}: {exc}; allowed: the columns "
                                "airfoil, reynolds, alpha_deg, status, iterations, cl, cd, cm with numbers") from exc
        if values is not None and not all(np.isfinite(values)):
            raise AeroDataError(f"{str(path)!r}, data row {n}: a converged case with a non-finite coefficient")
        out.setdefault(r["airfoil"], {}).setdefault(key[0], {})[key[1]] = values
    return out


def rans_airfoils() -> tuple[str, ...]:
    """Four-digit codes with a RANS polar shipped."""
    return tuple(sorted(read_points()))


def attached_run(points: dict) -> tuple[np.ndarray, np.ndarray]:
    """Angles [deg] (increasing, > 0) and coefficients (n, 3) of the converged cases from the
    smallest angle up to the first gap (a case that did not converge, or one not run)."""
    angles = sorted(a for a in points if a > 0.0)
    if not angles or points[angles[0]] is None:
        return np.empty(0), np.empty((0, 3))
    run = [angles[0]]
    step = min(np.diff(angles), default=1.0)
    for a in angles[1:]:
        if points[a] is None or a - run[-1] > step + 1e-9:
            break
        run.append(a)
    return np.array(run), np.array([points[a] for a in run])


@dataclass(frozen=True, eq=False)
class RansCorrectedPolar(SectionPolar):
    """A turbulent NeuralFoil polar plus the RANS increment (module docstring). :meth:`coefficients`
    adds the increment looked up at the very Reynolds numbers of the RANS (linear in log10 Re
    between them), so at a RANS case it returns the RANS; the arrays ``cl``, ``cd``, ``cm`` hold
    the same sum on the polar's own grid."""

    base: SectionPolar | None = None
    rans_log10_reynolds: np.ndarray | None = None  # (n_r,) the RANS's Reynolds numbers
    increment: np.ndarray | None = None  # (n_r, 3, n_alpha) on the polar's alpha grid

    def coefficients(self, alpha_rad, reynolds) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = self.base.coefficients(alpha_rad, reynolds)
        a, re = np.broadcast_arrays(np.asarray(alpha_rad, dtype=float), np.asarray(reynolds, dtype=float))
        i, i1, fa, bad = self.alpha_cell(a)
        lr = self.rans_log10_reynolds  # the increment of the nearest one beyond their range
        x = np.clip(np.log10(np.where(re > 0.0, re, 1.0)), lr[0], lr[-1])
        j = np.clip(np.searchsorted(lr, x, side="right") - 1, 0, max(lr.size - 2, 0))
        j1 = np.minimum(j + 1, lr.size - 1)
        fr = np.where(j1 > j, (x - lr[j]) / np.where(j1 > j, lr[j1] - lr[j], 1.0), 0.0)
        result = [np.where(bad, np.nan, value + bilinear(self.increment[:, k], j, j1, fr, i, i1, fa))
                  for k, value in enumerate(out)]
        return result[0], result[1], result[2]


def rans_polar(base: SectionPolar, airfoil: str) -> RansCorrectedPolar:
    """``base`` (the turbulent NeuralFoil polar of ``airfoil``) corrected to the shipped RANS polar
    of ``airfoil`` (module docstring)."""
    by_re = read_points().get(airfoil)
    if by_re is None:
        raise AeroDataError(f"section_data = 'rans', airfoil = 'NACA {airfoil}': no RANS polar is shipped for it; "
                            f"shipped: {', '.join(f'NACA {a}' for a in rans_airfoils())}")
    if not airfoil.startswith("00"):
        raise AeroDataError(f"section_data = 'rans', airfoil = 'NACA {airfoil}': the RANS polar is mirrored to "
                            "negative angles, which holds for symmetric sections (NACA 00xx) only")
    a_deg = np.degrees(base.alpha_rad)
    res, increments = [], []
    for re in sorted(by_re):
        angles, rans = attached_run(by_re[re])
        if angles.size == 0:
            continue
        cl, cd, cm = base.coefficients(np.radians(angles), re)
        d = rans - np.column_stack([cl, cd, cm])
        mirror = d[::-1] * np.array([-1.0, 1.0, -1.0])
        at = np.concatenate([[-angles[-1] - FADE_DEG], -angles[::-1], [0.0], angles, [angles[-1] + FADE_DEG]])
        dd = np.concatenate([np.zeros((1, 3)), mirror, [[0.0, d[0, 1], 0.0]], d, np.zeros((1, 3))])
        increments.append(np.stack([np.interp(a_deg, at, dd[:, k], left=0.0, right=0.0) for k in range(3)]))
        res.append(np.log10(re))
    if not res:
        raise AeroDataError(f"section_data = 'rans', airfoil = 'NACA {airfoil}': no converged RANS case in "
                            f"{str(DATA_FILE)!r}")
    inc, lr = np.array(increments), np.array(res)  # (n_r, 3, n_alpha)
    on_grid = np.empty((3,) + base.cl.shape)
    for k in range(3):
        for i in range(a_deg.size):
            on_grid[k, :, i] = np.interp(base.log10_reynolds, lr, inc[:, k, i])
    return RansCorrectedPolar(airfoil, base.alpha_rad, base.log10_reynolds, base.cl + on_grid[0],
                              base.cd + on_grid[1], base.cm + on_grid[2],
                              f"{base.source}, corrected to the RANS polar ({DATA_FILE.name})", None,
                              base=base, rans_log10_reynolds=lr, increment=inc)


@functools.lru_cache(maxsize=8)
def _rans_polar(code: str) -> RansCorrectedPolar:
    return rans_polar(section_polar(code, "turbulent"), code)


def check_setting(section_data: str, transition: str) -> None:
    """ValueError naming the key unless ``section_data`` is one of :data:`SECTION_DATA` and, for
    ``"rans"`` (fully turbulent), ``transition`` is ``"turbulent"``."""
    if section_data not in SECTION_DATA:
        raise ValueError(f"section_data = {section_data!r}: allowed: {', '.join(SECTION_DATA)}")
    if section_data == "rans" and transition != "turbulent":
        raise ValueError(f"section_data = 'rans' with transition = {transition!r}: the RANS sections are fully "
                         "turbulent; allowed: transition = 'turbulent'")


def section_data_polar(airfoil: str, transition: str = "free", section_data: str = "neuralfoil") -> SectionPolar:
    """The section polar of the built-in model: :func:`tailglide.aero.sections.section_polar` for
    ``section_data = "neuralfoil"``, the turbulent one corrected to the shipped RANS polar
    (:func:`rans_polar`, cached) for ``"rans"``, which needs ``transition = "turbulent"``.

    Raises ValueError for an invalid designation or setting, AeroDataError for a section without
    data (for ``"rans"``: without a RANS polar shipped)."""
    code, transition = _code(airfoil), _transition(transition)
    check_setting(section_data, transition)
    return section_polar(code, transition) if section_data == "neuralfoil" else _rans_polar(code)

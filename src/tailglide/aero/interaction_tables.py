"""The pair's viscous increments for the built-in model (``[aero] coupling = "viscous"``).

The viscous-inviscid interaction (:mod:`tailglide.aero.interaction`, solved by
:mod:`tailglide.aero.interaction_newton`) is run on the pair and on the isolated section over a
grid of angles at a few Reynolds numbers. Per element it gives what the pair adds to the model
without coupling, against the isolated section *of the same method* at the angle where it carries
the element's inviscid lift (so the method's own error on the section, +2-3 % in cl against the
project's RANS, cancels):

* ``dcl = cl_pair - cl_iso(a_eq)``;
* ``dcd = cd_pair - cd_iso(a_eq)``, cd the element's own streamwise force (near field), which
  carries the pair's couple (one element pushed forward, the other back);
* ``dcm = [cm_pair - cm_iso(a_eq)] - [the same, inviscid]``, about the element's quarter chord:
  the model without coupling already has the inviscid interference moment.

Each angle starts from the solution at the previous one (sweeps up and down from 0 deg, from the
isolated section's solution copied to both elements, a march where that fails); a sweep stops at
the first angle where neither converges, and :func:`increments` fades the increments out over
:data:`FADE_DEG` beyond the last converged angle on each side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from tailglide.aero import interaction_newton as newton
from tailglide.aero.interaction import Flow, Sections
from tailglide.errors import AeroDataError

#: Reynolds numbers of the interaction runs (chord-based); the increments are linear in log Re
#: between them and held beyond.
REYNOLDS = (4.0e5, 1.6e6)
#: Angles of the pair runs [deg]: 1 deg steps, the sweeps stop at the first unconverged angle.
ALPHA_DEG = np.arange(-6.0, 14.0 + 1e-9, 1.0)
#: Isolated-section angles [deg] (odd in cl and cm, even in cd; 0 deg itself is taken by symmetry,
#: its stagnation point sits on the leading-edge node).
ISO_ALPHA_DEG = np.arange(0.25, 20.0 + 1e-9, 1.0)
#: Surface points per side of the sections the interaction runs on.
PANELS_PER_SIDE = 60
#: Most Newton iterations from the previous angle's solution (converging steps take 5-15).
WARM_ITERATIONS = 20
#: Width [deg] over which the increments fade out beyond the last converged angle.
FADE_DEG = 4.0


@dataclass(frozen=True)
class Increments:
    """``dcl``, ``dcd``, ``dcm``: ``(n_re, n_alpha, n_elem)`` at :data:`REYNOLDS` x ``alpha_rad``;
    ``weight`` the same shape: 1 where converged, fading to 0 beyond (module docstring)."""

    alpha_rad: np.ndarray
    reynolds: np.ndarray
    dcl: np.ndarray
    dcd: np.ndarray
    dcm: np.ndarray
    weight: np.ndarray


@lru_cache(maxsize=8)
def _isolated(section) -> Sections:
    """The isolated section on unit chord (leading edge at the origin), moments about c/4."""
    return Sections([np.asarray(section.coordinates(PANELS_PER_SIDE), dtype=float)], [1.0], [[0.25, 0.0]])


@lru_cache(maxsize=8)
def isolated_polar(section, reynolds: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The method on the isolated section at :data:`ISO_ALPHA_DEG`, warm-started upwards:
    ``(alpha_rad, cl, cd, cm about c/4)``, truncated at the first unconverged angle."""
    sections = _isolated(section)
    rows, previous, before = [], None, None
    for a in np.radians(ISO_ALPHA_DEG):
        sol = _solve_from(sections, a, reynolds, previous, before)
        if sol is None:
            break
        cl, cd, cm = newton.forces(sol)
        rows.append((a, cl[0], cd[0], cm[0]))
        previous, before = sol, previous
    if len(rows) < 2:
        raise AeroDataError(f"coupling = 'viscous': the viscous-inviscid interaction does not converge on the "
                            f"isolated NACA {section.code} at Re {reynolds:g}; use coupling = 'none' or 'circulation'")
    rows.insert(0, (0.0, 0.0, rows[0][2], 0.0))
    return tuple(np.array(col) for col in zip(*rows))


def _solve_from(sections, alpha, reynolds, previous, before=None):
    """Newton from the previous angle's solution (its stagnation points and state, extrapolated
    linearly with the one before it where given), else from a march; None if neither converges."""
    if previous is not None:
        start = previous.U
        if before is not None:
            guess = previous.U + (previous.U - before.U) * (alpha - previous.flow.alpha) / (previous.flow.alpha
                                                                                            - before.flow.alpha)
            start = guess if np.all(guess[:2] > 0.0) and np.all(guess[3] > 0.0) else start
        sol = newton.newton(Flow(sections, alpha, reynolds, stag=previous.flow.stag), start,
                            iterations=WARM_ITERATIONS)
        if sol.converged:
            return sol
    sol = newton.solve(Flow(sections, alpha, reynolds))
    return sol if sol.converged else None


def _iso_at(polar, alpha_eq):
    """The isolated polar at angles of either sign (cl and cm odd, cd even); held beyond it."""
    a, cl, cd, cm = polar
    s, x = np.sign(alpha_eq), np.abs(alpha_eq)
    return s * np.interp(x, a, cl), np.interp(x, a, cd), s * np.interp(x, a, cm)


def pair_runs(section, contours_c, quarter_chords_c, reynolds: float):
    """The pair at :data:`ALPHA_DEG`: ``(alpha_rad, cl, cd, cm, cl_inv, cm_inv)`` over the
    converged angles (per element ``(n, n_elem)``; cm about each element's quarter chord), or
    None if 0 deg does not converge."""
    sections = Sections(contours_c, [1.0] * len(contours_c), quarter_chords_c)
    start = _solve_from(_isolated(section), math.radians(ISO_ALPHA_DEG[0]), reynolds, None)
    zero = None
    if start is not None:  # the isolated section's solution on every element
        sol = newton.newton(Flow(sections, 0.0, reynolds), np.concatenate([start.U] * len(contours_c), axis=1))
        zero = sol if sol.converged else None
    zero = zero or _solve_from(sections, 0.0, reynolds, None)
    if zero is None:
        return None
    rows = [_row(zero)]
    alphas = np.radians(ALPHA_DEG)
    for sweep in (alphas[alphas > 0.0], alphas[alphas < 0.0][::-1]):
        previous, before = zero, None
        for a in sweep:
            sol = _solve_from(sections, a, reynolds, previous, before)
            if sol is None:
                break
            rows.append(_row(sol))
            previous, before = sol, previous
    rows.sort(key=lambda r: r[0])
    return tuple(np.array(col) for col in zip(*rows))


def _row(sol):
    cl, cd, cm = newton.forces(sol)
    cl_inv, _, cm_inv = newton.inviscid_forces(sol.flow.sections, sol.flow.alpha)
    return sol.flow.alpha, cl, cd, cm, cl_inv, cm_inv


@lru_cache(maxsize=8)
def _inviscid_moment(section) -> tuple[np.ndarray, np.ndarray]:
    """The isolated section's inviscid cm about c/4 at :data:`ISO_ALPHA_DEG`, and its lift slope."""
    sections = _isolated(section)
    a = np.radians(np.concatenate([[0.0], ISO_ALPHA_DEG]))
    cm = np.array([newton.inviscid_forces(sections, x)[2][0] for x in a])
    slope = newton.inviscid_forces(sections, math.radians(1.0))[0][0] / math.radians(1.0)
    return np.stack([a, cm]), slope


def increments(section, contours_c, quarter_chords_c, alpha_rad) -> Increments:
    """The pair's increments (module docstring) at the table's angles ``alpha_rad``, for contours
    in chords (Selig order, upper element first), their quarter-chord points and the section
    (:class:`tailglide.geometry.naca.Naca4`) they are made of."""
    alpha_rad = np.asarray(alpha_rad, dtype=float)
    n_elem = len(contours_c)
    (a_iso, cm_iso_inv), lift_slope = _inviscid_moment(section)
    shape = (len(REYNOLDS), alpha_rad.size, n_elem)
    out = {k: np.zeros(shape) for k in ("dcl", "dcd", "dcm", "weight")}
    for j, re in enumerate(REYNOLDS):
        runs = pair_runs(section, contours_c, quarter_chords_c, re)
        if runs is None or runs[0].size < 2:
            continue  # weight 0: the model without coupling at this Reynolds number
        a, cl, cd, cm, cl_inv, cm_inv = runs
        a_eq = cl_inv / lift_slope
        icl, icd, icm = _iso_at(isolated_polar(section, re), a_eq)
        icm_inv = np.sign(a_eq) * np.interp(np.abs(a_eq), a_iso, cm_iso_inv)
        inc = {"dcl": cl - icl, "dcd": cd - icd, "dcm": (cm - icm) - (cm_inv - icm_inv)}
        lo, hi = a[0], a[-1]
        out["weight"][j] = np.clip(1.0 - np.maximum(lo - alpha_rad, alpha_rad - hi) / math.radians(FADE_DEG),
                                   0.0, 1.0)[:, None]
        clipped = np.clip(alpha_rad, lo, hi)
        for key, v in inc.items():
            for e in range(n_elem):
                out[key][j, :, e] = np.interp(clipped, a, v[:, e])
    return Increments(alpha_rad, np.array(REYNOLDS), out["dcl"], out["dcd"], out["dcm"], out["weight"])


def table_increments(tail, alpha_rad, reynolds, alpha_eff_rad, alpha0_rad: float, stall_rad, kappa):
    """``(dcl, dcd, dcm)`` ``(n_re, n_alpha, 2)`` to add to the built-in model without coupling
    (:mod:`tailglide.aero.builtin`) of ``tail``, at its table's ``alpha_rad`` and ``reynolds``:
    linear in log Re between :data:`REYNOLDS` and held beyond, scaled by each element's span factor
    ``kappa`` (like its interference moment) and faded out over :data:`FADE_DEG` beyond the
    section's stall ``stall_rad`` (n_re,) in the largest of the elements' effective angles
    ``alpha_eff_rad``: past it the section data are post-stall models and the interaction's
    boundary layers separate."""
    c = tail.chord_m
    contours = [x / c for x in tail.element_coordinates_m(PANELS_PER_SIDE)]
    inc = increments(tail.section, contours, tail.quarter_chord_points_m() / c, alpha_rad)
    reynolds = np.asarray(reynolds, dtype=float)
    pos = np.interp(np.log10(reynolds), np.log10(inc.reynolds), np.arange(inc.reynolds.size))  # held beyond
    lo = np.minimum(pos.astype(int), inc.reynolds.size - 2)
    t = (pos - lo)[:, None, None]

    def on_table(v):
        return (1.0 - t) * v[lo] + t * v[lo + 1]

    # one factor for the pair, so that the couple (one element pushed forward, the other back)
    # stays a couple: from the section's stall at the element with the largest effective angle
    worst = np.max(np.abs(np.asarray(alpha_eff_rad) - alpha0_rad), axis=-1)[..., None]
    fade = np.clip((np.asarray(stall_rad, dtype=float)[:, None, None] + math.radians(FADE_DEG) - worst)
                   / math.radians(FADE_DEG), 0.0, 1.0)
    w = on_table(inc.weight) * fade * np.asarray(kappa, dtype=float)
    return on_table(inc.dcl) * w, on_table(inc.dcd) * w, on_table(inc.dcm) * w

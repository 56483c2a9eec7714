"""The box wing's vortex lattice for any onset flow (sideslip, body rotation), for the
lateral-directional derivatives (:mod:`tailglide.aero.lateral`).

The same panels :func:`tailglide.aero.vlm.box_wing` solves (horseshoes on the quarter-chord
lines, control points at three quarters), solved for several onset velocity fields at once, the
loads from Kutta-Joukowski with the full local velocity. The trailing legs stay along +x (the
body axis), as in AVL's stability derivatives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tailglide.aero.vlm import (
    CORE_FRACTION,
    _check_count,
    _check_length,
    _check_size,
    _horseshoe_blocks,
    _lattice,
    _surface,
)

__all__ = ["Lattice", "box_lattice", "flat_wing_lattice", "induced_velocity_matrix", "solve_onsets"]


@dataclass(frozen=True)
class Lattice:
    """Horseshoe panels in the tail frame (x aft, y right, z up) [m]: bound ends ``a``, ``b``,
    control points ``control``, unit ``normal``, load ``station`` (each (N, 3)), ``part`` (N,)
    the surface index (:func:`box_lattice`: 0 upper, 1 lower, 2 right plate, 3 left plate) and
    the vortex ``core`` radius [m]."""

    a: np.ndarray
    b: np.ndarray
    control: np.ndarray
    normal: np.ndarray
    part: np.ndarray
    station: np.ndarray
    core: float


def box_lattice(chord_m: float, span_m: float, gap_m: float, stagger_m: float, *, side_plates: bool = True,
                n_chord: int = 8, n_span: int = 16, n_plate: int = 8) -> Lattice:
    """The panels :func:`box_wing` solves (same arguments, same checks)."""
    chord, span = _check_length("chord_m", chord_m), _check_length("span_m", span_m)
    gap, stagger = _check_length("gap_m", gap_m), _check_length("stagger_m", stagger_m, signed=True)
    n_chord, n_span = _check_count("n_chord", n_chord, 1), _check_count("n_span", n_span, 2)
    n_plate = _check_count("n_plate", n_plate, 1)
    _check_size(n_chord * (2 * n_span + (2 * n_plate if side_plates else 0)))
    elements = [(-0.5 * stagger - 0.25 * chord, 0.5 * gap), (0.5 * stagger - 0.25 * chord, -0.5 * gap)]
    a, b, cp, nrm, part, st = _lattice(chord, span, elements, bool(side_plates), n_chord, n_span, n_plate)
    return Lattice(a, b, cp, nrm, part, st, CORE_FRACTION * max(chord, span, 0.5 * gap))


def flat_wing_lattice(chord_m: float, span_m: float, *, n_chord: int = 8, n_span: int = 16,
                      vertical: bool = False) -> Lattice:
    """One flat rectangular surface, quarter chord on x = 0: horizontal (span along y, the wing of
    :func:`planar_wing`) or, with ``vertical``, a fin of height ``span_m`` along z (normal +y)."""
    chord, span = _check_length("chord_m", chord_m), _check_length("span_m", span_m)
    n_chord, n_span = _check_count("n_chord", n_chord, 1), _check_count("n_span", n_span, 2)
    _check_size(n_chord * n_span)
    if vertical:
        def point(s, u):
            return np.stack([chord * (s - 0.25), np.zeros_like(s), span * (0.5 - u)], -1)
        normal = (0.0, 1.0, 0.0)
    else:
        def point(s, u):
            return np.stack([chord * (s - 0.25), span * (u - 0.5), np.zeros_like(s)], -1)
        normal = (0.0, 0.0, 1.0)
    a, b, cp, st = _surface(point, n_chord, n_span)
    return Lattice(a, b, cp, np.tile(normal, (a.shape[0], 1)), np.zeros(a.shape[0], dtype=int), st,
                   CORE_FRACTION * max(chord, span))


def induced_velocity_matrix(lattice: Lattice, points: np.ndarray) -> np.ndarray:
    """(3, M, N): velocity at ``points`` (M, 3) of each unit horseshoe of ``lattice``."""
    p = np.asarray(points, dtype=float)
    out = np.empty((3, p.shape[0], lattice.a.shape[0]))
    for rows, u, v, w in _horseshoe_blocks(p, lattice.a, lattice.b, lattice.core):
        out[0, rows], out[1, rows], out[2, rows] = u, v, w
    return out


def solve_onsets(lattice: Lattice, onset_control: np.ndarray,
                 onset_station: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Circulations and Kutta-Joukowski forces for several onset flows at once.

    ``onset_control`` and ``onset_station`` (K, N, 3) are the onset velocities (freestream minus
    body rotation) at the control points and the load stations [m/s]. Returns ``gamma`` (K, N)
    [m^2/s] from no through-flow, (onset + induced) . n = 0, and ``force`` (K, N, 3), per unit
    density, rho Gamma (onset + induced) x dl on each bound segment (the segment's own
    contribution excluded) [N per kg/m^3]."""
    aic_v = induced_velocity_matrix(lattice, lattice.control)
    aic = np.einsum("knj,nk->nj", aic_v, lattice.normal)
    rhs = -np.einsum("mnk,nk->mn", np.asarray(onset_control, dtype=float), lattice.normal)
    gamma = np.linalg.solve(aic, rhs.T).T
    at_station = induced_velocity_matrix(lattice, lattice.station)
    local = np.asarray(onset_station, dtype=float) + np.einsum("knj,mj->mnk", at_station, gamma)
    force = gamma[:, :, None] * np.cross(local, lattice.b - lattice.a)
    return gamma, force

"""Lateral-directional stability derivatives of the duct from its vortex lattice.

The box lattice of :mod:`tailglide.aero.vlm` (two wings and the two side plates, all lifting
surfaces) is solved for the onset flow of a body in sideslip and rotation, in the tail frame
(x aft, y right, z up) for unit airspeed:

    V_inf = (cos(alpha) cos(beta), -sin(beta), sin(alpha) cos(beta)),
    onset(P) = V_inf - omega x (P - P_ref),   omega = (-p, q, -r),

where (p, q, r) are the body rates (body axes x forward, y right, z down: the tail frame turned
half a turn about y) and beta is positive with the wind from the right. Loads are Kutta-Joukowski
on every bound segment with the full local velocity (onset + induced), so products such as the
rolling moment of a lifting wing in sideslip are kept; the wake stays along the body axis, as in
AVL. Forces and moments about ``P_ref`` (the centre of gravity) are turned to body axes and made
coefficients on S = b c: C_Y = Y / (qbar S), C_l = L / (qbar S b), C_m = M / (qbar S c),
C_n = N / (qbar S b); rates as p b / 2V, q c / 2V, r b / 2V. Derivatives are central differences
(the loads are quadratic in the onset, so they are exact up to rounding).

The lattice is flat (camber and thickness are not in it): the angle of attack given is the angle
above zero lift, so the lift-dependent terms (C_lbeta of a lifting wing, C_np, C_lr) carry the
lattice's own lift there; the report asks for the angle at which the lattice carries the trim's CL.
The lattice is inviscid: profile drag's share of the yaw damping is not in C_n_r.
"""

from __future__ import annotations

import math

import numpy as np

from tailglide.aero.lattice import Lattice, box_lattice, solve_onsets
from tailglide.geometry import DuctedTail

#: Step of the central differences in beta [rad] and in the nondimensional rates.
STEP = 1e-4
#: Names of the derivatives returned by :func:`stability_derivatives` (all per rad).
DERIVATIVES = ("CY_beta", "Cl_beta", "Cn_beta", "CY_p", "Cl_p", "Cn_p", "CY_r", "Cl_r", "Cn_r")


def onset_velocity(points: np.ndarray, reference_m, alpha_rad: float, beta_rad: float, p_hat: float, q_hat: float,
                   r_hat: float, span_m: float, chord_m: float) -> np.ndarray:
    """Onset velocity (N, 3) at ``points`` (tail frame) for unit airspeed [m/s per m/s]."""
    ca, sa, cb, sb = math.cos(alpha_rad), math.sin(alpha_rad), math.cos(beta_rad), math.sin(beta_rad)
    v_inf = np.array([ca * cb, -sb, sa * cb])
    omega = np.array([-2.0 * p_hat / span_m, 2.0 * q_hat / chord_m, -2.0 * r_hat / span_m])
    return v_inf - np.cross(omega, np.asarray(points, dtype=float) - np.asarray(reference_m, dtype=float))


def body_coefficients(lattice: Lattice, reference_m, states, *, area_m2: float, span_m: float,
                      chord_m: float) -> np.ndarray:
    """(K, 6) body-axis ``CX, CY, CZ, Cl, Cm, Cn`` about ``reference_m`` for each state
    ``(alpha_rad, beta_rad, p_hat, q_hat, r_hat)`` of ``states`` (K, 5)."""
    states = np.atleast_2d(np.asarray(states, dtype=float))
    ctrl = np.stack([onset_velocity(lattice.control, reference_m, *s, span_m, chord_m) for s in states])
    stat = np.stack([onset_velocity(lattice.station, reference_m, *s, span_m, chord_m) for s in states])
    _, force = solve_onsets(lattice, ctrl, stat)
    arm = lattice.station - np.asarray(reference_m, dtype=float)
    f = force.sum(axis=1)                                   # per unit density, unit speed
    m = np.cross(arm[None], force).sum(axis=1)
    flip = np.array([-1.0, 1.0, -1.0])                      # tail frame -> body axes
    qs = 0.5 * area_m2
    return np.column_stack([f * flip / qs, (m * flip) / (qs * np.array([span_m, chord_m, span_m]))])


def stability_derivatives(lattice: Lattice, reference_m, alpha_rad: float, *, area_m2: float, span_m: float,
                          chord_m: float) -> dict[str, float]:
    """The derivatives of :data:`DERIVATIVES` at ``alpha_rad`` (beta = p = q = r = 0) [1/rad],
    with ``CL`` (lift on S, wind axes) and ``CL_alpha`` [1/rad] of the lattice there."""
    h = STEP
    rows = []
    for k in (1, 2, 4):                                     # beta, p_hat, r_hat
        for sign in (1.0, -1.0):
            s = np.zeros(5)
            s[0], s[k] = alpha_rad, sign * h
            rows.append(s)
    rows += [[alpha_rad - h, 0, 0, 0, 0], [alpha_rad + h, 0, 0, 0, 0], [alpha_rad, 0, 0, 0, 0]]
    c = body_coefficients(lattice, reference_m, np.array(rows), area_m2=area_m2, span_m=span_m, chord_m=chord_m)
    out = {}
    for i, var in enumerate(("beta", "p", "r")):
        d = (c[2 * i] - c[2 * i + 1]) / (2.0 * h)
        out[f"CY_{var}"], out[f"Cl_{var}"], out[f"Cn_{var}"] = float(d[1]), float(d[3]), float(d[5])

    def lift(row, a):
        return -row[2] * math.cos(a) + row[0] * math.sin(a)   # CL = -CZ cos(alpha) + CX sin(alpha)

    out["CL"] = float(lift(c[8], alpha_rad))
    out["CL_alpha"] = float((lift(c[7], alpha_rad + h) - lift(c[6], alpha_rad - h)) / (2.0 * h))
    return out


#: Default lattice of :func:`duct_lateral_derivatives` (chordwise, spanwise, per plate): 1.5 times
#: finer moves C_Y_beta, C_n_beta, C_l_p, C_n_r, C_Y_r of the baseline by < 0.3 % (0.7 s a solve).
LATTICE = (16, 32, 16)


def duct_lateral_derivatives(tail: DuctedTail, cg_m, alpha_rad: float | None = None, *,
                             lift_coefficient: float | None = None, lattice: tuple[int, int, int] = LATTICE,
                             ) -> dict[str, float]:
    """Lateral-directional derivatives of ``tail`` about its centre of gravity ``cg_m`` (x, z in the
    tail frame) [1/rad], from the box lattice with both side plates, at ``alpha_rad`` above zero
    lift or, with ``lift_coefficient``, at the lattice angle that carries that CL (on S = b c).
    Keys: :data:`DERIVATIVES`, ``CL``, ``CL_alpha`` and ``alpha_lattice_deg``."""
    if (alpha_rad is None) == (lift_coefficient is None):
        raise ValueError("give exactly one of alpha_rad and lift_coefficient")
    n_chord, n_span, n_plate = lattice
    if lift_coefficient is not None:
        from tailglide.aero.vlm import box_wing

        slope = box_wing(tail.chord_m, tail.span_m, tail.gap_m, tail.stagger_m, side_plates=True, n_chord=n_chord,
                         n_span=n_span, n_plate=n_plate).lift_slope_total_per_rad
        alpha_rad = lift_coefficient / slope
    mesh = box_lattice(tail.chord_m, tail.span_m, tail.gap_m, tail.stagger_m, side_plates=True,
                       n_chord=n_chord, n_span=n_span, n_plate=n_plate)
    ref = np.array([cg_m[0], 0.0, cg_m[1]], dtype=float)
    out = stability_derivatives(mesh, ref, float(alpha_rad), area_m2=tail.reference_area_m2, span_m=tail.span_m,
                                chord_m=tail.chord_m)
    out["alpha_lattice_deg"] = math.degrees(alpha_rad)
    return out

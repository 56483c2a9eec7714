"""Viscous-inviscid coupling of the pair through the elements' circulations.

The built-in model takes each element's effective angle from the *inviscid* pair: the other
element acts on it with its full inviscid circulation. In the real (viscous) pair every element
carries less circulation than that, by its section's viscous lift loss (the boundary layer
decambers the section near its trailing edge), so it induces less downwash or upwash on the
other. With ``coupling = "circulation"`` that loss is put into the pair's panel solution:

* each element e gets a circulation mode (:func:`tailglide.aero.panel.solve_kutta_modes`: no
  freestream, the Kutta sum of e equal to ``k_e``, the other elements tangent and Kutta-closed),
  so the sheet is ``v = (cos a, sin a, k_1, k_2)`` and forces and moments stay quadratic forms;
* element i's *equivalent inviscid lift* ``cl_i^0`` is its lift with its own ``k_i = 0`` and the
  others' ``k_j``: it sets the effective angle ``alpha_0 + kappa_i cl_i^0 / a_iso`` as before;
* the section's ratio of viscous to inviscid lift at that angle,
  ``rho_i = cl_sec(alpha_eff) / (a_iso (alpha_eff - alpha_0))``, sets the element's viscous
  circulation: ``k`` solves ``cl_i(v) = rho_i cl_i^0`` (Newton, two unknowns per point);
* fixed-point passes over the two steps, under-relaxed by :data:`RELAXATION`, until the
  circulations stop changing (:data:`TOLERANCE`; at most :data:`PASSES`). Beyond the
  section's stall the lift ratio is held at its stall value: past the lift peak the ratio falls
  faster than the angle grows, the passes need not converge and the isolated section's
  separation is not the pair element's anyway.

The element's section data (lift, drag, viscous moment) are then taken at the coupled effective
angle; its interference moment is that of the state with its own ``k_i = 0``; and the streamwise
pressure force of each element in the coupled state (in a 2-D pair of lifting elements one is
pushed forward and the other back by as much: their sum is zero, d'Alembert) acts on its
quarter chord, which gives the pair a pitching couple. Without coupling the model has no such
couple (each element carries only its profile drag); the inviscid pair's would overstate it, since
it scales with the product of the two circulations (the force on a vortex in the velocity induced
by the other).

Related: the decambering approach for several lifting surfaces (Mukherjee & Gopalarathnam,
*J. Aircraft*, 2006), which changes each surface's camber until it carries its section's viscous
lift; here the change is a circulation mode of the panel solution and the loss is the section
table's. Nothing in it comes from the RANS.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Coupling settings of the built-in model: "none" (the inviscid pair sets the interference),
#: "circulation" (this module) or "viscous" (the viscous-inviscid interaction of the pair with its
#: boundary layers and wakes, :mod:`tailglide.aero.interaction_tables`; fully turbulent).
COUPLINGS = ("none", "circulation", "viscous")
#: Most fixed-point passes (effective angle -> viscous circulation) and the change of the
#: circulation modes at which they stop.
PASSES = 200
TOLERANCE = 1e-9
#: Under-relaxation of the passes.
RELAXATION = 0.5
NEWTON_STEPS = 3
#: Below this distance from the zero-lift angle the lift ratio is taken at this distance [rad].
_RATIO_MIN_ANGLE = math.radians(0.5)


@dataclass(frozen=True)
class CoupledPair:
    """Coupled state at every (Reynolds number, angle): arrays ``(n_re, n_alpha, n_elem)``."""

    alpha_eff_rad: np.ndarray  # effective angle of each element (kappa included)
    cl_equivalent: np.ndarray  # 2-D lift of each element with its own k = 0
    cm_equivalent: np.ndarray  # its moment about its moment point in that state
    cd_pressure: np.ndarray  # streamwise pressure force of each element, coupled state, sum zero
    circulation_modes: np.ndarray  # k


def _forms(qf, qm, chords):
    """Lift-form pieces: ``(Qx, Qz, Qm)`` per element scaled by the chords."""
    return qf[:, 0] / chords[:, None, None], qf[:, 1] / chords[:, None, None], qm / chords[:, None, None] ** 2


def _quad(q, v):
    return np.einsum("...i,eij,...j->...e", v, q, v)


def coupled_pair(forms, chords_m, alpha_rad: np.ndarray, section_lift, a_iso_per_rad: float,
                 alpha0_rad: float, kappa, stall_rad, passes: int | None = None) -> CoupledPair:
    """Solve the coupling at angles ``alpha_rad`` (n_alpha,) for each Reynolds number of the table.

    ``forms``: :func:`~tailglide.aero.panel.solve_kutta_modes`'s ``(force_forms, moment_forms,
    speeds)``; ``section_lift(alpha_eff, j)`` maps effective angles (n, n_elem) [rad] at the
    Reynolds numbers of index ``j`` (n,) to the section's viscous lift there (same shape as the
    angles); ``kappa`` (n_elem,) the span factors; ``stall_rad`` (n_re,) the section's stall angle
    at each Reynolds number (the lift ratio is held at its stall value beyond it, on both sides of
    the zero-lift angle). Each point stops once its circulation modes change by < :data:`TOLERANCE`."""
    qf, qm = forms[0], forms[1]
    chords = np.asarray(chords_m, dtype=float)
    n_elem = chords.size
    qx, qz, qmm = _forms(qf, qm, chords)
    kappa = np.asarray(kappa, dtype=float)
    stall = np.asarray(stall_rad, dtype=float)
    n_re, n_a = stall.size, alpha_rad.size
    j_re, i_a = (g.ravel() for g in np.meshgrid(np.arange(n_re), np.arange(n_a), indexing="ij"))
    ca, sa = np.cos(alpha_rad), np.sin(alpha_rad)
    v = np.zeros((j_re.size, 2 + n_elem))
    v[:, 0], v[:, 1] = ca[i_a], sa[i_a]
    ql = -sa[:, None, None, None] * qx[None] + ca[:, None, None, None] * qz[None]  # (n_a, e, m, m)
    qd = ca[:, None, None, None] * qx[None] + sa[:, None, None, None] * qz[None]

    def lift(vv, ia):
        return np.einsum("pI,peIJ,pJ->pe", vv, ql[ia], vv)

    def own_zero(vv, ia):
        cl0, cm0 = np.empty((vv.shape[0], n_elem)), np.empty((vv.shape[0], n_elem))
        for i in range(n_elem):
            vi = vv.copy()
            vi[:, 2 + i] = 0.0
            cl0[:, i] = lift(vi, ia)[:, i]
            cm0[:, i] = _quad(qmm, vi)[:, i]
        return cl0, cm0

    active = np.arange(j_re.size)
    for _ in range(PASSES if passes is None else passes):
        va, ia, ja = v[active], i_a[active], j_re[active]
        cl0, _cm0 = own_zero(va, ia)
        alpha_eff = alpha0_rad + kappa * cl0 / a_iso_per_rad
        target = _ratio(lambda a, ja=ja: section_lift(a, ja), alpha_eff, alpha0_rad, a_iso_per_rad,
                        (stall[ja] - alpha0_rad)[:, None]) * cl0
        k_old = va[:, 2:].copy()
        for _ in range(NEWTON_STEPS):  # cl(v) = target for k
            resid = lift(va, ia) - target
            jac = 2.0 * np.einsum("peIJ,pJ->peI", ql[ia], va)[..., 2:]  # d cl_e / d k_m
            va[:, 2:] -= np.linalg.solve(jac, resid[..., None])[..., 0]
        va[:, 2:] = k_old + RELAXATION * (va[:, 2:] - k_old)
        v[active] = va
        active = active[np.max(np.abs(va[:, 2:] - k_old), axis=1) >= TOLERANCE]
        if active.size == 0:
            break
    cl0, cm0 = own_zero(v, i_a)
    alpha_eff = alpha0_rad + kappa * cl0 / a_iso_per_rad
    cd = np.einsum("pI,peIJ,pJ->pe", v, qd[i_a], v)
    cd = cd - cd.mean(axis=-1, keepdims=True)  # d'Alembert: the discretisation's residual removed
    shape = (n_re, n_a, n_elem)
    return CoupledPair(alpha_eff.reshape(shape), cl0.reshape(shape), cm0.reshape(shape), cd.reshape(shape),
                       v[:, 2:].reshape(shape[:2] + (v.shape[1] - 2,)))


def _ratio(section_lift, alpha_eff, alpha0, a_iso, d_stall):
    """Viscous over inviscid lift of the isolated section at ``alpha_eff``; near the zero-lift angle
    taken at :data:`_RATIO_MIN_ANGLE` from it (the limit is the ratio of the lift slopes), beyond
    ``d_stall`` from it (the stall) held at its value there."""
    d = np.clip(alpha_eff - alpha0, -d_stall, d_stall)
    d = np.where(np.abs(d) < _RATIO_MIN_ANGLE, np.where(d < 0, -_RATIO_MIN_ANGLE, _RATIO_MIN_ANGLE), d)
    return np.clip(section_lift(alpha0 + d) / (a_iso * d), 0.0, 1.5)

"""Viscous-inviscid interaction: the boundary layers and the outer flow solved together (Newton).

Unknowns at every boundary-layer node of :class:`tailglide.aero.interaction.Flow` (surfaces from
the stagnation points, then the wakes): ``U = (th, ds, sa, ue)``. Equations per node: the three
of :mod:`tailglide.aero.ibl` on the interval ending there (the similarity equations at a
stagnation station; at a wake's first node its thicknesses are the sum of the two trailing-edge
ones and its shear their theta-weighted mean), and ``ue = ue_inv + D (ds ue)``. The Jacobian is
exact in the coupling and by finite differences in the closures, with the stagnation point's
movement included (it moves every arc length). Steps are limited like XFOIL's (thickness drops
below half, shear changes over 0.05, edge speed changes over 0.2).

**Transition**: fully turbulent like the RANS it is compared with, tripped as early as a
turbulent layer can exist: at the first node where Thwaites' laminar layer on the current edge
speeds reaches Re_theta >= :data:`TRIP_RE_THETA`, at least :data:`TRIP_MIN_XI` from the
stagnation point, or nears laminar separation (Thwaites' lambda <= :data:`TRIP_LAMBDA`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tailglide.aero import ibl

TRIP_RE_THETA, TRIP_MIN_XI, TRIP_LAMBDA = 100.0, 0.005, -0.06
#: Newton: most iterations, and the largest residual at which it stops.
ITERATIONS = 40
TOLERANCE = 1e-8
_EPS = 1e-7
_H_MAX_TURBULENT, _H_MAX_LAMINAR = 2.5, 3.8


class Structure:
    """Which equation each node carries, from a flow's sides and trips."""

    def __init__(self, flow, trips):
        n = flow.n_nodes
        self.kind = np.full(n, -1)  # 0 stagnation station, 1 interval, 2 first wake node
        self.prev = np.full(n, -1)
        self.next = np.full(n, -1)  # a stagnation station's neighbour downstream
        self.wake = np.zeros(n, dtype=bool)
        self.turbulent = np.zeros(n, dtype=bool)  # the interval ending at the node
        self.transition = np.zeros(n, dtype=bool)
        self.te = np.full((n, 2), -1)
        for e, (up, lo, wn) in enumerate(flow.sides):
            for which, side in enumerate((up, lo)):
                self.kind[side[0]], self.next[side[0]] = 0, side[1]
                self.kind[side[1:]] = 1
                self.prev[side[1:]] = side[:-1]
                k = np.nonzero(side == trips.get((e, which), -1))[0]
                k = int(k[0]) if k.size else 1
                self.transition[side[k]] = True
                self.turbulent[side[k + 1:]] = True
            self.kind[wn[0]], self.te[wn[0]] = 2, (up[-1], lo[-1])
            self.kind[wn[1:]] = 1
            self.prev[wn[1:]] = wn[:-1]
            self.wake[wn] = self.turbulent[wn] = True
        self.i_int = np.nonzero(self.kind == 1)[0]
        self.i_stag = np.nonzero(self.kind == 0)[0]
        self.i_wake0 = np.nonzero(self.kind == 2)[0]


def set_trips(flow, ue) -> dict:
    """Trip node per (element, side) from the edge speeds ``ue`` (module docstring)."""
    trips = {}
    for e, (up, lo, _) in enumerate(flow.sides):
        for which, side in enumerate((up, lo)):
            x = flow.xi[side]
            u = np.maximum(np.abs(ue[side]), 1e-6)
            f = u ** 5  # Thwaites: theta^2 = 0.45 nu / ue^6 int ue^5 dx, ue = K x before the first node
            integral = np.cumsum(np.concatenate([[f[0] * x[0] / 6.0], 0.5 * (f[1:] + f[:-1]) * np.diff(x)]))
            th2 = 0.45 / flow.reynolds * integral / u ** 6
            lam = th2 * np.gradient(u, x) * flow.reynolds
            ok = ((x >= TRIP_MIN_XI) & (u * np.sqrt(th2) * flow.reynolds >= TRIP_RE_THETA)) | (lam <= TRIP_LAMBDA)
            ok[:min(2, ok.size)] = False
            trips[(e, which)] = int(side[int(np.argmax(ok)) if ok.any() else 1])
    return trips


def conform(flow, st: Structure, U) -> np.ndarray:
    """Fit a state (of another angle, or another section) to this structure: no shear on laminar
    nodes, the transition value at a trip, none missing on turbulent ones."""
    U = U.copy()
    lam = ~st.turbulent & ~st.transition & ~st.wake
    U[2, lam] = 0.0
    tr = np.nonzero(st.transition)[0]
    U[2, tr] = ibl.transition_shear(U[0, tr], U[1, tr], U[3, tr], flow.reynolds)
    low = st.turbulent & (U[2] <= 1e-6)
    U[2, low] = np.maximum(ibl.transition_shear(U[0, low], U[1, low], U[3, low], flow.reynolds), 1e-3)
    return U


def _interval(flow, st, u1, u2, x1, x2, rows):
    return ibl.interval(u1, u2, x1, x2, flow.reynolds, st.wake[rows], st.turbulent[rows], st.transition[rows])


def residual(flow, st: Structure, U, maps) -> np.ndarray:
    """All equations, node-major ``(4 n,)``: three boundary-layer ones, then the edge speed."""
    ue_inv, D = maps
    x = flow.xi
    R = np.zeros((flow.n_nodes, 4))
    i, p = st.i_int, st.prev[st.i_int]
    R[i, :3] = _interval(flow, st, U[:, p], U[:, i], x[p], x[i], i).T
    s, q = st.i_stag, st.next[st.i_stag]
    R[s, :3] = ibl.stagnation(U[:, s], U[:, q], x[s], x[q], flow.reynolds).T
    w = st.i_wake0
    u, lo = st.te[w, 0], st.te[w, 1]
    R[w, 0] = U[0, w] - U[0, u] - U[0, lo]
    R[w, 1] = U[1, w] - U[1, u] - U[1, lo]
    R[w, 2] = U[2, w] - (U[2, u] * U[0, u] + U[2, lo] * U[0, lo]) / (U[0, u] + U[0, lo])
    R[:, 3] = U[3] - ue_inv - D @ (U[1] * U[3])
    return R.ravel()


def jacobian(flow, st: Structure, U, maps) -> np.ndarray:
    """Dense Jacobian of :func:`residual` (module docstring)."""
    _, D = maps
    n, x, re = flow.n_nodes, flow.xi, flow.reynolds
    J = np.zeros((4 * n, 4 * n))
    i, p = st.i_int, st.prev[st.i_int]
    u1, u2 = U[:, p], U[:, i]
    r = _interval(flow, st, u1, u2, x[p], x[i], i)
    for c in range(4):
        for node, base, first in ((p, u1, True), (i, u2, False)):
            h = _EPS * np.maximum(np.abs(base[c]), 1e-10)
            pert = base.copy()
            pert[c] += h
            d = (_interval(flow, st, pert if first else u1, u2 if first else pert, x[p], x[i], i) - r) / h
            for k in range(3):
                J[4 * i + k, 4 * node + c] += d[k]
    s, q = st.i_stag, st.next[st.i_stag]
    r0 = ibl.stagnation(U[:, s], U[:, q], x[s], x[q], re)
    for c in range(4):
        for node, first in ((s, True), (q, False)):
            h = _EPS * np.maximum(np.abs(U[c, node]), 1e-10)
            pert = U[:, node].copy()
            pert[c] += h
            d = (ibl.stagnation(pert if first else U[:, s], U[:, q] if first else pert, x[s], x[q], re) - r0) / h
            for k in range(3):
                J[4 * s + k, 4 * node + c] += d[k]
    # arc-length sensitivities: the stagnation point moves with the speeds of its panel's nodes
    hx1, hx2, hs, hq = _EPS * x[p], _EPS * x[i], _EPS * x[s], _EPS * x[q]
    rx1 = (_interval(flow, st, u1, u2, x[p] + hx1, x[i], i) - r) / hx1
    rx2 = (_interval(flow, st, u1, u2, x[p], x[i] + hx2, i) - r) / hx2
    rxs = (ibl.stagnation(U[:, s], U[:, q], x[s] + hs, x[q], re) - r0) / hs
    rxq = (ibl.stagnation(U[:, s], U[:, q], x[s], x[q] + hq, re) - r0) / hq
    for e in range(len(flow.sections.nodes)):
        dxi = flow.dxi_dstag[e]
        dr = np.zeros((n, 3))
        dr[i] = (rx1 * dxi[p] + rx2 * dxi[i]).T
        dr[s] = (rxs * dxi[s] + rxq * dxi[q]).T
        (a, b), dstag = flow.stag_speed_sensitivity(e, U[3])
        for k in range(3):
            J[4 * np.arange(n) + k, 4 * a + 3] += dr[:, k] * dstag[0]
            J[4 * np.arange(n) + k, 4 * b + 3] += dr[:, k] * dstag[1]
    for w in st.i_wake0:
        u, lo = st.te[w]
        tot = U[0, u] + U[0, lo]
        mean = (U[2, u] * U[0, u] + U[2, lo] * U[0, lo]) / tot
        for k in (0, 1):
            J[4 * w + k, 4 * w + k] = 1.0
            J[4 * w + k, 4 * u + k] = J[4 * w + k, 4 * lo + k] = -1.0
        J[4 * w + 2, 4 * w + 2] = 1.0
        J[4 * w + 2, 4 * u + 2], J[4 * w + 2, 4 * lo + 2] = -U[0, u] / tot, -U[0, lo] / tot
        J[4 * w + 2, 4 * u], J[4 * w + 2, 4 * lo] = -(U[2, u] - mean) / tot, -(U[2, lo] - mean) / tot
    rows = 4 * np.arange(n) + 3
    J[rows[:, None], rows[None, :]] = -D * U[1][None, :]
    J[rows, rows] += 1.0
    J[rows[:, None], (4 * np.arange(n) + 1)[None, :]] = -D * U[3][None, :]
    return J


def _maps(flow):
    """``(ue_inv, D)`` with ``ue = ue_inv + D m``; they change only with the stagnation panels."""
    key = tuple(j for j, _ in flow.stag)
    cached = getattr(flow, "_maps_cache", None)
    if cached is None or cached[0] != key:
        ue_inv, E = flow.edge_speed_maps()
        flow._maps_cache = cached = (key, (ue_inv, E @ flow.source_of_mass()))
    return cached[1]


@dataclass
class Solution:
    """A solved (or not) interaction: the flow, its state ``U`` ``(4, n_nodes)`` and trips."""

    flow: object
    U: np.ndarray
    trips: dict
    converged: bool
    iterations: int


def newton(flow, U, trips=None, iterations: int = ITERATIONS) -> Solution:
    """Newton from the state ``U`` ``(4, n)``. The trips are set from its edge speeds unless given.
    The factorised Jacobian is kept while the residual falls at least fivefold per step (the
    chord method) and refreshed otherwise. A state that leaves the closures' domain (non-finite
    residual) ends it unconverged."""
    import warnings

    from scipy.linalg import LinAlgWarning

    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", LinAlgWarning)  # a singular step: the next residual says so
        return _newton(flow, U, trips, iterations)


def _newton(flow, U, trips, iterations) -> Solution:
    from scipy.linalg import lu_factor, lu_solve

    trips = set_trips(flow, U[3]) if trips is None else trips
    st = Structure(flow, trips)
    U = conform(flow, st, U)
    lu, last = None, math.inf
    for it in range(iterations):
        maps = _maps(flow)
        R = residual(flow, st, U, maps)
        norm = float(np.max(np.abs(R)))
        if not math.isfinite(norm):
            return Solution(flow, U, trips, False, it)
        if norm < TOLERANCE:
            return Solution(flow, U, trips, True, it)
        if lu is None or norm > 0.2 * last:
            lu = lu_factor(jacobian(flow, st, U, maps), check_finite=False)
        last = norm
        dU = lu_solve(lu, -R, check_finite=False).reshape(-1, 4).T
        om = 1.0
        for k in (0, 1):
            worst = float(np.min(dU[k] / U[k]))
            if worst < -0.5:
                om = min(om, 0.5 / -worst)
        if st.turbulent.any():
            dsa = float(np.max(np.abs(dU[2][st.turbulent])))
            om = min(om, 0.05 / dsa) if dsa > 0.05 else om
        due = float(np.max(np.abs(dU[3])))
        om = min(om, 0.2 / due) if due > 0.2 else om
        if om < 1.0:
            lu = None  # a limited step: the next one starts from a fresh Jacobian
        U = U + om * dU
        hk_min = np.where(st.wake, 1.00005, 1.02)
        low = U[1] / U[0] < hk_min
        U[1, low] += 2.0 * (hk_min[low] - U[1, low] / U[0, low]) * U[1, low]
        U[2] = np.where(st.turbulent & (U[2] < 0.0), 1e-3, U[2])
        panels = [j for j, _ in flow.stag]
        flow.move_stagnation(U)
        if [j for j, _ in flow.stag] != panels:
            lu = None
        st = Structure(flow, trips)
    return Solution(flow, U, trips, False, iterations)


def solve(flow) -> Solution:
    """Newton from a marched start (:func:`march`)."""
    with np.errstate(all="ignore"):
        U, trips = march(flow)
    return newton(flow, U, trips)


def march(flow) -> tuple[np.ndarray, dict]:
    """A starting state: each surface marched on the inviscid edge speeds (direct, inverse with
    the shape factor held once it would exceed separation), then the wakes."""
    ue, _ = flow.edge_speed_maps()
    trips = set_trips(flow, ue)
    re = flow.reynolds
    U = np.zeros((4, flow.n_nodes))
    U[3] = np.maximum(ue, 1e-6)
    for e, (up, lo, wn) in enumerate(flow.sides):
        for which, side in enumerate((up, lo)):
            i, j = side[0], side[1]
            x1, x2 = flow.xi[i], flow.xi[j]  # ue = K x from the parabola through both (ibl.stagnation)
            k = max((x2 / x1) / (x2 - x1) * U[3, i] - U[3, j] / ((x2 / x1) * (x2 - x1)), 1e-3)
            th = math.sqrt(0.45 / (6.0 * k * re))
            U[:3, i] = _solve_local(lambda v: ibl.similarity(v[:, None], np.array([1e-6]), re)[:, 0],
                                    np.array([th, 2.2 * th, 0.0, k * 1e-6]))[:3]
            turbulent = False
            for a, b in zip(side[:-1], side[1:]):
                _march_step(flow, U, a, b, False, turbulent, b == trips[(e, which)])
                turbulent = turbulent or b == trips[(e, which)]
        w0, u, lo_ = wn[0], up[-1], lo[-1]
        U[0, w0], U[1, w0] = U[0, u] + U[0, lo_], U[1, u] + U[1, lo_]
        U[2, w0] = (U[2, u] * U[0, u] + U[2, lo_] * U[0, lo_]) / U[0, w0]
        for a, b in zip(wn[:-1], wn[1:]):
            _march_step(flow, U, a, b, True, True, False)
    return U, trips


def _local_jacobian(f, u, r, n_unknowns):
    """Forward differences of ``f`` (residual ``r`` at ``u``) in the first ``n_unknowns`` of ``u``."""
    J = np.empty((r.size, n_unknowns))
    for c in range(n_unknowns):
        h = _EPS * max(abs(u[c]), 1e-10)
        v = u.copy()
        v[c] += h
        J[:, c] = (f(v) - r) / h
    return J


def _solve_local(f, u, steps=30):
    """Newton on the three unknowns (th, ds, sa) of one station, steps limited to 30 %."""
    for _ in range(steps):
        r = f(u)
        if np.max(np.abs(r)) < 1e-11:
            break
        J = _local_jacobian(f, u, r, 3)
        try:
            du = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            break
        u = u.copy()
        u[:3] += min(1.0, 0.3 / max(abs(du[0] / u[0]), abs(du[1] / u[1]), 1e-12)) * du
    return u


def _march_step(flow, U, a, b, wake, turbulent, transition):
    """Station b from station a by Newton on the interval's three equations: direct (edge speed
    given) until the shape factor would pass separation, then inverse (shape factor held, edge
    speed free), as in XFOIL's initialisation. Steps limited to 30 % of station a's thicknesses."""
    x1, x2 = flow.xi[a:a + 1], flow.xi[b:b + 1]
    flags = (np.array([wake]), np.array([turbulent]), np.array([transition]))
    u1 = U[:, a].copy()

    def f(v):
        return ibl.interval(u1[:, None], v[:, None], x1, x2, flow.reynolds, *flags)[:, 0]

    u = u1.copy()
    u[3] = U[3, b]
    direct, h_target = True, 0.0
    h_max = _H_MAX_TURBULENT if turbulent else _H_MAX_LAMINAR
    for it in range(40):
        full = f if direct else (lambda v, target=h_target: np.append(f(v), v[1] / v[0] - target))
        r = full(u)
        if np.max(np.abs(r)) < 1e-11:
            break
        J = _local_jacobian(full, u, r, 3 if direct else 4)
        try:
            du = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            break
        if direct:
            du = np.append(du, 0.0)
        change = max(abs(du[0] / u1[0]), abs(du[1] / u1[1]), abs(du[2] / u1[2]) if turbulent and u1[2] > 0.0 else 0.0)
        trial = u + (0.3 / change if change > 0.3 else 1.0) * du
        if turbulent:
            trial[2] = min(max(trial[2], 1e-7), 0.3)
        if direct and not wake and (trial[1] / trial[0] > h_max or it > 12):
            direct = False
            h1 = u1[1] / u1[0]
            h_target = max(h1 - 0.15 * (x2[0] - x1[0]) / u1[0], h_max) if turbulent else max(h1, h_max)
            if it > 12:
                u = u1.copy()
                u[3] = U[3, b]
            continue
        u = trial
    U[:, b] = u


def forces(sol: Solution, near_field: bool = True):
    """Per element ``(cl, cd, cm)`` on its chord: pressure and skin friction on the surface, cm
    about its moment point; cd near field (the element's own streamwise force, which carries the
    pair's couple) or, with ``near_field=False``, far field (Squire-Young at its wake's end)."""
    flow, U = sol.flow, sol.U
    st = Structure(flow, sol.trips)
    gamma = flow.gamma_inv + flow.gamma_sigma @ (flow.source_of_mass() @ (U[1] * U[3]))
    cf = ibl.station(U[0], U[1], U[2], U[3], flow.reynolds, st.turbulent | st.transition, st.wake)["cf"]
    shear = []
    for e, c in enumerate(flow.sections.nodes):
        n = c.shape[0] - 1
        ids = flow.surface_ids[e]
        tau = np.zeros(n + 1)  # wall shear on q along the contour order (the upper flow runs against it)
        tau[1:n] = flow.sign[e][1:n] * cf[ids] * U[3, ids] ** 2
        shear.append(tau)
    cl, cd, cm = surface_forces(flow.sections, gamma, flow.alpha, shear)
    if not near_field:
        for e, wn in enumerate(flow.wake_ids):
            w = wn[-1]
            cd[e] = 2.0 * U[0, w] * U[3, w] ** ((U[1, w] / U[0, w] + 5.0) / 2.0) / flow.sections.chords[e]
    return cl, cd, cm


def inviscid_forces(sections, alpha: float):
    """:func:`forces` of the inviscid flow (no sources, no friction) of the same sections."""
    return surface_forces(sections, sections.gamma_inviscid(alpha), alpha, None)


def surface_forces(sections, gamma, alpha: float, shear):
    """Per element ``(cl, cd, cm)`` of the sheet ``gamma`` (the panel method's pressure forms,
    :func:`tailglide.aero.panel._quadratic_forms`) and the wall shear ``shear[e]`` at the nodes
    (on q, along the contour order)."""
    from tailglide.aero.panel import _quadratic_forms

    ca, sa = math.cos(alpha), math.sin(alpha)
    qf, qm, _ = _quadratic_forms(sections.nodes, [gamma[g][:, None] for g in sections.gamma_slices], sections.points)
    out = np.zeros((3, len(sections.nodes)))
    for e, c in enumerate(sections.nodes):
        fx, fz, moment = qf[e, 0, 0, 0], qf[e, 1, 0, 0], qm[e, 0, 0]
        if shear is not None:
            seg = np.diff(c, axis=0)
            length = np.hypot(seg[:, 0], seg[:, 1])
            f = (0.5 * (shear[e][:-1] + shear[e][1:]) * length)[:, None] * (seg / length[:, None])
            fx, fz = fx + f[:, 0].sum(), fz + f[:, 1].sum()
            mid = 0.5 * (c[:-1] + c[1:]) - sections.points[e]
            moment -= (mid[:, 0] * f[:, 1] - mid[:, 1] * f[:, 0]).sum()
        chord = sections.chords[e]
        out[:, e] = ((-sa * fx + ca * fz) / chord, (ca * fx + sa * fz) / chord, moment / chord ** 2)
    return out[0], out[1], out[2]

"""Two-dimensional inviscid panel method for several closed sections at once.

Method
------
Linear-strength vortex panels with flow tangency at the panel midpoints and one Kutta condition
per element (Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed., 2001, sec. 11.4), extended to any
number of contours. Each node carries a sheet strength that varies linearly along the straight
panels; since the flow inside a closed sheet satisfying tangency is at rest, the node strength
*is* the exterior surface speed. The Kutta condition ``gamma_first + gamma_last = 0`` makes the
flow leave each trailing edge smoothly (for a finite trailing-edge angle both tend to zero, the
exact stagnation point).

Chosen over Hess-Smith (constant sources plus one vortex per element) because, for closed
trailing edges of finite angle, it is second-order accurate (lift error 0.05 % at 160 panels on a
Karman-Trefftz section, against 1-2 % for Hess-Smith on the same panels), gives nodal pressures
without extrapolation and applies the Kutta condition at the trailing-edge node itself.
Limitation: at a *cusp* the two trailing-edge panels coincide and the Kutta condition
degenerates, so cusped contours are refused (:data:`MIN_TRAILING_EDGE_ANGLE_DEG`).

One factorisation solves two base freestreams, ``(1, 0)`` and ``(0, 1)``; the sheet at any angle
is ``cos(a) g0 + sin(a) g90``, so pressures, forces and moments are exact quadratic forms in
``(cos a, sin a)``, integrated once: any array of angles then costs a few multiplications.

Conventions
-----------
Contours are ``(N, 2)`` arrays of ``(x, z)`` points in Selig order: trailing edge, upper surface,
leading edge, lower surface, trailing edge again (first point == last point). The frame has x
pointing aft (downstream) and z up, so this order runs counter-clockwise. Any length unit may be
used (metres in practice). The freestream of unit speed is ``(cos a, sin a)``; lift is along
``(-sin a, cos a)``, drag along the freestream, pitching moment positive nose-up. Coefficients use
the dynamic pressure and each element's own chord: ``cl = L' / (q c)``, ``cm = M' / (q c^2)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from tailglide.aero.influence import panel_system

MIN_POINTS = 8  # fewest contour points (seven panels) per element
#: Smallest included angle [deg] between the first and last panels. Below it the two trailing-
#: edge panels nearly coincide, their tangency equations almost repeat and the Kutta condition no
#: longer fixes the circulation: cusped sections (e.g. Joukowski) are refused.
MIN_TRAILING_EDGE_ANGLE_DEG = 2.0
#: Largest included angle [deg] at the first/last point: above it the contour does not start at
#: a trailing edge.
MAX_TRAILING_EDGE_ANGLE_DEG = 120.0

_CLOSURE_RTOL = 1e-9  # allowed first-to-last point gap, relative to the contour size


@dataclass(frozen=True, eq=False)
class PanelSolution:
    """Inviscid solution for a set of elements at an array of angles of attack.

    Attributes
    ----------
    alpha_rad : ndarray, shape (n_alpha,)
        Angles of attack [rad].
    cl : ndarray, shape (n_alpha, n_elem)
        Lift of each element, normal to the freestream, on that element's chord [-].
    cd : ndarray, shape (n_alpha, n_elem)
        Pressure drag of each element on its chord [-]. Inviscid: single elements give about 0,
        and the chord-weighted sum over a system about 0 (d'Alembert), not each term.
    cm : ndarray, shape (n_alpha, n_elem)
        Pitching moment of each element about its moment point, nose-up positive, on its chord
        squared [-].
    circulation_m : ndarray, shape (n_alpha, n_elem)
        Clockwise-positive circulation of each element per unit freestream speed,
        ``Gamma / V`` [m]. Kutta-Joukowski: total lift per span ``L' = rho V^2 sum(circulation_m)``.
    nodes_m : tuple of ndarray, each (N_i, 2)
        Contour nodes as solved (closure made exact) [m].
    speed_base : tuple of ndarray, each (N_i, 2)
        Surface speed ratio ``V_s / V`` at the nodes for alpha = 0 (column 0) and alpha = 90 deg
        (column 1), signed positive in the direction of the point order [-].
    chords_m : ndarray, shape (n_elem,)
        Reference chords [m].
    moment_points_m : ndarray, shape (n_elem, 2)
        Moment reference points [m].
    force_forms_m : ndarray, shape (n_elem, 2, 2, 2)
        Pressure force per unit span and dynamic pressure [m]: ``F_k / q = e^T Q[:, k] e`` with
        ``e = (cos a, sin a)`` and ``k`` = 0 (x) or 1 (z).
    moment_forms_m2 : ndarray, shape (n_elem, 2, 2)
        Nose-up moment per unit span and dynamic pressure [m^2]: ``M / q = e^T Q e``.
    """

    alpha_rad: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    circulation_m: np.ndarray
    nodes_m: tuple[np.ndarray, ...] = field(repr=False)
    speed_base: tuple[np.ndarray, ...] = field(repr=False)
    chords_m: np.ndarray
    moment_points_m: np.ndarray
    force_forms_m: np.ndarray = field(repr=False)
    moment_forms_m2: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        for value in vars(self).values():  # frozen all the way down: arrays are read-only
            for array in value if isinstance(value, tuple) else (value,):
                array.flags.writeable = False

    def coefficients(self, alpha_rad) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(cl, cd, cm)``, each ``(n_alpha, n_elem)``, at new angles [rad]; no new solve."""
        return _coefficients(_alpha_array(alpha_rad), self.force_forms_m, self.moment_forms_m2,
                             self.chords_m)

    def surface_speed(self, alpha_rad) -> tuple[np.ndarray, ...]:
        """Signed surface speed ratio at the nodes, one ``(n_alpha, N_i)`` array per element."""
        e = _unit_freestreams(_alpha_array(alpha_rad))
        return tuple(e @ g.T for g in self.speed_base)

    def cp(self, alpha_rad) -> tuple[np.ndarray, ...]:
        """Pressure coefficient ``1 - (V_s/V)^2`` at the nodes, one ``(n_alpha, N_i)`` array per
        element, at angles ``alpha_rad`` [rad]. The first/last (trailing-edge) node holds the
        discrete Kutta pair, not a converged surface value: the exact value there is 1."""
        return tuple(1.0 - v**2 for v in self.surface_speed(alpha_rad))


def solve_elements(contours: Sequence[np.ndarray], alpha_rad, *, chords_m: Sequence[float],
                   moment_points_m) -> PanelSolution:
    """Solve the inviscid flow about several closed sections at once.

    Parameters
    ----------
    contours : sequence of array_like, each (N_i, 2)
        Closed contours in Selig order, x aft and z up [m]; see the module docstring.
    alpha_rad : float or array_like, shape (n_alpha,)
        Angles of attack of the unit freestream ``(cos a, sin a)`` [rad].
    chords_m : sequence of float, length n_elem
        Reference chord of each element [m].
    moment_points_m : array_like, shape (n_elem, 2)
        Moment reference point of each element [m].

    Returns
    -------
    PanelSolution

    Raises
    ------
    ValueError
        If a contour is malformed (not closed, too few points, clockwise, not starting at a
        trailing edge, repeated points), or the other arguments do not match the contours.
    """
    nodes = _check_contours(contours)
    n_elem = len(nodes)
    chords = _check_chords(chords_m, n_elem)
    points = _check_points(moment_points_m, n_elem)
    alpha = _alpha_array(alpha_rad)
    gammas = _solve_base(nodes)
    qf, qm, circ = _quadratic_forms(nodes, gammas, points)
    e = _unit_freestreams(alpha)
    cl, cd, cm = _coefficients(alpha, qf, qm, chords)
    return PanelSolution(alpha_rad=alpha, cl=cl, cd=cd, cm=cm, circulation_m=e @ circ.T,
                         nodes_m=tuple(nodes), speed_base=tuple(gammas), chords_m=chords,
                         moment_points_m=points, force_forms_m=qf, moment_forms_m2=qm)


def isolated_lift_slope_per_rad(contour, chord_m: float) -> float:
    """Lift-curve slope ``d cl / d alpha`` at alpha = 0 of one element alone [1/rad].

    Exact derivative of the panel solution (the quadratic form), not a finite difference.
    """
    if not (np.isscalar(chord_m) and np.isfinite(chord_m) and chord_m > 0.0):
        raise ValueError(f"chord_m = {chord_m!r}: allowed: a finite length > 0 m")
    sol = solve_elements([contour], 0.0, chords_m=[chord_m], moment_points_m=[[0.0, 0.0]])
    qx, qz = sol.force_forms_m[0]
    # cl = (-sin a Fx + cos a Fz) / c  ->  d/da at a = 0: (dFz/da - Fx) / c
    return float((2.0 * qz[0, 1] - qx[0, 0]) / sol.chords_m[0])


def solve_kutta_modes(contours: Sequence[np.ndarray], *, chords_m: Sequence[float], moment_points_m):
    """Quadratic forms of the sheet in ``v = (cos a, sin a, k_1, ..., k_n)``: the two base
    freestreams plus, per element e, a mode with no freestream and the Kutta sum
    ``gamma_first + gamma_last = k_e`` (a changed circulation of e; the others stay tangent and
    Kutta-closed, so the mode carries e's influence on them). The Kutta sum of e equals k_e, i.e.
    the flow no longer leaves e's trailing edge smoothly: how a viscous loss of circulation is put
    into the inviscid pair (:mod:`tailglide.aero.coupling`).

    Returns ``(force_forms_m, moment_forms_m2, speed_base)``: ``F_k / q = v^T Q[:, k] v`` with Q
    (n_elem, 2, m, m), ``M / q = v^T Q v`` with Q (n_elem, m, m) and the node speeds (N_i, m) per
    element, m = 2 + n_elem (the first two columns are :func:`solve_elements`'s)."""
    nodes = _check_contours(contours)
    _check_chords(chords_m, len(nodes))
    points = _check_points(moment_points_m, len(nodes))
    gammas = _solve_base(nodes, kutta_modes=True)
    qf, qm, _ = _quadratic_forms(nodes, gammas, points)
    return qf, qm, tuple(gammas)


# ----------------------------------------------------------------------------- solver core


def _normal_influence(starts: np.ndarray, ends: np.ndarray):
    """(P, P) normal velocities at the panel midpoints (rows) induced by linear vortex panels
    ``starts -> ends`` (columns) of unit start-node and unit end-node strength, and the (P, 2)
    outward unit normals.

    In the frame of panel k (panel on [0, L], ``zeta = xi + i eta``) the conjugate velocity of a
    sheet ``gamma(s)`` is ``-i / (2 pi) int_0^L gamma(s) / (zeta - s) ds``, in closed form with
    ``I0 = log(zeta / (zeta - L))`` (branch cut on the panel only), evaluated in real
    arithmetic. A panel's own midpoint takes the outside limit (right of the panel), arg I0 = pi.
    """
    seg = ends - starts
    length = np.hypot(seg[:, 0], seg[:, 1])
    tx, tz = seg[:, 0] / length, seg[:, 1] / length
    mid = 0.5 * (starts + ends)
    normals = np.column_stack([tz, -tx])  # outward for counter-clockwise contours
    dx = mid[:, :1] - starts[:, 0]
    dz = mid[:, 1:] - starts[:, 1]
    xi, eta = dx * tx + dz * tz, dz * tx - dx * tz
    xm = xi - length
    diag = np.diag_indices(length.size)
    xi[diag], eta[diag], xm[diag] = 0.5 * length, 0.0, -0.5 * length
    log_r = 0.5 * np.log((xi * xi + eta * eta) / (xm * xm + eta * eta))
    theta = np.arctan2(-eta * length, xi * xm + eta * eta)
    theta[diag] = np.pi
    # end-node weight a_end = zeta I0 / L - 1; start-node weight I0 (1 - zeta/L) + 1 = I0 - a_end
    end_re = (xi * log_r - eta * theta) / length - 1.0
    end_im = (xi * theta + eta * log_r) / length
    # normal velocity = Re[(u - i w)(nx + i nz)] = Im[conj(t) n a] / (2 pi)
    c_re = (normals[:, :1] * tx + normals[:, 1:] * tz) / (2.0 * np.pi)
    c_im = (normals[:, 1:] * tx - normals[:, :1] * tz) / (2.0 * np.pi)
    a_end = c_re * end_im + c_im * end_re
    a_start = c_re * (theta - end_im) + c_im * (log_r - end_re)
    return a_start, a_end, normals


def _solve_base(nodes: list[np.ndarray], kutta_modes: bool = False) -> list[np.ndarray]:
    """Node sheet strengths (= signed surface speeds) for alpha = 0 and 90 deg, per element; with
    ``kutta_modes`` also one column per element e for no freestream and the Kutta sum of e equal to
    1 (the others' 0): the flow of a unit extra circulation around e, the others kept tangent."""
    n_elem = len(nodes)
    starts = np.concatenate([c[:-1] for c in nodes])
    ends = np.concatenate([c[1:] for c in nodes])
    n_pan = starts.shape[0]
    # element e owns unknowns u0 .. u0 + n (its n + 1 nodes); panel k's start node is unknown column[k]
    column = np.concatenate([np.arange(c.shape[0] - 1) + sum(d.shape[0] for d in nodes[:e])
                             for e, c in enumerate(nodes)])
    # influence of the start and end nodes of every panel on every midpoint, compiled
    # (_normal_influence, assembled as a_start into column[k] and a_end into column[k] + 1)
    mat, normal = panel_system(starts, ends, column, n_pan + n_elem)
    rhs = np.zeros((n_pan + n_elem, 2 + (n_elem if kutta_modes else 0)))
    rhs[:n_pan, :2] = -normal  # tangency: A gamma = -V . n for V = (1, 0) and (0, 1)
    p0, slices = 0, []
    for e, c in enumerate(nodes):
        n = c.shape[0] - 1
        u0 = p0 + e
        mat[n_pan + e, u0] = mat[n_pan + e, u0 + n] = 1.0  # Kutta
        if kutta_modes:
            rhs[n_pan + e, 2 + e] = 1.0
        slices.append(slice(u0, u0 + n + 1))
        p0 += n
    gamma = np.linalg.solve(mat, rhs)
    return [gamma[s] for s in slices]


def _quadratic_forms(nodes, gammas, points):
    """Per element: force forms (2, 2, 2), moment form (2, 2) and circulation vector (2,)."""
    n_elem, m = len(nodes), gammas[0].shape[1]
    qf, qm, circ = np.empty((n_elem, 2, m, m)), np.empty((n_elem, m, m)), np.empty((n_elem, m))
    for e, (c, g) in enumerate(zip(nodes, gammas)):
        seg = np.diff(c, axis=0)
        length = np.hypot(seg[:, 0], seg[:, 1])
        t = seg / length[:, None]
        n = np.column_stack([t[:, 1], -t[:, 0]])
        ga, gb = g[:-1], g[1:]
        aa = np.einsum("ki,kj->kij", ga, ga)
        bb = np.einsum("ki,kj->kij", gb, gb)
        ab = np.einsum("ki,kj->kij", ga, gb)
        ab = ab + ab.transpose(0, 2, 1)
        # int_0^L gamma^2 ds and int_0^L s gamma^2 ds for gamma linear on the panel
        s0 = length[:, None, None] / 3.0 * (aa + 0.5 * ab + bb)
        s1 = length[:, None, None] ** 2 / 12.0 * (aa + ab + 3.0 * bb)
        # F / q = -int Cp n ds = int gamma^2 n ds (the constant part of Cp has no resultant)
        qf[e] = np.einsum("kc,kij->cij", n, s0)
        rel = c[:-1] - points[e]
        h = rel[:, 1] * n[:, 0] - rel[:, 0] * n[:, 1]  # nose-up arm: z Fx - x Fz
        qm[e] = np.einsum("k,kij->ij", h, s0) + s1.sum(axis=0)  # arm grows as s (t x n = 1)
        circ[e] = -0.5 * np.einsum("k,ki->i", length, ga + gb)  # clockwise positive
    return qf, qm, circ


def _coefficients(alpha, qf, qm, chords):
    e = _unit_freestreams(alpha)
    fx = np.einsum("ai,nij,aj->an", e, qf[:, 0], e)
    fz = np.einsum("ai,nij,aj->an", e, qf[:, 1], e)
    mom = np.einsum("ai,nij,aj->an", e, qm, e)
    ca, sa = e[:, :1], e[:, 1:]
    cl = (-sa * fx + ca * fz) / chords
    cd = (ca * fx + sa * fz) / chords
    return cl, cd, mom / chords**2


def _unit_freestreams(alpha: np.ndarray) -> np.ndarray:
    return np.column_stack([np.cos(alpha), np.sin(alpha)])


# ----------------------------------------------------------------------------- validation


def _alpha_array(alpha_rad) -> np.ndarray:
    alpha = np.atleast_1d(np.array(alpha_rad, dtype=float))
    if alpha.ndim != 1 or alpha.size == 0 or not np.all(np.isfinite(alpha)):
        raise ValueError(f"alpha_rad = {alpha_rad!r}: allowed: a finite angle or a non-empty "
                         "1-D array of finite angles in rad")
    return alpha


def _check_contours(contours) -> list[np.ndarray]:
    if isinstance(contours, np.ndarray) and contours.ndim == 2:
        raise ValueError(f"contours: got one array of shape {contours.shape}; allowed: a "
                         "sequence of (N, 2) arrays, e.g. [contour] for a single element")
    if not isinstance(contours, (list, tuple, np.ndarray)) or len(contours) == 0:
        raise ValueError(f"contours = {contours!r}: allowed: a non-empty sequence of (N, 2) arrays")
    return [_check_contour(i, c) for i, c in enumerate(contours)]


def _check_contour(i: int, contour) -> np.ndarray:
    name = f"contours[{i}]"
    c = np.array(contour, dtype=float)
    if c.ndim != 2 or c.shape[1] != 2:
        raise ValueError(f"{name} has shape {c.shape}; allowed: (N, 2) array of (x, z) points")
    if c.shape[0] < MIN_POINTS:
        raise ValueError(f"{name} has {c.shape[0]} points; allowed: at least {MIN_POINTS}")
    if not np.all(np.isfinite(c)):
        raise ValueError(f"{name} contains non-finite coordinates; allowed: finite values only")
    size = float(np.max(np.ptp(c, axis=0)))
    if not size > 0.0:
        raise ValueError(f"{name} has zero extent (all points equal); allowed: a closed section")
    gap = float(np.hypot(*(c[0] - c[-1])))
    if gap > _CLOSURE_RTOL * size:
        raise ValueError(
            f"{name} is not closed: first point {c[0].tolist()} and last point {c[-1].tolist()} "
            f"are {gap:.3g} apart; allowed: first point equal to last point (a closed trailing "
            "edge; close a blunt one before solving)")
    c[-1] = c[0]
    seg = np.diff(c, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    if np.any(length <= 1e-12 * size):
        j = int(np.argmin(length))
        raise ValueError(f"{name} repeats point {j} at {c[j].tolist()}; allowed: distinct "
                         "consecutive points")
    area = 0.5 * float(np.sum(c[:-1, 0] * c[1:, 1] - c[1:, 0] * c[:-1, 1]))
    if area <= 0.0:
        raise ValueError(
            f"{name} runs clockwise (signed area {area:.3g}); allowed: Selig order, trailing edge "
            "-> upper surface -> leading edge -> lower surface -> trailing edge, with x aft and "
            "z up (reverse the point order)")
    t_first, t_last = seg[0] / length[0], seg[-1] / length[-1]
    wedge = float(np.degrees(np.arccos(np.clip(-t_first @ t_last, -1.0, 1.0))))
    if wedge < MIN_TRAILING_EDGE_ANGLE_DEG:
        raise ValueError(
            f"{name} has a cusped trailing edge (included angle {wedge:.2f} deg between the first "
            f"and last panels); allowed: at least {MIN_TRAILING_EDGE_ANGLE_DEG:g} deg, a finite "
            "trailing-edge angle (this vortex-panel formulation is not valid at a cusp)")
    if wedge > MAX_TRAILING_EDGE_ANGLE_DEG:
        raise ValueError(
            f"{name} does not start at a trailing edge: the surfaces meet at its first point at "
            f"an included angle of {wedge:.1f} deg; allowed: at most "
            f"{MAX_TRAILING_EDGE_ANGLE_DEG:.0f} deg (start and end it at the trailing edge)")
    return c


def _check_chords(chords_m, n_elem: int) -> np.ndarray:
    chords = np.atleast_1d(np.array(chords_m, dtype=float))
    if chords.shape != (n_elem,):
        raise ValueError(f"chords_m = {chords_m!r}: {chords.size} value(s) for {n_elem} "
                         f"contour(s); allowed: one chord per contour")
    if not np.all(np.isfinite(chords) & (chords > 0.0)):
        raise ValueError(f"chords_m = {chords_m!r}: allowed: finite lengths > 0 m")
    return chords


def _check_points(moment_points_m, n_elem: int) -> np.ndarray:
    points = np.array(moment_points_m, dtype=float)
    if points.shape != (n_elem, 2):
        raise ValueError(f"moment_points_m has shape {points.shape} for {n_elem} contour(s); "
                         f"allowed: ({n_elem}, 2), one (x, z) point per contour")
    if not np.all(np.isfinite(points)):
        raise ValueError(f"moment_points_m = {points.tolist()}: allowed: finite coordinates")
    return points

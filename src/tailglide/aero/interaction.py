"""Viscous-inviscid interaction of several sections with their wakes: the flow side.

The boundary layers and wakes act on the outer flow through their mass defect ``m = ue ds``
(Lighthill's equivalent sources, 1958): constant-strength source panels of strength
``sigma = dm/ds`` on every surface panel and on a wake sheet behind each trailing edge, on top of
the linear-vortex panels of :mod:`tailglide.aero.panel` (the interior of each section stays at
rest, so a node's sheet strength is the outer surface speed). Every edge speed is then linear in
the mass defects, ``ue = ue_inv + D m`` (XFOIL's and MSES's formulation: Drela, 1989; Drela &
Giles, *AIAA J.* 25(10), 1987), and :mod:`tailglide.aero.interaction_newton` solves the boundary
layers and this relation together.

* **Kutta condition** on the nodes next to each trailing edge (the last boundary-layer stations):
  their edge speeds are equal, as the pressures at the trailing edge of the viscous flow are. The
  panel method's own condition, on the trailing-edge nodes themselves, leaves the viscous edge
  speeds of the two surfaces 2 % apart there and takes most of the viscous nose-up moment away
  (NACA 0012 at 4 deg, Re 7.9e5: cm 0.0001 against 0.0031 with it and the RANS's 0.0032);
  inviscid, the two conditions differ by 0.06 % in lift.
* **Wakes** follow the inviscid streamline from each trailing edge (midpoint steps), over the
  pair's length plus 1.5 chords, with panels growing geometrically from the trailing-edge panel's
  length; their speed at a node is the mean of the tangential speeds at the midpoints of the two
  panels beside it (a constant source panel has none at its own midpoint).
* The two trailing-edge panels carry no source: the boundary layers end at the nodes beside the
  trailing edge and the wake starts at it with their summed thicknesses.

Coordinates are in chords of the first element, the freestream speed is 1.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from tailglide.aero.influence import panel_system

#: Nodes per wake, and its length behind the pair's last trailing edge [chords].
WAKE_NODES = 40
WAKE_LENGTH = 1.5
#: The stagnation point is kept at least this fraction of its panel from either node (a node on
#: it would be a boundary-layer station at zero arc length).
_STAG_MARGIN = 1e-4
_TWO_PI = 2.0 * math.pi


def _frames(starts, ends):
    seg = ends - starts
    length = np.hypot(seg[:, 0], seg[:, 1])
    return length, (seg[:, 0] + 1j * seg[:, 1]) / length


def _log_term(points, starts, ends):
    """``(zeta, log(zeta / (zeta - L)), L, e)`` of every point in every panel's frame."""
    length, e = _frames(starts, ends)
    p = points[:, 0] + 1j * points[:, 1]
    zeta = (p[:, None] - (starts[:, 0] + 1j * starts[:, 1])[None, :]) * np.conj(e)[None, :]
    return zeta, np.log(zeta / (zeta - length[None, :])), length, e


def vortex_velocity(points, starts, ends):
    """Conjugate velocity ``(n_points, P)`` of linear vortex panels per unit start- and end-node
    strength (:func:`tailglide.aero.panel._normal_influence`'s kernel), global frame."""
    zeta, i0, length, e = _log_term(points, starts, ends)
    a_end = zeta * i0 / length - 1.0
    f = -1j / _TWO_PI * np.conj(e)[None, :]
    return f * (i0 - a_end), f * a_end


def source_velocity(points, starts, ends):
    """Conjugate velocity ``(n_points, P)`` of constant source panels per unit strength."""
    _, i0, _, e = _log_term(points, starts, ends)
    return i0 / _TWO_PI * np.conj(e)[None, :]


def _geometric(first, total, n):
    """``n`` lengths growing geometrically from ``first`` and summing to ``total``."""
    lo, hi = 1.0 + 1e-12, 2.0
    for _ in range(80):
        r = 0.5 * (lo + hi)
        lo, hi = (r, hi) if first * (r ** n - 1.0) / (r - 1.0) < total else (lo, r)
    return first * r ** np.arange(n)


class Sections:
    """The panel system of closed sections (Selig order, chords of the first element) with the
    interaction's Kutta condition, factorised once for all angles."""

    def __init__(self, contours, chords, moment_points, wake_nodes: int = WAKE_NODES):
        self.nodes = [np.asarray(c, dtype=float) for c in contours]
        self.chords = np.asarray(chords, dtype=float)
        self.points = np.asarray(moment_points, dtype=float)
        self.wake_nodes = wake_nodes
        self.starts = np.concatenate([c[:-1] for c in self.nodes])
        self.ends = np.concatenate([c[1:] for c in self.nodes])
        n_pan = self.starts.shape[0]
        self.n_pan = n_pan
        self.column = np.concatenate([np.arange(c.shape[0] - 1) + sum(d.shape[0] for d in self.nodes[:e])
                                      for e, c in enumerate(self.nodes)])
        mat, self.normal = panel_system(self.starts, self.ends, self.column, n_pan + len(self.nodes))
        self.gamma_slices, self.panel_slices, p0 = [], [], 0
        for e, c in enumerate(self.nodes):
            n = c.shape[0] - 1
            mat[n_pan + e, p0 + e + 1] = mat[n_pan + e, p0 + e + n - 1] = 1.0  # Kutta (module docstring)
            self.gamma_slices.append(slice(p0 + e, p0 + e + n + 1))
            self.panel_slices.append(slice(p0, p0 + n))
            p0 += n
        self.n_gamma = mat.shape[0]
        self.lu = lu_factor(mat)
        self.arc = [np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(c, axis=0).T))]) for c in self.nodes]

    def gamma_inviscid(self, alpha: float) -> np.ndarray:
        rhs = np.zeros(self.n_gamma)
        rhs[:self.n_pan] = -(self.normal[:, 0] * math.cos(alpha) + self.normal[:, 1] * math.sin(alpha))
        return lu_solve(self.lu, rhs)

    def velocity(self, points, gamma, alpha: float) -> np.ndarray:
        """Velocity ``(n, 2)`` of the freestream and the vortex sheet ``gamma`` at ``points``."""
        a_s, a_e = vortex_velocity(points, self.starts, self.ends)
        v = np.conj(a_s @ gamma[self.column] + a_e @ gamma[self.column + 1]) + complex(math.cos(alpha), math.sin(alpha))
        return np.column_stack([v.real, v.imag])

    def trace_wakes(self, alpha: float, gamma) -> list[np.ndarray]:
        """Wake node coordinates ``(wake_nodes, 2)`` per element (module docstring)."""
        x_end = max(c[:, 0].max() for c in self.nodes)
        wakes = []
        for e, c in enumerate(self.nodes):
            t_up, t_lo = c[1] - c[0], c[-2] - c[-1]
            first = 0.5 * (np.hypot(*t_up) + np.hypot(*t_lo))
            d = -(t_up / np.hypot(*t_up) + t_lo / np.hypot(*t_lo))
            d /= np.hypot(*d)
            steps = _geometric(first, x_end - c[0, 0] + WAKE_LENGTH * self.chords[e], self.wake_nodes - 1)
            pts = [c[0].copy()]
            for ds in steps:
                v = self.velocity((pts[-1] + 0.5 * ds * d)[None], gamma, alpha)[0]
                d = v / np.hypot(*v)
                pts.append(pts[-1] + ds * d)
            wakes.append(np.array(pts))
        return wakes


class Flow:
    """One angle of attack: the wakes, the edge speeds' linear dependence on the sources, and the
    boundary-layer nodes (every surface node but the trailing-edge ones, then each wake's nodes).

    ``stag[e] = (j, f)``: element e's stagnation point lies on its panel j (contour nodes j on the
    upper side, j + 1 on the lower), a fraction ``f`` along it."""

    def __init__(self, sections: Sections, alpha: float, reynolds: float, stag=None):
        s = sections
        self.sections, self.alpha, self.reynolds = s, float(alpha), float(reynolds)
        self.gamma_inv = s.gamma_inviscid(alpha)
        self.wakes = s.trace_wakes(alpha, self.gamma_inv)
        w_starts = np.concatenate([w[:-1] for w in self.wakes])
        w_ends = np.concatenate([w[1:] for w in self.wakes])
        src_starts, src_ends = np.concatenate([s.starts, w_starts]), np.concatenate([s.ends, w_ends])
        self.n_src = src_starts.shape[0]
        # surface tangency, inner side: the sources' normal speed, own panel -1/2
        mid = 0.5 * (s.starts + s.ends)
        v = np.conj(source_velocity(mid, src_starts, src_ends))
        sn = (v * np.conj(s.normal[:, 0] + 1j * s.normal[:, 1])[:, None]).real
        own = np.arange(s.n_pan)
        sn[own, own] = -0.5
        rhs = np.zeros((s.n_gamma, self.n_src))
        rhs[:s.n_pan] = -sn
        self.gamma_sigma = lu_solve(s.lu, rhs)  # d gamma / d sigma
        # wake midpoints: tangential speed of the vortex sheet and of the sources
        wm = 0.5 * (w_starts + w_ends)
        _, e_w = _frames(w_starts, w_ends)
        a_s, a_e = vortex_velocity(wm, s.starts, s.ends)
        by_gamma = np.zeros((wm.shape[0], s.n_gamma), dtype=complex)
        np.add.at(by_gamma.T, s.column, a_s.T)
        np.add.at(by_gamma.T, s.column + 1, a_e.T)

        def tangential(w):
            return (np.conj(w) * np.conj(e_w)[:, None]).real

        self.mid_gamma = tangential(by_gamma)
        self.mid_sigma = tangential(source_velocity(wm, src_starts, src_ends))
        wo = np.arange(wm.shape[0])
        self.mid_sigma[wo, s.n_pan + wo] = 0.0
        self.mid_inv = tangential(np.full((wm.shape[0], 1), complex(math.cos(alpha), -math.sin(alpha))))[:, 0] \
            + self.mid_gamma @ self.gamma_inv
        self._nodes()
        self.stag = list(stag) if stag is not None else [_find_stagnation(self.gamma_inv[g], c)
                                                         for g, c in zip(s.gamma_slices, s.nodes)]
        self.set_sides()

    def _nodes(self):
        s = self.sections
        self.surface_ids, self.wake_ids, k = [], [], 0
        for e, c in enumerate(s.nodes):
            n = c.shape[0] - 1
            self.surface_ids.append(np.arange(k, k + n - 1))  # contour nodes 1 .. n-1
            k += n - 1
            self.wake_ids.append(np.arange(k, k + self.wakes[e].shape[0]))
            k += self.wakes[e].shape[0]
        self.n_nodes = k
        self.node_x = np.zeros(k)
        for e, c in enumerate(s.nodes):
            self.node_x[self.surface_ids[e]] = c[1:-1, 0]
            self.node_x[self.wake_ids[e]] = self.wakes[e][:, 0]

    def set_sides(self):
        """Signs, boundary-layer order per side and arc lengths ``xi`` from the stagnation points."""
        s = self.sections
        self.sign, self.sides, self.xi = [], [], np.zeros(self.n_nodes)
        self.dxi_dstag = np.zeros((len(s.nodes), self.n_nodes))
        for e, c in enumerate(s.nodes):
            n = c.shape[0] - 1
            j, f = self.stag[e]
            arc = s.arc[e]
            s_st = arc[j] + min(max(f, _STAG_MARGIN), 1.0 - _STAG_MARGIN) * (arc[j + 1] - arc[j])
            self.sign.append(np.where(np.arange(n + 1) <= j, -1.0, 1.0))
            ids = self.surface_ids[e]
            up, lo = ids[np.arange(j, 0, -1) - 1], ids[np.arange(j + 1, n) - 1]
            wn = self.wake_ids[e]
            self.xi[up] = s_st - arc[j:0:-1]
            self.xi[lo] = arc[j + 1:n] - s_st
            self.xi[wn] = s_st + np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(self.wakes[e], axis=0).T))])
            self.dxi_dstag[e, up], self.dxi_dstag[e, lo], self.dxi_dstag[e, wn] = 1.0, -1.0, 1.0
            self.sides.append((up, lo, wn))

    def stag_speed_sensitivity(self, e: int, ue) -> tuple[tuple[int, int], np.ndarray]:
        """The two nodes of element e's stagnation panel and d(s_stag)/d(their edge speeds)."""
        j, f = self.stag[e]
        a, b = self.surface_ids[e][j - 1], self.surface_ids[e][j]
        if not _STAG_MARGIN < f < 1.0 - _STAG_MARGIN:
            return (a, b), np.zeros(2)
        arc = self.sections.arc[e]
        return (a, b), (arc[j + 1] - arc[j]) * np.array([ue[b], -ue[a]]) / (ue[a] + ue[b]) ** 2

    def source_of_mass(self) -> np.ndarray:
        """``(n_src, n_nodes)``: panel sources from the nodes' mass defects (module docstring)."""
        s = self.sections
        out = np.zeros((self.n_src, self.n_nodes))
        for e, c in enumerate(s.nodes):
            n = c.shape[0] - 1
            k = np.arange(1, n - 1)  # panels between two boundary-layer nodes
            rows = s.panel_slices[e].start + k
            ds = s.arc[e][k + 1] - s.arc[e][k]
            ids, sign = self.surface_ids[e], self.sign[e]
            out[rows, ids[k - 1]] = -sign[k] / ds
            out[rows, ids[k]] = sign[k + 1] / ds
        row = s.n_pan
        for e, w in enumerate(self.wakes):
            ids = self.wake_ids[e]
            lw = np.hypot(*np.diff(w, axis=0).T)
            r = row + np.arange(lw.size)
            out[r, ids[:-1]] = -1.0 / lw
            out[r, ids[1:]] = 1.0 / lw
            row += lw.size
        return out

    def edge_speed_maps(self) -> tuple[np.ndarray, np.ndarray]:
        """``(ue_inv, E)``: edge speeds at every node ``ue = ue_inv + E sigma``."""
        s = self.sections
        ue_inv = np.zeros(self.n_nodes)
        E = np.zeros((self.n_nodes, self.n_src))
        row = 0
        for e, c in enumerate(s.nodes):
            n = c.shape[0] - 1
            g = s.gamma_slices[e]
            gi, gs = self.gamma_inv[g], self.gamma_sigma[g]
            sign = self.sign[e]
            ids = self.surface_ids[e]
            ue_inv[ids] = sign[1:n] * gi[1:n]
            E[ids] = sign[1:n, None] * gs[1:n]
            wn = self.wake_ids[e]
            mi = self.mid_inv[row:row + wn.size - 1]
            me = self.mid_gamma[row:row + wn.size - 1] @ self.gamma_sigma + self.mid_sigma[row:row + wn.size - 1]
            ue_inv[wn[0]] = 0.5 * (sign[1] * gi[1] + sign[n - 1] * gi[n - 1])
            E[wn[0]] = 0.5 * (sign[1] * gs[1] + sign[n - 1] * gs[n - 1])
            ue_inv[wn[1:-1]] = 0.5 * (mi[:-1] + mi[1:])
            E[wn[1:-1]] = 0.5 * (me[:-1] + me[1:])
            ue_inv[wn[-1]], E[wn[-1]] = mi[-1], me[-1]
            row += wn.size - 1
        return ue_inv, E

    def move_stagnation(self, U) -> None:
        """Follow the state's edge speeds (XFOIL's way): a node beside the stagnation panel with
        reversed flow moves the panel (its speed changes sign, its side changes); the point along
        the panel follows the speeds of its two nodes."""
        for e, c in enumerate(self.sections.nodes):
            n = c.shape[0] - 1
            ids, sign = self.surface_ids[e], self.sign[e]
            j, _ = self.stag[e]

            def signed(k, sign=sign, ids=ids):
                return sign[k] * U[3, ids[k - 1]]

            if j + 2 <= n - 1 and signed(j + 1) < 0.0:
                k = j + 1
                while k + 2 <= n - 1 and signed(k + 1) < 0.0:
                    k += 1
                U[3, ids[j:k]] *= -1.0
                j = k
            elif j - 1 >= 1 and signed(j) > 0.0:
                k = j - 1
                while k - 1 >= 1 and signed(k) > 0.0:
                    k -= 1
                U[3, ids[k:j]] *= -1.0
                j = k
            a, b = U[3, ids[j - 1]], U[3, ids[j]]
            self.stag[e] = (j, float(a / (a + b)))
        self.set_sides()


def _find_stagnation(gamma, contour) -> tuple[int, float]:
    """The sign change of the surface speed nearest the leading edge: (panel j, fraction)."""
    i_le = int(np.argmin(contour[:, 0]))
    cross = np.nonzero((gamma[:-1] < 0.0) & (gamma[1:] >= 0.0))[0]
    cross = cross[(cross >= 1) & (cross <= gamma.size - 3)]
    j = int(cross[np.argmin(np.abs(cross - i_le))])
    return j, float(gamma[j] / (gamma[j] - gamma[j + 1]))

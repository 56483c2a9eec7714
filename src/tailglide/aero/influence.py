"""Compiled influence matrices of the vortex lattice (:mod:`tailglide.aero.vlm`) and of the panel
method (:mod:`tailglide.aero.panel`).

Each kernel is the NumPy expression of its module (``vlm._horseshoe_blocks``,
``panel._normal_influence``) written out per pair of point and vortex, in the same order of
operations, so the matrices agree with the NumPy ones to rounding; without the
``(M, N)`` temporaries the optimiser's table build (one per design) runs several times faster.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tailglide import numba_cache  # noqa: F401  (registers the cache key over every kernel file)

_K4 = 1.0 / (4.0 * np.pi)


@njit(cache=True, inline="always")
def _horseshoe(px, py, pz, ax, ay, az, r0x, r0y, r0z, len2, core, core2, lim):
    """Velocity (u, v, w) at (px, py, pz) of the unit horseshoe ``+inf -> a -> b -> +inf``,
    ``r0 = b - a``, ``len2 = |r0|^2``, ``core2 = core^2``, ``lim = core^2 len2``: vlm._horseshoe_blocks, one pair."""
    r1x, r1y, r1z = px - ax, py - ay, pz - az
    r2x, r2y, r2z = r1x - r0x, r1y - r0y, r1z - r0z
    d1, d2 = r1y * r1y + r1z * r1z, r2y * r2y + r2z * r2z
    n1 = max(math.sqrt(d1 + r1x * r1x), core)
    n2 = max(math.sqrt(d2 + r2x * r2x), core)
    cx, cy, cz = r1y * r2z - r1z * r2y, r1z * r2x - r1x * r2z, r1x * r2y - r1y * r2x
    c2 = cx * cx + cy * cy + cz * cz
    t = r0x * r1x + r0y * r1y + r0z * r1z
    f = 0.0
    if c2 > lim:
        f = _K4 * (t / n1 - (t - len2) / n2) / c2
    g1 = 0.0
    if d1 > core2:
        g1 = _K4 * (1.0 + r1x / n1) / d1
    g2 = 0.0
    if d2 > core2:
        g2 = _K4 * (1.0 + r2x / n2) / d2
    return f * cx, f * cy - g2 * r2z + g1 * r1z, f * cz + g2 * r2y - g1 * r1y


@njit(cache=True)
def horseshoe_normal_matrix(p, normal, a, b, core):
    """(M, N) normal velocity ``v . n`` at points ``p`` (M, 3) with unit normals ``normal``
    (M, 3) of the unit horseshoes ``a -> b`` (N, 3)."""
    m, n = p.shape[0], a.shape[0]
    out = np.empty((m, n))
    core2 = core * core
    for j in range(n):
        r0x, r0y, r0z = b[j, 0] - a[j, 0], b[j, 1] - a[j, 1], b[j, 2] - a[j, 2]
        len2 = r0x * r0x + r0y * r0y + r0z * r0z
        lim = core2 * len2
        for i in range(m):
            u, v, w = _horseshoe(p[i, 0], p[i, 1], p[i, 2], a[j, 0], a[j, 1], a[j, 2], r0x, r0y, r0z,
                                 len2, core, core2, lim)
            out[i, j] = u * normal[i, 0] + v * normal[i, 1] + w * normal[i, 2]
    return out


@njit(cache=True)
def horseshoe_velocity(p, a, b, core, gamma):
    """(3, M) velocity at points ``p`` (M, 3) of the horseshoes ``a -> b`` (N, 3) of strengths
    ``gamma`` (N,)."""
    m, n = p.shape[0], a.shape[0]
    out = np.zeros((3, m))
    core2 = core * core
    for j in range(n):
        r0x, r0y, r0z = b[j, 0] - a[j, 0], b[j, 1] - a[j, 1], b[j, 2] - a[j, 2]
        len2 = r0x * r0x + r0y * r0y + r0z * r0z
        lim = core2 * len2
        for i in range(m):
            u, v, w = _horseshoe(p[i, 0], p[i, 1], p[i, 2], a[j, 0], a[j, 1], a[j, 2], r0x, r0y, r0z,
                                 len2, core, core2, lim)
            out[0, i] += u * gamma[j]
            out[1, i] += v * gamma[j]
            out[2, i] += w * gamma[j]
    return out


@njit(cache=True, inline="always")
def _panel_frames(starts, ends):
    p = starts.shape[0]
    normals = np.empty((p, 2))
    length, tx, tz = np.empty(p), np.empty(p), np.empty(p)
    for k in range(p):
        sx, sz = ends[k, 0] - starts[k, 0], ends[k, 1] - starts[k, 1]
        length[k] = np.hypot(sx, sz)
        tx[k], tz[k] = sx / length[k], sz / length[k]
        normals[k, 0], normals[k, 1] = tz[k], -tx[k]
    return length, tx, tz, normals


@njit(cache=True, inline="always")
def _panel_pair(i, k, mx, mz, nx, nz, starts, length, tx, tz):
    """(start-node, end-node) normal velocity at midpoint i (mx, mz), normal (nx, nz), of panel k."""
    two_pi = 2.0 * np.pi
    lk = length[k]
    if i == k:
        xi, eta, xm = 0.5 * lk, 0.0, -0.5 * lk
    else:
        dx, dz = mx - starts[k, 0], mz - starts[k, 1]
        xi, eta = dx * tx[k] + dz * tz[k], dz * tx[k] - dx * tz[k]
        xm = xi - lk
    log_r = 0.5 * np.log((xi * xi + eta * eta) / (xm * xm + eta * eta))
    theta = np.pi if i == k else np.arctan2(-eta * lk, xi * xm + eta * eta)
    end_re = (xi * log_r - eta * theta) / lk - 1.0
    end_im = (xi * theta + eta * log_r) / lk
    c_re = (nx * tx[k] + nz * tz[k]) / two_pi
    c_im = (nz * tx[k] - nx * tz[k]) / two_pi
    return c_re * (theta - end_im) + c_im * (log_r - end_re), c_re * end_im + c_im * end_re


@njit(cache=True)
def panel_normal_influence(starts, ends):
    """``(a_start, a_end, normals)`` of panel._normal_influence: (P, P) normal velocities at the
    panel midpoints of linear vortex panels ``starts -> ends`` of unit start- and end-node
    strength, and the (P, 2) outward normals."""
    p = starts.shape[0]
    a_start, a_end = np.empty((p, p)), np.empty((p, p))
    length, tx, tz, normals = _panel_frames(starts, ends)
    for i in range(p):
        mx, mz = 0.5 * (starts[i, 0] + ends[i, 0]), 0.5 * (starts[i, 1] + ends[i, 1])
        for k in range(p):
            a_start[i, k], a_end[i, k] = _panel_pair(i, k, mx, mz, normals[i, 0], normals[i, 1], starts, length,
                                                     tx, tz)
    return a_start, a_end, normals


@njit(cache=True)
def panel_system(starts, ends, column, n_unknowns):
    """Tangency rows of the panel method's matrix, ``(mat, normals)``: ``mat`` (n_unknowns,
    n_unknowns) zero but for rows 0..P-1, where panel k's start-node influence is added to column
    ``column[k]`` and its end-node influence to ``column[k] + 1`` (what panel._solve_base assembles
    from :func:`panel_normal_influence`, the same sums)."""
    p = starts.shape[0]
    mat = np.zeros((n_unknowns, n_unknowns))
    length, tx, tz, normals = _panel_frames(starts, ends)
    for i in range(p):
        mx, mz = 0.5 * (starts[i, 0] + ends[i, 0]), 0.5 * (starts[i, 1] + ends[i, 1])
        for k in range(p):
            a_s, a_e = _panel_pair(i, k, mx, mz, normals[i, 0], normals[i, 1], starts, length, tx, tz)
            mat[i, column[k]] += a_s
            mat[i, column[k] + 1] += a_e
    return mat, normals

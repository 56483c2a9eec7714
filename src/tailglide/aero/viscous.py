"""Profile drag of an element in the pair relative to the isolated section: integral turbulent
boundary layers on the inviscid surface speeds and the Squire-Young formula.

The section tables give the drag of a section alone in a uniform stream. In the pair the other
element changes the speed along each surface (faster in the channel between them at small gaps,
slower on the side that faces away), so the boundary layers, and the drag, differ at the same
lift. This module estimates that change as a ratio, for boundary layers turbulent from the
stagnation point (``transition = "turbulent"``):

* momentum thickness from the momentum-integral equation with the power-law friction
  Cf = 0.0256 Re_theta^-1/4 and a constant shape factor H = 1.4, which integrates in closed form
  (the quadrature of Truckenbrodt's type; Schlichting & Gersten, *Boundary-Layer Theory*, 2017,
  sec. 18.5):  theta^(5/4) U^(5(H+2)/4) = 0.016 nu^(1/4) int_0^s U^4 ds';
* drag of each surface from its trailing-edge momentum thickness (Squire & Young, ARC R&M 1838,
  1937):  cd = 2 (theta / c) (U_te / V)^((H + 5) / 2).

The ratio of the pair element's drag to the isolated section's at the angle where it carries the
same inviscid lift multiplies the section table's drag; the constants cancel in it (the Reynolds
number too: theta ~ Re^-1/5 on both), so it is a property of the inviscid speeds alone. The
panel method puts a stagnation point at the trailing edge of a closed section, so each surface
is integrated up to ``X_CUT`` of the chord (the ratio moves by < 1e-3 between 0.95 and 0.99).
"""

from __future__ import annotations

import numpy as np

H = 1.4
X_CUT = 0.97


def squire_young_cd(nodes: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """Drag of both surfaces of one element [on its chord, times Re^(1/5)] from the signed node
    speeds ``speed`` (n_alpha, N) (``V_s / V``, positive along the point order; Selig-order
    contour ``nodes`` (N, 2)), shape (n_alpha,)."""
    speed = np.atleast_2d(speed)
    x = nodes[:, 0]
    x_le = float(x.min())
    chord = float(x.max()) - x_le
    xs = (x - x_le) / chord
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(nodes, axis=0).T))]) / chord
    i_le = int(np.argmin(x))
    front = np.flatnonzero(xs < 0.35)
    lo, hi = int(front[0]), int(front[-1])
    out = np.zeros(speed.shape[0])
    for a, w_all in enumerate(speed):
        w = w_all[lo:hi + 1]
        k = np.flatnonzero((w[:-1] < 0.0) & (w[1:] >= 0.0)) + lo  # the flow splits: upper back, lower on
        k = int(k[np.argmin(np.abs(k - i_le))]) if k.size else i_le
        f = w_all[k] / (w_all[k] - w_all[k + 1])
        s_stag = s[k] + f * (s[k + 1] - s[k])
        for path in (np.arange(k, -1, -1), np.arange(k + 1, x.size)):
            aft = np.flatnonzero((xs[path] >= X_CUT) & (np.arange(path.size) > 3))
            path = path[: aft[0] + 1] if aft.size else path
            dist = np.concatenate([[0.0], np.abs(s[path] - s_stag)])
            u = np.concatenate([[0.0], np.abs(w_all[path])])
            integral = float(np.sum(0.5 * (u[1:] ** 4 + u[:-1] ** 4) * np.diff(dist)))
            u_te = max(float(u[-1]), 1e-6)
            theta = (0.016 * integral) ** 0.8 / u_te ** (H + 2.0)
            out[a] += 2.0 * theta * u_te ** (0.5 * (H + 5.0))
    return out


def pair_drag_ratio(pair, iso, alpha_rad: np.ndarray, alpha_iso_rad: np.ndarray) -> np.ndarray:
    """Ratio (n_alpha, n_elem) of each element's Squire-Young drag in ``pair`` (a
    :class:`~tailglide.aero.panel.PanelSolution`) at ``alpha_rad`` to the isolated section's
    (``iso``, one element) at ``alpha_iso_rad`` (n_alpha, n_elem)."""
    speeds = pair.surface_speed(alpha_rad)
    return np.column_stack([squire_young_cd(pair.nodes_m[e], sp)
                            / squire_young_cd(iso.nodes_m[0], iso.surface_speed(alpha_iso_rad[:, e])[0])
                            for e, sp in enumerate(speeds)])

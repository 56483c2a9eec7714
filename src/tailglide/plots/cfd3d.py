"""3-D CFD field figures (the paper's Figures 12-13): velocity magnitude at mid-span and near a
side plate, the tip/plate vortex in a cross-flow plane behind the tail, and the surface pressure
on the sections, from the ``surfaces`` output of a finished 3-D case
(:func:`tailglide.cfd.fields.read_surface_raw`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tailglide.cfd.fields import read_surface_raw
from tailglide.io import save_figure


def _speed_map(ax, xyz, u, axes: tuple[int, int], window, chord_m: float, label: str, bodies=()):
    from matplotlib.path import Path as PolyPath
    from matplotlib.tri import Triangulation

    a, b = xyz[:, axes[0]] / chord_m, xyz[:, axes[1]] / chord_m
    pad = 0.1
    keep = (a > window[0] - pad) & (a < window[1] + pad) & (b > window[2] - pad) & (b < window[3] + pad)
    a, b, speed = a[keep], b[keep], np.linalg.norm(u[keep], axis=1)
    tri = Triangulation(a, b)
    if len(bodies):  # the cut runs through the sections: mask the triangles inside them
        cen = np.column_stack([a[tri.triangles].mean(axis=1), b[tri.triangles].mean(axis=1)])
        inside = np.zeros(len(cen), dtype=bool)
        for contour in bodies:
            inside |= PolyPath(np.asarray(contour) / chord_m).contains_points(cen)
        tri.set_mask(inside)
    art = ax.tricontourf(tri, speed, levels=40, cmap="jet")
    for contour in bodies:
        ax.fill(*(np.asarray(contour) / chord_m).T, color="0.3")
    ax.set_aspect("equal")
    ax.set_xlim(window[0], window[1])
    ax.set_ylim(window[2], window[3])
    ax.set_title(label, fontsize=9)
    return art, keep


def fields_figure(case_dir: str | Path, out_png: str | Path, tail, *, speed_m_s: float, alpha_deg: float,
                  title: str = "") -> Path:
    """Four panels of one finished 3-D case into ``out_png``: |U| at mid-span and near the plate
    (x-z planes), the cross-flow plane (y-z) with the in-plane velocity as arrows over |U|, and
    the pressure coefficient on the walls seen from above (x-y)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    c, span_m = tail.chord_m, tail.span_m
    bodies = list(tail.element_coordinates_m(100))
    fig, axs = plt.subplots(2, 2, figsize=(11, 8.5))
    near = f"|U| near the plate (y = b/2 - 0.1 c = {0.5 * span_m - 0.1 * c:.3g} m)"
    for ax, name, label in ((axs[0, 0], "midspan", "|U| at mid-span (y = 0)"), (axs[0, 1], "nearplate", near)):
        xyz, u = read_surface_raw(case_dir, "U", name)
        art, _ = _speed_map(ax, xyz, u, (0, 2), (-1.0, 2.5, -1.2, 1.2), c, label, bodies)
        ax.set_xlabel("x / c (aft)")
        ax.set_ylabel("z / c (up)")
        fig.colorbar(art, ax=ax, label="|U| [m/s]", shrink=0.8)
    ax = axs[1, 0]
    xyz, u = read_surface_raw(case_dir, "U", "crossflow")
    window = (0.0, 0.5 * span_m / c + 1.0, -1.2, 1.2)
    art, keep = _speed_map(ax, xyz, u, (1, 2), window, c,
                           "cross-flow plane 0.5 c behind the tail: |U|, arrows (v, w - V sin alpha)")
    y, z, v = xyz[keep, 1] / c, xyz[keep, 2] / c, u[keep, 1]
    w = u[keep, 2] - speed_m_s * np.sin(np.radians(alpha_deg))  # the disturbance: vortices show as swirls
    step = max(1, len(y) // 600)
    ax.quiver(y[::step], z[::step], v[::step], w[::step], angles="xy", scale_units="xy", scale=speed_m_s / 2.0,
              width=0.002, color="k")  # an arrow 0.1 c long: 5 % of V
    ax.axvline(0.5 * span_m / c, color="w", lw=0.8, ls="--")
    ax.set_xlabel("y / c (span, plate at b/2)")
    ax.set_ylabel("z / c")
    fig.colorbar(art, ax=ax, label="|U| [m/s]", shrink=0.8)
    ax = axs[1, 1]
    xyz, p = read_surface_raw(case_dir, "p", "walls")
    cp = p / (0.5 * speed_m_s**2)
    z_upper = float(tail.leading_edges_m()[0, 1])
    top = (xyz[:, 2] > z_upper + 1e-4) & (xyz[:, 1] < 0.5 * span_m - 1e-4)  # the upper element's top surface
    art = ax.scatter(xyz[top, 0] / c, xyz[top, 1] / c, c=cp[top], s=6, cmap="coolwarm", vmin=-1.5, vmax=1.0)
    ax.axhline(0.5 * span_m / c, color="k", lw=1.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x / c")
    ax.set_ylabel("y / c (plate at b/2)")
    ax.set_title("Cp on the upper element's top surface, from above", fontsize=9)
    fig.colorbar(art, ax=ax, label="Cp", shrink=0.8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = save_figure(fig, out_png, dpi=120)
    plt.close(fig)
    return path

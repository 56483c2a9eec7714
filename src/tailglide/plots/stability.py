"""The linear modes of a stability report (:mod:`tailglide.studies.stability`) in the complex
plane: each mode's eigenvalues [1/s] with its own colour and marker, rays of constant damping
ratio, and a second panel on the slow modes when the fast ones would squeeze them to a dot."""

from __future__ import annotations

import math

import numpy as np

from tailglide.plots.flight import _figure

#: Damping ratios drawn as rays from the origin.
DAMPING_RAYS = (0.1, 0.3, 0.5, 0.7)
#: A mode is "slow" (the zoomed panel) when its largest |eigenvalue| is below this share of the largest.
SLOW_SHARE = 0.05
MARKERS = ("x", "o", "s", "^", "D", "v", "P", "*")


def _rays(ax, radius: float) -> None:
    for zeta in DAMPING_RAYS:
        angle = math.acos(zeta)
        for sign in (1, -1):
            ax.plot([0, -radius * zeta], [0, sign * radius * math.sin(angle)], color="0.82", lw=0.8, zorder=0)
        ax.annotate(f"ζ = {zeta:g}", (-radius * zeta, radius * math.sin(angle)), fontsize=7, color="0.55",
                    ha="center", va="bottom")


def _panel(ax, modes, title: str) -> None:
    points = np.array([e for _, roots, _ in modes for e in roots], dtype=complex)
    radius = 1.15 * float(np.max(np.abs(points))) if points.size and np.max(np.abs(points)) > 0 else 1.0
    _rays(ax, radius)
    for name, roots, style in modes:
        roots = np.asarray(roots, dtype=complex)
        ax.plot(roots.real, roots.imag, ms=9, mew=2, ls="none", mfc="none", label=name, **style)
    ax.axvline(0.0, color="k", lw=0.9)
    ax.axhline(0.0, color="k", lw=0.5)
    lim = radius
    ax.set_xlim(-lim, max(0.25 * lim, 1.15 * max((p.real for p in points), default=0.0)))
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("Re λ [1/s] (left: decays)")
    ax.set_ylabel("Im λ [rad/s]")
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")


def root_locus_figure(modes, *, title: str | None = None, fig=None):
    """The eigenvalues of ``modes``, a list of (name, eigenvalues) with complex eigenvalues [1/s],
    in the complex plane; a second panel zooms on the slow modes (largest |eigenvalue| below
    :data:`SLOW_SHARE` of the largest of all) when there are both."""
    fig = fig if fig is not None else _figure(figsize=(9, 4.5), layout="constrained")
    fig.clear()
    colours = [f"C{i}" for i in range(10)]
    modes = [(name, [complex(e) for e in roots], {"marker": MARKERS[i % len(MARKERS)], "color": colours[i % 10]})
             for i, (name, roots) in enumerate(m for m in modes if len(m[1]))]
    if not modes:
        fig.text(0.5, 0.5, "no modes (the scenario has no trim)", ha="center", va="center", color="0.4")
        return fig
    size = [max(abs(e) for e in roots) for _, roots, _ in modes]
    slow = [m for m, s in zip(modes, size) if s < SLOW_SHARE * max(size)]
    axes = fig.subplots(1, 2 if slow and len(slow) < len(modes) else 1, squeeze=False)[0]
    _panel(axes[0], modes, "eigenvalues")
    if len(axes) > 1:
        _panel(axes[1], slow, "slow modes (zoom)")
    if title:
        fig.suptitle(title)
    return fig

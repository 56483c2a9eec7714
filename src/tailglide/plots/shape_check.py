"""The shape as the user is editing it, valid or not: the two sections of
:func:`tailglide.plots.flight.shape_figure`, with the stretch where they overlap (or come closer
than the clearance a valid shape keeps) filled in red and labelled, so an invalid L1, L2 is seen."""

from __future__ import annotations

import numpy as np

from tailglide.geometry.tail import MIN_CLEARANCE_CHORDS
from tailglide.plots.flight import shape_figure

OVERLAP_COLOUR = "#c0392b"


def clearance_profile(tail, n: int = 400):
    """Where the chords overlap in x: x [m], the lower surface of the upper section and the upper
    surface of the lower one [m] (None when the sections do not overlap in x)."""
    (xu_le, zu), (xl_le, zl) = tail.leading_edges_m()
    c = tail.chord_m
    x0, x1 = max(xu_le, xl_le), min(xu_le, xl_le) + c
    if x1 <= x0:
        return None
    x = np.linspace(x0, x1, n)
    _, upper_bottom = tail.section.surfaces((x - xu_le) / c)
    lower_top, _ = tail.section.surfaces((x - xl_le) / c)
    return x, zu + upper_bottom * c, zl + lower_top * c


def shape_check_figure(tail, *, fig=None):
    """:func:`~tailglide.plots.flight.shape_figure` of ``tail`` with its overlap marked: where the
    upper section's lower surface is below the lower section's upper surface plus the least
    clearance (:data:`tailglide.geometry.tail.MIN_CLEARANCE_CHORDS`), filled and labelled with the
    minimum clearance."""
    fig = shape_figure(tail, fig=fig)
    ax = fig.axes[0]
    profile = clearance_profile(tail)
    if profile is None:
        return fig
    x, bottom, top = profile
    c = tail.chord_m
    gap = bottom - top
    bad = gap < MIN_CLEARANCE_CHORDS * c
    if not bad.any():
        return fig
    what = "overlap" if gap.min() < 0 else "too close"
    ax.fill_between(x / c, np.minimum(bottom, top) / c, np.maximum(bottom, top + MIN_CLEARANCE_CHORDS * c) / c,
                    where=bad, color=OVERLAP_COLOUR, alpha=0.8,
                    label=f"{what} (min clearance {gap.min() * 1e3:.3g} mm)")
    i = int(np.argmin(gap))
    ax.annotate(f"sections {what}", (x[i] / c, 0.5 * (bottom[i] + top[i]) / c), xytext=(0.0, -0.6 - tail.gap_chords),
                textcoords="data", color=OVERLAP_COLOUR, ha="center", fontsize=9,
                arrowprops={"arrowstyle": "->", "color": OVERLAP_COLOUR})
    ax.legend(fontsize=8)
    return fig

"""A Monte Carlo campaign summed up for the desktop application: histograms of the range and the
height at T_b (flights meeting eq 5 and not, stacked) and the estimate of P(success) as the
flights accumulate, with its confidence band (computed by the caller, e.g. Wilson's)."""

from __future__ import annotations

import numpy as np

from tailglide.plots.flight import _figure


def campaign_summary_figure(range_m, height_m, success, n, probability, low, high, *, chord_length_m: float,
                            confidence: float = 0.95, title: str | None = None, fig=None):
    """``range_m``, ``height_m``, ``success``: one per flight; ``n``, ``probability``, ``low``,
    ``high``: the estimate of P(success) after the first n flights and its interval."""
    fig = fig if fig is not None else _figure(figsize=(13, 4.2), layout="constrained")
    fig.clear()
    ax_r, ax_h, ax_p = fig.subplots(1, 3)
    ok = np.asarray(success, dtype=bool)
    for ax, values, name in ((ax_r, range_m, "range at $T_b$ [m]"), (ax_h, height_m, "altitude at $T_b$ [m]")):
        v = np.asarray(values, dtype=float)
        finite = np.isfinite(v)
        bins = np.histogram_bin_edges(v[finite], bins=30) if finite.any() else 10
        ax.hist([v[finite & ok], v[finite & ~ok]], bins=bins, stacked=True, color=["#1e8449", "#c0392b"],
                label=[f"constraints met ({(finite & ok).sum():,})", f"not met ({(finite & ~ok).sum():,})"])
        ax.set_xlabel(name)
        ax.set_ylabel("flights")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    ax_r.axvline(chord_length_m, color="k", ls="--", lw=1, label="zone chord")
    n = np.asarray(n)
    ax_p.fill_between(n, low, high, color="#aed6f1", label=f"{confidence:.0%} interval")
    ax_p.plot(n, probability, color="#1f618d", lw=1.6, label="P(success) estimate")
    ax_p.set_xscale("log")
    ax_p.set_ylim(-0.02, 1.02)
    ax_p.set_xlabel("flights")
    ax_p.set_ylabel("P(success)")
    ax_p.set_title(f"after {int(n[-1]):,} flights: {probability[-1]:.4f} [{low[-1]:.4f}, {high[-1]:.4f}]", fontsize=9)
    ax_p.grid(True, alpha=0.3, which="both")
    ax_p.legend(fontsize=8, loc="lower right")
    if title:
        fig.suptitle(title)
    return fig

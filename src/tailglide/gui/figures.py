"""Figures and rows the result tabs draw (no Qt): flights overlaid with curves told apart, a
campaign's histograms and the convergence of P(success), the table of an optimisation."""

from __future__ import annotations


def overlay_figure(datasets, labels, *, title=None, fig=None):
    """:func:`tailglide.plots.trajectory_figure` of several flights, each curve with its own line style
    and marker (:func:`tailglide.plots.styles.distinguish_lines`), the legend below the panels."""
    from tailglide.plots import trajectory_figure
    from tailglide.plots.styles import distinguish_lines

    fig = trajectory_figure(datasets, labels, title=title, fig=fig)
    distinguish_lines(fig)
    first = fig.axes[0]
    if first.get_legend() is not None:  # below the panels: long labels do not squeeze them
        handles, names = first.get_legend_handles_labels()
        first.get_legend().remove()
        fig.legend(handles, names, loc="outside lower center", fontsize=8,
                   ncols=1 if max(map(len, names)) > 40 else min(len(names), 3))
    return fig


def optimization_rows(o: dict) -> list[dict]:
    """The table of an optimisation: the shape, range, height and verdict before and after, and
    what the search did (the summary of :func:`tailglide.studies.optimize.run_optimization`)."""
    rows = []
    for label, ds, tail in (("before", o["before"], o["tail_before"]), ("after", o["after"], o["tail_after"])):
        if ds is None:
            continue
        a = ds.attrs
        rows.append({"design": label, "L1 [c]": f"{tail.gap_chords:.4g}", "L2 [c]": f"{tail.stagger_chords:.4g}",
                     "range at T_b [m]": f"{a['range_at_crossing_m']:.1f}",
                     "altitude at T_b [m]": f"{a['height_at_crossing_m']:.1f}",
                     "constraints met": "yes" if a["mission_success"] else "NO"})
    s = o["summary"]
    best = s.get("best") or {}
    for name, m in s.get("methods", {}).items():
        rows.append({"design": f"method {name}", "L1 [c]": f"{m['recheck_x'][0]:.4g}" if m.get("recheck_x") else "",
                     "L2 [c]": f"{m['recheck_x'][1]:.4g}" if m.get("recheck_x") else "",
                     "range at T_b [m]": f"{m['recheck']['range_m']:.1f}" if m.get("recheck") else "",
                     "altitude at T_b [m]": f"{m['recheck']['height_m']:.1f}" if m.get("recheck") else "",
                     "constraints met": m.get("message", "")})
    if best:
        rows.append({"design": "gain", "L1 [c]": "", "L2 [c]": "", "range at T_b [m]": f"{best['gain']:+.1%}",
                     "altitude at T_b [m]": "", "constraints met": f"{s['designs_flown_own_source']} designs flown"})
    return rows


def convergence(success, confidence: float, points: int = 120):
    """P(success) after the first n flights, at about ``points`` n spaced logarithmically, with the
    Wilson interval of :func:`tailglide.studies.statistics.wilson_interval`: (n, p, low, high)."""
    import numpy as np

    from tailglide.studies.statistics import wilson_interval

    ok = np.asarray(success, dtype=bool)
    n = np.unique(np.geomspace(1, ok.size, min(points, ok.size)).round().astype(int))
    hits = np.cumsum(ok)[n - 1]
    bands = np.array([wilson_interval(int(k), int(m), confidence) for k, m in zip(hits, n)])
    return n, hits / n, bands[:, 0], bands[:, 1]


def campaign_figure(ds, stats: dict, name: str, *, fig=None):
    """Histograms of a campaign's range and height at T_b and the convergence of P(success)."""
    from tailglide.plots.campaign_summary import campaign_summary_figure

    n, p, lo, hi = convergence(ds["mission_success"].values, stats["confidence"])
    return campaign_summary_figure(ds["range_at_crossing_m"].values, ds["height_at_crossing_m"].values,
                                   ds["mission_success"].values, n, p, lo, hi,
                                   chord_length_m=float(ds.attrs["chord_length_m"]), confidence=stats["confidence"],
                                   title=f"{name}: {ds.sizes['sample']:,} Monte Carlo flights", fig=fig)

"""A one-page report of a run (A4 portrait) for the desktop application: a heading, the scenario
and the verdict as text, and a figure of the run below them (drawn by a figure function into a
sub-figure)."""

from __future__ import annotations

from tailglide.plots.flight import _figure

A4_IN = (8.27, 11.69)


def report_figure(heading: str, blocks: list[tuple[str, list[str]]], draw, *args, fig=None, **kwargs):
    """``blocks``: (heading, lines) printed in two columns at the top; ``draw(*args, fig=subfigure,
    **kwargs)`` fills the lower part (e.g. :func:`tailglide.plots.trajectory_figure`)."""
    fig = fig if fig is not None else _figure(figsize=A4_IN)
    fig.clear()
    top, bottom = fig.subfigures(2, 1, height_ratios=[0.62, 1.35])
    top.suptitle(heading, fontsize=13, fontweight="bold")
    columns = [blocks[: (len(blocks) + 1) // 2], blocks[(len(blocks) + 1) // 2:]]
    for col, column in enumerate(columns):
        y = 0.9
        for heading, lines in column:
            top.text(0.04 + 0.5 * col, y, heading, fontsize=9, fontweight="bold", va="top")
            y -= 0.07
            for line in lines:
                top.text(0.05 + 0.5 * col, y, line, fontsize=7.5, va="top", family="monospace")
                y -= 0.056
            y -= 0.02
    draw(*args, fig=bottom, **kwargs)
    return fig

"""Curves that can be told apart without colour: each labelled line of a figure's panels gets its
own line style and marker (the same for the same label in every panel), for the GUI's overlays of
several flights (a sweep's six postures, runs compared)."""

from __future__ import annotations

import itertools

LINESTYLES = ("-", "--", "-.", ":")
MARKERS = ("o", "s", "^", "v", "D", "x", "P", "*", "h", "<", ">", "p")
#: Markers per curve (spread along it, offset between curves so they do not sit on each other).
MARKS_PER_LINE = 8


def distinguish_lines(fig) -> int:
    """Give every labelled curve of ``fig`` a distinct (line style, marker) pair, the same pair for the
    same label in every panel; the number of distinct labels."""
    styles = {}
    pairs = itertools.cycle([(LINESTYLES[i % len(LINESTYLES)], MARKERS[i % len(MARKERS)]) for i in range(len(MARKERS))])
    for ax in fig.axes:
        lines = [ln for ln in ax.get_lines() if not str(ln.get_label()).startswith("_")]
        for line in lines:
            label = str(line.get_label())
            if label not in styles:
                styles[label] = (len(styles), next(pairs))
            index, (linestyle, marker) = styles[label]
            n = len(line.get_xdata())
            step = max(n // MARKS_PER_LINE, 1)
            line.set_linestyle(linestyle)
            line.set_marker(marker)
            line.set_markersize(4)
            line.set_markevery((index * step // max(len(styles), 1) % step, step))
        if ax.get_legend() is not None:
            ax.legend(fontsize=8)
    return len(styles)

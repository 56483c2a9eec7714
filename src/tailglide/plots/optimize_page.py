"""One figure of an optimisation for the desktop application's page: the range over the (L1, L2)
plane (:func:`tailglide.plots.optimize.range_map_figure`, with the shapes before and after marked),
and the two designs compared: altitude against range, and their sections drawn over each other."""

from __future__ import annotations

from tailglide.plots.flight import _figure
from tailglide.plots.optimize import range_map_figure


def optimisation_figure(map_ds, before, after, tail_before, tail_after, *, labels=("before", "after"), fig=None):
    """``map_ds``: the range map (``range_map.nc`` of :func:`tailglide.studies.optimize.run_optimization`);
    ``before``, ``after``: the two flights (Datasets of :func:`tailglide.simulate`, ``after`` None
    without a feasible optimum); ``tail_before``, ``tail_after``: their :class:`~tailglide.geometry.tail.DuctedTail`."""
    fig = fig if fig is not None else _figure(figsize=(13, 5.5), layout="constrained")
    fig.clear()
    left, right = fig.subfigures(1, 2, width_ratios=[1.15, 1.0])
    points = {f"{labels[0]}: L1 = {tail_before.gap_chords:.3g} c, L2 = {tail_before.stagger_chords:.3g} c":
              (tail_before.gap_chords, tail_before.stagger_chords)}
    if tail_after is not None:
        points[f"{labels[1]}: L1 = {tail_after.gap_chords:.3g} c, L2 = {tail_after.stagger_chords:.3g} c"] = \
            (tail_after.gap_chords, tail_after.stagger_chords)
    range_map_figure(map_ds, points, fig=left)
    path, shapes = right.subplots(2, 1, height_ratios=[1.4, 1.0])
    for ds, label, style in ((before, labels[0], "--"), (after, labels[1], "-")):
        if ds is None:
            continue
        a = ds.attrs
        path.plot(ds["x"].values, ds["h"].values, style, lw=1.8,
                  label=f"{label}: range {a['range_at_crossing_m']:.1f} m, height {a['height_at_crossing_m']:.1f} m "
                        f"at T_b, {'met' if a['mission_success'] else 'NOT met'}")
    path.set_xlabel("range x [m]")
    path.set_ylabel("altitude h [m]")
    path.set_title("flights before and after (cf. paper Fig. 9)", fontsize=10)
    path.grid(True, alpha=0.3)
    path.legend(fontsize=8)
    for tail, label, style in ((tail_before, labels[0], "--"), (tail_after, labels[1], "-")):
        if tail is None:
            continue
        c = tail.chord_m
        for i, xy in enumerate(tail.element_coordinates_m()):
            (line,) = shapes.plot(xy[:, 0] / c, xy[:, 1] / c, style, lw=1.4,
                                  color="C0" if label == labels[0] else "C1", label=label if i == 0 else None)
    shapes.set_aspect("equal")
    shapes.set_xlabel("x / c (aft)")
    shapes.set_ylabel("z / c")
    shapes.set_title("sections before and after", fontsize=10)
    shapes.legend(fontsize=8)
    shapes.grid(True, alpha=0.3)
    return fig

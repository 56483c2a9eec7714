"""Comparing runs in the desktop application (a list of the session's flights, their overlay and a
table of what differs) and the trajectory views (altitude against range over the defended zone,
α, CL, q against time, chosen variables)."""

import numpy as np
import pytest

import tailglide
from test_gui import _answers, _private_cache, _private_settings, _run, _type, window  # noqa: F401


@pytest.fixture
def gui(window):  # noqa: F811 (the fixture of test_gui)
    return window


def test_runs_are_kept_overlaid_and_their_differences_tabled(qtbot, gui):
    _run(qtbot, gui)
    _type(qtbot, gui, "deployment.speed_m_s", "70")
    _run(qtbot, gui)
    panel = gui.view.compare
    assert panel.list.count() == 2 and [label for label, _ in panel.checked()] == ["#1", "#2"]
    ax = panel.overlay.figure.axes[0]
    assert len([ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]) == 2
    table = panel.table
    first = [table.item(i, 0).text() for i in range(table.rowCount())]
    assert first[0] == "deployment.speed_m_s" and "range at T_b [m]" in first
    assert [table.item(0, j).text() for j in (1, 2)] == ["60.0", "70.0"]
    row = first.index("range at T_b [m]")
    expected = [tailglide.simulate(tailglide.Scenario(name="paper_baseline").replace(deployment={"speed_m_s": v}))
                for v in (60.0, 70.0)]
    assert [table.item(row, j).text() for j in (1, 2)] == [f"{d.attrs['range_at_crossing_m']:.1f}" for d in expected]
    assert table.item(row, 1).font().bold()  # the verdicts differ
    panel.set_checked(["#1"])
    ax = panel.overlay.figure.axes[0]
    assert len([ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]) == 1
    assert "#2" not in panel.rows_text().splitlines()[0]


def test_views_of_a_flight(qtbot, gui):
    _run(qtbot, gui)
    views = gui.view.views
    gui.plots.setCurrentWidget(views)
    ds = gui.result.flight
    ax = views.canvas.figure.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(label.startswith("defended zone (R = 707 m)") for label in labels)
    assert any(label.startswith("UAV path at H2 = 500 m") for label in labels)
    tail = [ln for ln in ax.get_lines() if ln.get_label().startswith("V1 =")][0]
    np.testing.assert_array_equal(tail.get_xdata(), ds["x"].values)
    views.view.setCurrentIndex(1)
    axes = views.canvas.figure.axes
    assert [a.get_ylabel() for a in axes] == ["angle of attack α [deg]", "CL", "pitch rate q [deg/s]"]
    np.testing.assert_allclose(axes[0].get_lines()[0].get_ydata(), np.degrees(ds["alpha"].values))
    views.view.setCurrentIndex(2)
    views.x.setCurrentIndex(views.x.findData("x"))
    from PySide6.QtCore import Qt

    for i in range(views.ys.count()):
        item = views.ys.item(i)
        on = item.data(Qt.ItemDataRole.UserRole) == "airspeed"
        item.setCheckState(Qt.CheckState.Checked if on else Qt.CheckState.Unchecked)
    axes = views.canvas.figure.axes
    assert len(axes) == 1 and axes[0].get_xlabel() == "range x [m]" and axes[0].get_ylabel() == "airspeed V [m/s]"

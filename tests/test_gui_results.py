"""How the desktop application shows results: the first-run compile hint, worded table headers,
"constraints met" while α was clamped, every study of a sweep, the posture study's speed stated,
curves told apart. Each test failed before its fix."""

import pytest

from tailglide.gui import runs
from tailglide.gui.results import GOOD, VerdictPanel
from test_gui import _answers, _private_cache, _private_settings, _run, window  # noqa: F401

CAUTION = "#b9770e"  # the amber of a verdict to read with care


@pytest.fixture
def gui(window):  # noqa: F811 (the fixture of test_gui)
    return window


def test_first_flight_says_the_kernels_compile_once():
    """The first flight sat on "preparing the flight" at 0 % for up to a minute without a word."""
    import tailglide

    texts = []
    runs.single_flight(tailglide.Scenario(name="t"), lambda done, total, text: texts.append(text), lambda: False)
    assert "compiles the kernels once, ~1 min" in texts[0]


def _flight_values(**over):
    values = dict(crossing_time_s=7.1, range_at_crossing_m=726.8, chord_length_m=707.0, height_at_crossing_m=300.0,
                  min_airspeed_m_s=20.0, above_ground=True, inside_chord=True, below_release=True,
                  mission_success=True, table_alpha_range_deg=(-20.0, 30.0), alpha_max_deg=12.0)
    return {**values, **over}


def test_constraints_met_is_not_green_while_alpha_was_clamped(qtbot):
    panel = VerdictPanel()
    qtbot.addWidget(panel)
    panel.show_flight(_flight_values(), 500.0, "flight")
    assert panel.values["success"].text() == "yes" and GOOD in panel.values["success"].styleSheet()
    panel.show_flight(_flight_values(alpha_max_deg=48.0), 500.0, "flight")
    assert GOOD not in panel.values["success"].styleSheet() and CAUTION in panel.values["success"].styleSheet()
    assert "clamped" in panel.values["success"].text()
    assert "48.0 deg" in panel.note.text() and "-20 to 30 deg" in panel.note.text()
    assert any(label.text() == "minimum airspeed:" for label in panel.findChildren(type(panel.heading)))


def test_sweep_shows_all_studies_in_words(qtbot, gui):
    """A sweep of all studies showed only its first; the table's headers were the file's raw names
    (range_at_T_b, min_vx beside a different "minimum speed")."""
    gui.run_panel.study.setCurrentText("all")
    gui.run_panel.postures.setText("0,8")
    gui.run_panel.speeds.setText("60,80")
    _run(qtbot, gui, mode=1)
    study = gui.verdict.study
    assert study.isVisibleTo(gui) and [study.itemText(i) for i in range(study.count())] == \
        ["posture", "speed4", "speed8"]
    table = gui.table.table
    headers = [table.horizontalHeaderItem(j).text() for j in range(table.columnCount())]
    assert table.rowCount() == 6 and headers[0] == "study"
    assert "range at T_b [m]" in headers and "minimum horizontal speed [m/s]" in headers
    assert not any("range_at" in h or "min_vx" in h or h == "turned_back" for h in headers)
    assert {table.item(i, 0).text() for i in range(6)} == {"posture", "speed4", "speed8"}
    study.setCurrentText("speed8")
    assert "speed8" in gui.trajectory.figure.texts[0].get_text() or "speed8" in gui.trajectory.figure.get_suptitle()
    assert "posture 8 deg" in gui.verdict.heading.text()


def test_posture_study_speed_is_stated(qtbot, gui):
    """The posture study flies at 60 m/s while the form said 80 without saying so."""
    gui.form.editor("deployment.speed_m_s").set_value(80.0)
    gui.form.validate()
    note = gui.run_panel.sweep_note.text()
    assert "posture study flies at 60 m/s" in note and "not the form's 80 m/s" in note


def test_six_curves_can_be_told_apart(qtbot, gui):
    gui.run_panel.study.setCurrentText("posture")
    gui.run_panel.postures.setText("-8,-4,0,4,8,12")
    _run(qtbot, gui, mode=1)
    ax = gui.trajectory.figure.axes[0]
    lines = [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]
    assert len(lines) == 6
    assert len({(ln.get_linestyle(), ln.get_marker()) for ln in lines}) == 6
    assert len(gui.trajectory.figure.legends[0].get_texts()) == 6

"""The desktop application (tailglide gui), driven offscreen with pytest-qt: forms validated as
the command line validates, runs in a worker thread giving the command line's numbers, cancel,
table and surrogate errors, files."""

import os
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")  # before any Qt import

import numpy as np  # noqa: E402
import pytest  # noqa: E402

pytest.importorskip("PySide6.QtWidgets", reason="the desktop application needs PySide6 (pip install 'tailglide[gui]')")
pytest.importorskip("pytestqt", reason="GUI tests need pytest-qt")

from PySide6.QtCore import Qt  # noqa: E402
from typer.testing import CliRunner  # noqa: E402

import tailglide  # noqa: E402
from tailglide.aero.loader import load_table  # noqa: E402
from tailglide.cli import app as cli_app  # noqa: E402
from tailglide.config import load_scenario, scenario_from_dict  # noqa: E402
from tailglide.config.lists import number_list  # noqa: E402
from tailglide.errors import ScenarioError, TableError  # noqa: E402
from tailglide.gui.window import MainWindow  # noqa: E402
from tailglide.io import load_netcdf  # noqa: E402
from tailglide.studies import sweep  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
VARIABLES = ("x", "h", "u", "w", "q", "theta", "vx", "vz", "airspeed", "CL", "CD", "Cm")
TIMEOUT_MS = 180_000  # an upper bound: a cold Numba cache compiles the kernels during the first run
#: matplotlib's Qt backend asks Qt for an attribute that PySide6 >= 6.7 marks deprecated.
pytestmark = pytest.mark.filterwarnings("ignore:Enum value .*AA_UseHighDpiPixmaps.*:DeprecationWarning")


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("TAILGLIDE_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))


@pytest.fixture(autouse=True)
def _private_settings(tmp_path_factory):
    """The window's remembered layout and recent files in a folder of this test, not the user's."""
    from PySide6.QtCore import QSettings

    QSettings.setPath(QSettings.Format.IniFormat, QSettings.Scope.UserScope, str(tmp_path_factory.mktemp("settings")))


@pytest.fixture(autouse=True)
def _answers(monkeypatch):
    """The answers to "save your changes?" (a modal question would block the test): Discard,
    unless a test pushes others; each question asked is recorded."""
    from PySide6.QtWidgets import QMessageBox

    asked, answers = [], []

    def question(parent, title, text, *args, **kwargs):
        asked.append(text)
        return answers.pop(0) if answers else QMessageBox.StandardButton.Discard

    monkeypatch.setattr(QMessageBox, "question", question)
    return asked, answers


@pytest.fixture
def window(qtbot):
    w = MainWindow()
    qtbot.addWidget(w)
    w.show()
    yield w
    if w.running():
        w.cancel()
        w.thread.wait()
    w.previewer.wait()


def _type(qtbot, window, key, text):
    """Replace a number field's text by typing, as a user does."""
    spin = window.form.editor(key).spin
    spin.setFocus()
    spin.selectAll()
    qtbot.keyClicks(spin, text)
    qtbot.waitUntil(lambda: not window.form.pending(), timeout=5000)  # validated once the typing pauses


def _run(qtbot, window, mode=0):
    window.run_panel.mode.setCurrentIndex(mode)
    assert window.run()
    qtbot.waitUntil(lambda: not window.running() and window.thread.isFinished(), timeout=TIMEOUT_MS)
    qtbot.waitUntil(lambda: window.run_panel.run_button.isEnabled(), timeout=5000)


def _export(qtbot, window, path=None):
    """Export (in the worker) and wait for it: the paths written."""
    assert window.export_results(path)
    qtbot.waitUntil(lambda: not window.exporting(), timeout=TIMEOUT_MS)
    return window.exported


def _same_flight(a, b):
    for name in VARIABLES:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    for key in ("range_at_crossing_m", "height_at_crossing_m", "mission_success", "dt_s", "cg_x_m"):
        assert a.attrs[key] == b.attrs[key], key


def test_fill_form_and_run_gives_the_simulate_numbers(qtbot, window):
    """Typed values reach the scenario; the flight equals tailglide.simulate of that scenario."""
    _type(qtbot, window, "deployment.speed_m_s", "70")
    _type(qtbot, window, "deployment.posture_deg", "4")
    window.form.editor("mass.iy_kg_m2").given.setChecked(True)
    _type(qtbot, window, "mass.iy_kg_m2", "0.025")
    expected = tailglide.Scenario(name="paper_baseline").replace(deployment={"speed_m_s": 70.0, "posture_deg": 4.0},
                                                                  mass={"iy_kg_m2": 0.025})
    assert window.form.scenario == expected.model_copy(update={"base_dir": "."})
    _run(qtbot, window)
    assert window.result is not None and window.result.kind == "flight"
    _same_flight(window.result.flight, tailglide.simulate(expected))
    shown = window.verdict.values["range"].text()
    assert shown.startswith(f"{window.result.flight.attrs['range_at_crossing_m']:.1f} m")
    assert window.verdict.values["success"].text() in ("yes", "NO")
    assert window.trajectory.has_plot and len(window.trajectory.figure.axes) == 6


def test_window_run_equals_command_line_run(qtbot, window, tmp_path):
    """The same scenario file flown from the window and by ``tailglide simulate`` gives identical numbers."""
    path = EXAMPLES / "paper_baseline.toml"
    assert window.open_scenario(path)
    assert window.form.scenario == load_scenario(path)
    _run(qtbot, window)
    result = CliRunner().invoke(cli_app, ["simulate", str(path), "--out", str(tmp_path), "--no-plot"])
    assert result.exit_code == 0, result.output
    _same_flight(window.result.flight, load_netcdf(tmp_path / "trajectory.nc"))


def test_bad_value_is_marked_with_the_command_line_message(qtbot, window):
    """L1 = 0.05 chords: the sections overlap; the field, its page and the status say so, with
    the message scenario_from_dict gives a file, and Run is disabled."""
    _type(qtbot, window, "shape.l1_c", "0.05")
    data = tailglide.Scenario(name="paper_baseline").model_dump()
    data["shape"]["l1_c"] = 0.05
    with pytest.raises(ScenarioError) as exc:
        scenario_from_dict(data, source="scenario")
    assert "the sections overlap" in str(exc.value)
    assert window.form.scenario is None
    assert window.form.errors == str(exc.value).splitlines()
    assert window.form.status.text() == str(exc.value)
    editor = window.form.editor("shape.l1_c")
    assert editor.property("invalid") and str(exc.value) in editor.toolTip()
    assert not window.run_panel.run_button.isEnabled()
    _type(qtbot, window, "shape.l1_c", "1")
    assert window.form.scenario is not None and not editor.property("invalid")
    assert window.run_panel.run_button.isEnabled()


def test_bound_violation_names_the_key(qtbot, window):
    _type(qtbot, window, "mission.zone_radius_m", "0")  # an exclusive bound: the spin box admits 0
    assert window.form.errors == ["scenario: mission.zone_radius_m = 0.0: input should be greater than 0; "
                                  "allowed: 0 < zone_radius_m <= 100000 m"]
    assert window.form.editor("mission.zone_radius_m").property("invalid")
    _type(qtbot, window, "mission.zone_radius_m", "707")
    _type(qtbot, window, "mission.uav_altitude_m", "800")
    assert any("[mission] uav_altitude_m = 800" in line for line in window.form.errors)
    assert window.form.editor("mission.zone_radius_m").property("invalid")


def test_spin_box_ranges_come_from_the_field_constraints(window):
    spin = window.form.editor("shape.chord_m").spin
    assert (spin.minimum(), spin.maximum()) == (0.01, 5.0)
    assert spin.suffix() == " m"
    assert window.form.editor("deployment.posture_deg").spin.suffix() == " deg"
    assert window.form.editor("mass.iy_kg_m2").spin.suffix() == " kg m²"


def _use_table(qtbot, window, path, cmq=None):
    window.form.editor("aero.source").set_value("table")
    window.form.editor("aero.table").set_value(str(path))
    if cmq is not None:
        window.form.editor("aero.cmq_per_rad").given.setChecked(True)
        window.form.editor("aero.cmq_per_rad").set_value(cmq)
    qtbot.waitUntil(lambda: not window.checking(), timeout=TIMEOUT_MS)


def test_malformed_table_shows_the_loader_message(qtbot, window, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("alpha_deg,CL,CD,Cm\n0,0.0,0.02,0\n4,0.3,oops,0\n8,0.6,0.03,0\n")
    with pytest.raises(TableError) as exc:
        load_table(bad, cmq_per_rad=-2.0)
    _use_table(qtbot, window, bad, cmq=-2.0)
    assert "line 3, column 'CD': 'oops' is not a number" in str(exc.value)
    assert window.form.aero_status.text() == str(exc.value)
    assert str(exc.value) in window.form.editor("aero.table").toolTip()
    assert not window.aero.has_plot
    assert not window.run() and window.result is None  # refused with the same message, in a message box
    assert window.message_box is not None and window.message_box.text() == str(exc.value)
    window.message_box.close()


def test_table_file_is_plotted_and_flown(qtbot, window):
    table = EXAMPLES / "tables" / "baseline_example.csv"
    _use_table(qtbot, window, table)
    assert window.aero.has_plot and len(window.aero.figure.axes) == 3  # CL, CD, Cm against alpha
    assert "the table has no Cm_q" in window.form.aero_status.text()  # the CSV has no Cm_q: the run would fail
    window.form.editor("aero.cmq_per_rad").given.setChecked(True)
    window.form.editor("aero.cmq_per_rad").set_value(-3.0)
    window.form.validate()
    qtbot.waitUntil(lambda: not window.checking(), timeout=TIMEOUT_MS)
    assert window.form.aero_status.text().startswith(f"read {table}")
    _run(qtbot, window)
    _same_flight(window.result.flight, tailglide.simulate(window.form.scenario))


def test_sections_without_a_page_survive_open_and_save(window, tmp_path):
    """[optimize] has no page in the window: a scenario opened and saved keeps it unchanged."""
    path = tmp_path / "opt.toml"
    path.write_text('[optimize]\nmethod = "de"\ngrid_parts = 7\nsurrogate_shapes = 20\n')
    assert window.open_scenario(path)
    saved = tmp_path / "saved.toml"
    assert window.save_scenario(saved)
    assert load_scenario(saved).optimize == load_scenario(path).optimize


def test_sweep_run_matches_run_study(qtbot, window):
    window.run_panel.study.setCurrentText("posture")
    window.run_panel.postures.setText("0,8")
    _run(qtbot, window, mode=1)
    ds = window.result.studies["posture"]
    expected = sweep.run_study(tailglide.Scenario(name="paper_baseline"), sweep.paper_studies([0.0, 8.0])["posture"])
    np.testing.assert_array_equal(ds["range_at_crossing_m"].values, expected["range_at_crossing_m"].values)
    assert window.table.table.rowCount() == 2 and window.verdict.case.count() == 2


def test_bad_sweep_list_is_refused(qtbot, window):
    window.run_panel.mode.setCurrentIndex(1)
    window.run_panel.postures.setText("0,abc")
    assert not window.run()
    with pytest.raises(ScenarioError) as exc:  # the same check as tailglide sweep --postures
        number_list("0,abc", "postures", "posture_deg", "deg")
    assert window.message_box.text() == str(exc.value)


def test_montecarlo_run_matches_run_campaign(qtbot, window):
    montecarlo = pytest.importorskip("tailglide.studies.montecarlo")
    window.run_panel.samples.setValue(40)
    _run(qtbot, window, mode=2)
    assert window.result.kind == "montecarlo"
    expected = montecarlo.run_campaign(tailglide.Scenario(name="paper_baseline"), 40, scheduler="inprocess")
    np.testing.assert_array_equal(window.result.campaign["range_at_crossing_m"].values,
                                  expected["range_at_crossing_m"].values)
    p = window.result.statistics["probabilities"]["mission_success"]["probability"]
    assert window.verdict.values["probability"].text().startswith(f"{p:.4f}")
    assert window.footprint.has_plot and window.dispersion.has_plot  # tailglide.plots' campaign figures
    assert window.table.table.rowCount() >= 3


def test_cancel_stops_a_long_run(qtbot, window):
    """A campaign of a million flights (or, without the Monte Carlo module, a long sweep) is
    cancelled from the window: it stops with a message and leaves no result."""
    if window.run_panel.mode.model().item(2).isEnabled():
        window.run_panel.samples.setValue(1_000_000)
        mode = 2
    else:
        window.run_panel.postures.setText(",".join(str(p) for p in range(-40, 41)))
        mode = 1
    window.run_panel.mode.setCurrentIndex(mode)
    assert window.run()
    assert window.run_panel.cancel_button.isEnabled() and not window.run_panel.run_button.isEnabled()
    if mode == 2:  # wait for the first chunk: the campaign is flying
        qtbot.waitUntil(lambda: window.run_panel.progress.value() > 0, timeout=TIMEOUT_MS)
    qtbot.mouseClick(window.run_panel.cancel_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: window.thread.isFinished(), timeout=TIMEOUT_MS)
    qtbot.waitUntil(lambda: window.run_panel.run_button.isEnabled(), timeout=5000)
    assert window.result is None
    assert "cancelled" in window.run_panel.status.text()


def test_scenario_toml_round_trip(qtbot, window, tmp_path):
    """Save then load gives an equal Scenario (optional keys set, a table path, a quoted name)."""
    (tmp_path / "polar.csv").write_text((EXAMPLES / "tables" / "baseline_example.csv").read_text())
    window.form.name.set_value('tail "B" – test')
    window.form.editor("mass.cg_x_m").given.setChecked(True)
    window.form.editor("mass.cg_x_m").set_value(-0.0123456789012345)
    window.form.editor("solver.dt_s").given.setChecked(True)
    window.form.editor("solver.dt_s").set_value(0.004)
    window.form.editor("deviations.cl.distribution").set_value("uniform")
    window.form.editor("deviations.seed").set_value(2**62 + 7)
    _use_table(qtbot, window, tmp_path / "polar.csv", cmq=-2.5)
    scenario = window.form.scenario
    assert scenario is not None
    path = tmp_path / "saved.toml"
    assert window.save_scenario(path)
    loaded = load_scenario(path)
    assert loaded == scenario.model_copy(update={"base_dir": str(tmp_path), "aero": loaded.aero})
    assert loaded.aero.table == "polar.csv" and loaded.table_path() == tmp_path / "polar.csv"
    assert loaded.model_dump() == {**scenario.model_dump(),
                                   "aero": {**scenario.aero.model_dump(), "table": "polar.csv"}}
    assert window.form.scenario == loaded and window.windowTitle().endswith("saved.toml")


def test_exports(qtbot, window, tmp_path):
    _run(qtbot, window)
    nc, csv = _export(qtbot, window, tmp_path / "t.nc"), _export(qtbot, window, tmp_path / "t.csv")
    _same_flight(load_netcdf(nc[0]), window.result.flight)
    assert csv[0].read_text().splitlines()[0].startswith("time [s],x [m],h [m]")
    window.plots.setCurrentWidget(window.trajectory)
    for suffix, magic in ((".png", b"\x89PNG"), (".pdf", b"%PDF")):
        out = window.export_figure(tmp_path / f"fig{suffix}")
        assert out.read_bytes().startswith(magic)


def test_open_bad_scenario_shows_message(window, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[shape]\nl1_c = 0.05\n")
    assert not window.open_scenario(bad)
    assert "the sections overlap" in window.message_box.text()


def test_cli_gui_command_refuses_a_bad_scenario(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[shape]\nl1_c = 0.05\n")
    result = CliRunner().invoke(cli_app, ["gui", str(bad)])
    assert result.exit_code == 2 and "the sections overlap" in result.output


def test_export_name_without_extension_follows_the_chosen_filter(qtbot, window, tmp_path, monkeypatch):
    """A name typed without an extension under "CSV (*.csv)" is written as CSV (it was NetCDF), and
    a figure under "PDF (*.pdf)" as PDF."""
    from PySide6.QtWidgets import QFileDialog

    _run(qtbot, window)
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: (str(tmp_path / "out"), "CSV (*.csv)"))
    written = _export(qtbot, window)
    assert written == [tmp_path / "out.csv"]
    assert written[0].read_text().splitlines()[0].startswith("time [s],x [m]")
    window.plots.setCurrentWidget(window.trajectory)
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: (str(tmp_path / "fig"), "PDF (*.pdf)"))
    assert window.export_figure().read_bytes().startswith(b"%PDF")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.pdf", "out.csv"]


def test_ctrl_e_exports_while_a_text_field_has_focus(qtbot, window, tmp_path, monkeypatch):
    """Ctrl+E is also a text field's "end of line" key under X11 (Qt's MoveToEndOfLine binding: the
    field accepts the ShortcutOverride, and the export never fired); the window's export wins.
    The offscreen platform of the tests has no such binding, so the field here is given it, as
    X11 gives it to every QLineEdit."""
    from PySide6.QtCore import QEvent, QObject, Qt
    from PySide6.QtGui import QKeySequence
    from PySide6.QtWidgets import QFileDialog

    class X11EndOfLine(QObject):
        def eventFilter(self, obj, event):  # noqa: N802 (Qt override)
            if event.type() == QEvent.Type.ShortcutOverride and \
                    QKeySequence(event.keyCombination()).matches(QKeySequence("Ctrl+E")) == \
                    QKeySequence.SequenceMatch.ExactMatch:
                event.accept()  # what QLineEdit does for a key it binds itself
                return True
            return False

    _run(qtbot, window)
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: (str(tmp_path / "t.nc"), "NetCDF (*.nc)"))
    field = window.run_panel.postures
    binding = X11EndOfLine(field)
    field.installEventFilter(binding)
    field.setFocus()
    qtbot.waitUntil(field.hasFocus, timeout=5000)
    qtbot.keyClick(field, Qt.Key.Key_E, Qt.KeyboardModifier.ControlModifier)
    qtbot.waitUntil(lambda: (tmp_path / "t.nc").exists(), timeout=10000)
    _same_flight(load_netcdf(tmp_path / "t.nc"), window.result.flight)


def test_edits_mark_the_title_and_saving_clears_the_mark(qtbot, window, tmp_path):
    assert not window.windowTitle().endswith("*")
    _type(qtbot, window, "deployment.speed_m_s", "70")
    assert window.windowTitle().endswith(" *")
    assert window.save_scenario(tmp_path / "s.toml")
    assert window.windowTitle().endswith("s.toml")
    _type(qtbot, window, "deployment.speed_m_s", "60")
    assert window.windowTitle().endswith(" *")


def test_quit_and_open_ask_before_discarding_edits(qtbot, window, tmp_path, _answers):
    """Ctrl+Q and File > Open discarded edits without a word; now they ask (Save / Discard /
    Cancel), and Cancel keeps the window and the edits."""
    from PySide6.QtWidgets import QMessageBox

    asked, answers = _answers
    other = tmp_path / "other.toml"
    other.write_text('name = "other"\n')
    assert window.open_scenario(EXAMPLES / "paper_baseline.toml") and asked == []  # nothing edited: not asked
    _type(qtbot, window, "deployment.speed_m_s", "70")
    answers.append(QMessageBox.StandardButton.Cancel)
    assert not window.open_scenario(other)
    assert window.form.scenario.deployment.speed_m_s == 70.0 and len(asked) == 1
    answers.append(QMessageBox.StandardButton.Cancel)
    assert not window.close() and window.isVisible() and len(asked) == 2
    answers.append(QMessageBox.StandardButton.Discard)
    assert window.open_scenario(other) and window.form.scenario.name == "other"
    assert not window.windowTitle().endswith("*") and len(asked) == 3


def test_units_beside_the_fields(window):
    """Units come from the config's one table of key suffixes; lengths in chords read "1 c" (they
    read "1 chords"), the process-noise intensity m/s/√s."""
    l1 = window.form.editor("shape.l1_c").spin
    l1.setValue(1.0)
    assert l1.suffix() == " c" and l1.text().endswith(" c")
    assert window.form.editor("deviations.process_noise.sigma_u_m_s_sqrt_s").spin.suffix() == " m/s/√s"
    assert window.form.editor("deployment.speed_m_s").spin.suffix() == " m/s"


def test_automatic_values_read_auto(window):
    """A key left to the model (time step, end time, I_y, cg x) reads "auto", not a greyed "0";
    ticking "set" offers the number shown before, unticking gives "auto" and no key again."""
    for key in ("solver.dt_s", "solver.t_end_s", "mass.iy_kg_m2", "mass.cg_x_m"):
        editor = window.form.editor(key)
        assert editor.value() is None and editor.spin.text().startswith("auto"), key
    dt = window.form.editor("solver.dt_s")
    dt.given.setChecked(True)
    dt.spin.setValue(0.004)
    assert dt.value() == 0.004 and "auto" not in dt.spin.text()
    dt.given.setChecked(False)
    assert dt.value() is None and dt.spin.text().startswith("auto")
    assert window.form.scenario.solver.dt_s is None
    dt.given.setChecked(True)
    assert dt.value() == 0.004

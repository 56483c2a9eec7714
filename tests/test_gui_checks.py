"""The desktop application's status and Run button follow every check a run makes (the aerodynamic
data, Cm_q, the step), the shape drawing shows an invalid shape, and editing stays off the heavy
work (validation debounced, export in the worker). Each test failed before its fix."""

import threading

import pytest

import tailglide
from tailglide.gui.window import MainWindow
from test_gui import EXAMPLES, TIMEOUT_MS, _answers, _private_cache, _private_settings, _run, _same_flight, window  # noqa: F401

CSV = EXAMPLES / "tables" / "baseline_example.csv"


@pytest.fixture
def gui(window):  # noqa: F811 (the fixture of test_gui)
    return window


def settle(qtbot, w):
    """Wait until the form is validated and the background check of the scenario is done."""
    checking = getattr(w, "checking", w.previewer.busy)
    qtbot.waitUntil(lambda: not checking(), timeout=TIMEOUT_MS)


def use_table(qtbot, w, path):
    w.form.editor("aero.source").set_value("table")
    w.form.editor("aero.table").set_value(str(path))
    settle(qtbot, w)


def test_table_without_cmq_blocks_run_and_marks_cmq(qtbot, gui):
    """The example CSV has no Cm_q: the status said "scenario valid" and Run stayed enabled; now
    the status says what to do, at the Cm_q field and the table field, and Run is refused."""
    use_table(qtbot, gui, CSV)
    status = gui.form.status.text()
    assert "scenario valid" not in status
    assert "Cm_q" in status and "pass cmq_per_rad=" not in status  # the user's words, not the loader's
    assert gui.form.editor("aero.cmq_per_rad").error and gui.form.editor("aero.table").error
    assert not gui.run_panel.run_button.isEnabled()
    assert not gui.run() and gui.result is None
    assert "Cm_q" in gui.message_box.text()


def test_malformed_table_blocks_run(qtbot, gui, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("alpha_deg,CL,CD,Cm\n0,0.0,0.02,0\n4,0.3,oops,0\n8,0.6,0.03,0\n")
    gui.form.editor("aero.cmq_per_rad").given.setChecked(False)
    gui.form.editor("aero.source").set_value("table")
    gui.form.editor("aero.cmq_per_rad").given.setChecked(True)
    gui.form.editor("aero.cmq_per_rad").set_value(-2.0)
    use_table(qtbot, gui, bad)
    assert "line 3, column 'CD': 'oops' is not a number" in gui.form.status.text()
    assert "scenario valid" not in gui.form.status.text()
    assert gui.form.editor("aero.table").error
    assert not gui.run_panel.run_button.isEnabled()


def test_ticking_cmq_set_does_not_fly_zero(qtbot, gui):
    """Ticking Cm_q "set" flew Cm_q = 0 without a word; now the field asks for a number and the
    scenario is not valid until one is typed, and the typed number is flown."""
    use_table(qtbot, gui, CSV)
    cmq = gui.form.editor("aero.cmq_per_rad")
    cmq.given.setChecked(True)
    settle(qtbot, gui)
    assert gui.form.scenario is None and cmq.error
    assert not gui.run_panel.run_button.isEnabled()
    cmq.spin.setFocus()
    cmq.spin.selectAll()
    qtbot.keyClicks(cmq.spin, "-5")
    settle(qtbot, gui)
    assert gui.form.scenario is not None and gui.form.scenario.aero.cmq_per_rad == -5.0
    assert gui.run_panel.run_button.isEnabled() and not cmq.error
    _run(qtbot, gui)
    _same_flight(gui.result.flight, tailglide.simulate(gui.form.scenario))


def test_cmq_override_is_off_with_the_builtin_source(qtbot, gui):
    """The built-in model computes its own pitch damping: the Cm_q override is disabled there, and a
    value ticked for a table is not carried over when the source goes back to the built-in model."""
    cmq = gui.form.editor("aero.cmq_per_rad")
    assert not cmq.isEnabled()
    gui.form.editor("aero.source").set_value("table")
    assert cmq.isEnabled()
    cmq.given.setChecked(True)
    cmq.set_value(-5.0)
    gui.form.editor("aero.source").set_value("builtin")
    settle(qtbot, gui)
    assert not cmq.isEnabled() and gui.form.scenario.aero.cmq_per_rad is None


def test_step_refused_by_the_run_is_marked_before_running(qtbot, gui):
    """A given time step beyond RK4's limit is refused by the flight's set-up: the status shows it
    at the time-step field and Run is disabled (it was enabled and the run failed)."""
    dt = gui.form.editor("solver.dt_s")
    dt.given.setChecked(True)
    dt.set_value(0.5)
    settle(qtbot, gui)
    assert "RK4 is unstable" in gui.form.status.text()
    assert dt.error and not gui.run_panel.run_button.isEnabled()


def test_automatic_values_show_the_computed_number(qtbot, gui):
    """"auto" fields show the value the run will use once the check has computed it."""
    settle(qtbot, gui)
    text = gui.form.editor("solver.dt_s").spin.text()
    assert text.startswith("auto (") and "s)" in text
    assert gui.form.status.text() == "scenario valid"  # not "checking ..." once the check is done


def test_overlapping_shape_is_drawn_with_the_overlap(qtbot, gui):
    """L1 = 0.05 c: the drawing kept the last valid shape; now it draws this one, the overlap marked."""
    gui.form.editor("shape.l1_c").set_value(0.05)
    settle(qtbot, gui)
    axes = gui.shape.figure.axes
    assert axes and "L1 = 0.05 c" in axes[0].get_title()
    assert any("overlap" in (t.get_text() or "") for t in axes[0].texts) or \
        any("overlap" in str(h.get_label()) for h in axes[0].collections + axes[0].patches)


def test_form_errors_are_not_prefixed_with_the_file(qtbot, gui):
    """An error typed in the form was prefixed with the opened file's path."""
    assert gui.open_scenario(EXAMPLES / "paper_baseline.toml")
    gui.form.editor("shape.l1_c").set_value(0.05)
    settle(qtbot, gui)
    assert "the sections overlap" in gui.form.status.text()
    assert str(EXAMPLES) not in gui.form.status.text()


def test_burst_of_keystrokes_validates_once(qtbot, gui, monkeypatch):
    """Every keystroke validated the whole scenario and redrew the shape; a burst is validated once."""
    from tailglide.gui import forms

    calls = []
    real = forms.scenario_from_dict
    monkeypatch.setattr(forms, "scenario_from_dict", lambda *a, **k: (calls.append(1), real(*a, **k))[1])
    settle(qtbot, gui)
    calls.clear()
    spin = gui.form.editor("deployment.speed_m_s").spin
    spin.setFocus()
    spin.selectAll()
    qtbot.keyClicks(spin, "72.5")
    settle(qtbot, gui)
    assert len(calls) == 1
    assert gui.form.scenario.deployment.speed_m_s == 72.5


def test_export_runs_in_the_worker(qtbot, gui, tmp_path, monkeypatch):
    from tailglide.gui import export

    _run(qtbot, gui)
    threads = []
    real = export.export_results
    monkeypatch.setattr(export, "export_results", lambda *a: (threads.append(threading.get_ident()), real(*a))[1])
    gui.export_results(tmp_path / "t.nc")
    exporting = getattr(gui, "exporting", lambda: False)
    qtbot.waitUntil(lambda: (tmp_path / "t.nc").exists() and not exporting(), timeout=TIMEOUT_MS)
    assert threads and threads[0] != threading.get_ident()


def test_form_not_squeezed_in_a_small_window(qtbot):
    """At 1024 x 700 the form was squeezed to 200 px and stayed so after the window grew."""
    w = MainWindow()
    qtbot.addWidget(w)
    w.resize(1024, 700)
    w.show()
    qtbot.waitExposed(w)
    left = w.centralWidget().widget(0)
    assert left.width() >= 380
    w.resize(1600, 1000)
    qtbot.wait(50)
    assert left.width() >= 420
    w.previewer.wait()


@pytest.mark.parametrize("key", ["solver.dt_s"])
def test_keys_of_step_message(gui, key):
    """Messages of the flight set-up name dotted keys; those fields are the ones marked."""
    from tailglide.gui.checks import keys_named

    assert keys_named("solver.dt_s = 0.5 s: RK4 is unstable; allowed: dt_s < 0.01 s", gui.form.editors()) == [key]


def test_a_file_giving_cmq_with_the_builtin_model_keeps_it(qtbot, gui, tmp_path):
    """Parity with the command line: a scenario file that gives Cm_q with the built-in model flies
    it there, so the window shows it ticked (and it can be unticked)."""
    path = tmp_path / "cmq.toml"
    path.write_text("[aero]\nsource = \"builtin\"\ncmq_per_rad = -5.0\n")
    assert gui.open_scenario(path)
    cmq = gui.form.editor("aero.cmq_per_rad")
    assert cmq.isEnabled() and cmq.given.isChecked() and gui.form.scenario.aero.cmq_per_rad == -5.0
    cmq.given.setChecked(False)
    settle(qtbot, gui)
    assert not cmq.isEnabled() and gui.form.scenario.aero.cmq_per_rad is None

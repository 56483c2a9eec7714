"""File handling of the desktop application: New (the defaults), recent files, undo and redo of
the form's changes, and the window's layout remembered between sessions (QSettings, here in a
folder of the test)."""

import pytest

import tailglide
from tailglide.gui.window import MainWindow
from test_gui import EXAMPLES, _answers, _private_cache, _private_settings, _type, window  # noqa: F401


@pytest.fixture
def gui(window):  # noqa: F811 (the fixture of test_gui)
    return window


def test_new_gives_the_defaults_after_asking(qtbot, gui, _answers):  # noqa: F811
    from PySide6.QtWidgets import QMessageBox

    asked, answers = _answers
    assert gui.open_scenario(EXAMPLES / "paper_optimization.toml")
    _type(qtbot, gui, "deployment.speed_m_s", "70")
    answers.append(QMessageBox.StandardButton.Cancel)
    assert not gui.new_scenario() and gui.form.scenario.deployment.speed_m_s == 70.0 and len(asked) == 1
    answers.append(QMessageBox.StandardButton.Discard)
    assert gui.new_scenario()
    assert gui.form.scenario == tailglide.Scenario(name="paper_baseline").model_copy(update={"base_dir": "."})
    assert gui.path is None and "unsaved scenario" in gui.windowTitle()


def test_recent_files_are_listed_newest_first(qtbot, gui, tmp_path):
    first, second = EXAMPLES / "paper_baseline.toml", tmp_path / "saved.toml"
    assert gui.open_scenario(first)
    assert gui.save_scenario(second)
    assert gui.recent_files()[:2] == [str(second.resolve()), str(first.resolve())]
    actions = gui.recent_menu.actions()
    assert str(second.resolve()) in actions[0].text()
    actions[1].trigger()
    assert gui.path == first.resolve() or gui.path == first
    assert gui.recent_files()[0] == str(first.resolve())


def test_undo_and_redo_the_form(qtbot, gui):
    _type(qtbot, gui, "deployment.speed_m_s", "70")
    _type(qtbot, gui, "deployment.posture_deg", "4")
    assert gui.form.undo() and gui.form.scenario.deployment.posture_deg == 8.0
    assert gui.form.scenario.deployment.speed_m_s == 70.0
    assert gui.form.undo() and gui.form.scenario.deployment.speed_m_s == 60.0
    assert not gui.form.undo()
    assert gui.form.redo() and gui.form.scenario.deployment.speed_m_s == 70.0


def test_ctrl_z_undoes_while_a_field_has_focus(qtbot, gui):
    from PySide6.QtCore import Qt

    spin = gui.form.editor("deployment.speed_m_s").spin
    _type(qtbot, gui, "deployment.speed_m_s", "70")
    spin.setFocus()
    qtbot.waitUntil(spin.hasFocus, timeout=5000)
    qtbot.keyClick(spin, Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier)
    qtbot.waitUntil(lambda: gui.form.scenario.deployment.speed_m_s == 60.0, timeout=5000)


def test_layout_is_remembered(qtbot):
    w = MainWindow()
    qtbot.addWidget(w)
    w.show()
    w.resize(1200, 800)
    w.form.tabs.setCurrentIndex(2)
    w.plots.setCurrentWidget(w.view.compare)
    w.splitter.setSizes([520, 680])
    qtbot.wait(20)
    sizes = w.splitter.sizes()
    assert w.close()
    again = MainWindow()
    qtbot.addWidget(again)
    again.show()
    qtbot.wait(20)
    assert (again.width(), again.height()) == (1200, 800)
    assert again.form.tabs.currentIndex() == 2 and again.plots.currentWidget() is again.view.compare
    assert again.splitter.sizes() == sizes

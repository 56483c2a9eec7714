"""Studies from the desktop application: any field swept (range and height at T_b against it) and
the [optimize] section as a page, run in the worker with its progress, cancellable, with its
before/after figures; both through the studies' public functions, giving their numbers."""

import numpy as np
import pytest

import tailglide
from tailglide.gui.runpanel import MODES
from test_gui import TIMEOUT_MS, _answers, _export, _private_cache, _private_settings, _run, window  # noqa: F401

PARAMETER, OPTIMISE = MODES.index("Parameter sweep"), MODES.index("Shape optimisation")


@pytest.fixture
def gui(window):  # noqa: F811 (the fixture of test_gui)
    return window


def test_parameter_sweep_of_any_field(qtbot, gui, tmp_path):
    panel = gui.run_panel
    panel.parameter.setCurrentIndex(panel.parameter.findData("shape.l1_c"))
    panel.start.setValue(0.05)
    panel.stop.setValue(1.0)
    panel.count.setValue(3)  # 0.05 (the sections overlap), 0.525, 1.0
    _run(qtbot, gui, mode=PARAMETER)
    p = gui.result.parameter
    assert p["values"] == [0.05, 0.525, 1.0]
    assert p["flights"][0] is None and "the sections overlap" in p["errors"][0]
    base = tailglide.Scenario(name="paper_baseline")
    for value, ds in zip(p["values"][1:], p["flights"][1:]):
        expected = tailglide.simulate(base.replace(shape={"l1_c": value}))
        assert ds.attrs["range_at_crossing_m"] == expected.attrs["range_at_crossing_m"]
    assert len(gui.view.study.figure.axes) == 2 and gui.view.study.figure.axes[1].get_xlabel() == "shape.l1_c"
    table = gui.table.table
    assert table.rowCount() == 3 and table.item(0, 3).text() == "refused"
    written = _export(qtbot, gui, tmp_path / "p.csv")
    assert written[0].read_text().splitlines()[0].startswith("value")


def _small_optimisation(gui, out):
    gui.run_panel.optimize_out.setText(str(out))  # tailglide optimize --out
    form = gui.form
    form.editor("optimize.method").set_value("grid")
    form.editor("optimize.grid_parts").set_value(2)
    form.editor("optimize.surrogate_shapes").set_value(0)
    form.validate()
    return form.scenario


def test_optimisation_page_runs_the_optimize_section(qtbot, gui, tmp_path):
    from tailglide.studies.optimize import run_optimization

    scenario = _small_optimisation(gui, tmp_path / "opt")
    assert scenario.optimize.method == "grid" and scenario.optimize.grid_parts == 2
    reports = []
    gui.run_panel.mode.setCurrentIndex(OPTIMISE)
    assert gui.run()
    gui.thread.progressed.connect(lambda done, total, text: reports.append(text))
    qtbot.waitUntil(lambda: not gui.running() and gui.thread.isFinished(), timeout=TIMEOUT_MS)
    qtbot.waitUntil(lambda: gui.run_panel.run_button.isEnabled(), timeout=5000)
    o = gui.result.optimization
    expected = run_optimization(scenario, scheduler="inprocess", verbose=False)
    np.testing.assert_array_equal(o["summary"]["best"]["x"], expected["best"]["x"])
    assert o["summary"]["best"]["range_m"] == expected["best"]["range_m"]
    assert o["after"].attrs["range_at_crossing_m"] == pytest.approx(expected["best"]["range_m"], rel=1e-9)
    assert any("grid search" in text for text in reports)
    assert len(gui.view.study.figure.axes) >= 3  # the range map (and its colour bar), the flights, the sections
    designs = [gui.table.table.item(i, 0).text() for i in range(gui.table.table.rowCount())]
    assert designs[:2] == ["before", "after"]
    assert {"optimization.json", "optimum.toml", "range_map.nc"} <= {p.name for p in (tmp_path / "opt").iterdir()}
    assert not gui.run()  # the folder holds an optimisation now: refused unless resumed, as tailglide optimize does
    assert "already holds an optimisation" in gui.message_box.text()
    written = _export(qtbot, gui, tmp_path / "copy")
    assert sorted(p.name for p in written) == ["optimization.json", "optimum.toml", "range_map.nc"]


def test_optimisation_can_be_cancelled(qtbot, gui, tmp_path):
    _small_optimisation(gui, tmp_path / "opt")
    gui.run_panel.mode.setCurrentIndex(OPTIMISE)
    assert gui.run()
    gui.cancel()
    qtbot.waitUntil(lambda: gui.thread.isFinished(), timeout=TIMEOUT_MS)
    qtbot.waitUntil(lambda: gui.run_panel.run_button.isEnabled(), timeout=5000)
    assert gui.result is None and "cancelled" in gui.run_panel.status.text()

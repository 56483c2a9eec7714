"""The desktop application with a Kriging surrogate as the aerodynamic source: its table for the
form's shape plotted with its report and flown as the command line flies it; malformed files and
shapes outside its bounds marked at their fields; its path saved relative to the scenario."""

import numpy as np
import pytest

import tailglide
from tailglide.config import load_scenario
from test_gui import (  # noqa: F401
    EXAMPLES,
    TIMEOUT_MS,
    _answers,
    _private_cache,
    _private_settings,
    _run,
    _same_flight,
    _type,
    _use_table,
    window,
)


@pytest.fixture
def gui(window):  # noqa: F811 (the fixture of test_gui)
    return window


@pytest.fixture(scope="module")
def surrogate_file(tmp_path_factory):
    """A small real surrogate (8 shapes x 6 conditions of the built-in model, one COBYLA start)."""
    from tailglide.surrogate import doe
    from tailglide.surrogate.kriging import KrigingSurrogate

    bounds = doe.DesignBounds(l1_c=(0.8, 1.2), l2_c=(-0.2, 0.2), alpha_deg=(-6, 12), speed_m_s=(40, 80),
                              altitude_m=(0, 600))
    samples = doe.evaluate(doe.latin_hypercube(bounds, 8, flow_points=6, seed=0))
    path = tmp_path_factory.mktemp("surrogate") / "s.nc"
    KrigingSurrogate.fit(samples, n_start=1, cv_folds=0, verbose=False).save(path)
    return path


def _use_surrogate(qtbot, gui, path):
    gui.form.editor("aero.source").set_value("surrogate")
    gui.form.editor("aero.surrogate").set_value(str(path))
    qtbot.waitUntil(lambda: not gui.checking(), timeout=TIMEOUT_MS)


def test_surrogate_file_is_plotted_and_flown(qtbot, gui, surrogate_file):
    """The surrogate's table of the form's shape is plotted with its report; the flight equals
    tailglide.simulate of the scenario (the command line's resolve_aero builds the same table)."""
    from tailglide.surrogate.kriging import load_surrogate

    combo = gui.form.editor("aero.source").combo
    assert [combo.itemText(i) for i in range(combo.count())] == ["builtin", "table", "surrogate"]
    _use_surrogate(qtbot, gui, surrogate_file)
    assert gui.form.editor("aero.surrogate").isEnabled() and not gui.form.editor("aero.table").isEnabled()
    assert not gui.form.editor("aero.span_model").isEnabled()
    scenario = gui.form.scenario
    assert scenario is not None and scenario.aero.source == "surrogate" and scenario.surrogate_path() == surrogate_file
    assert gui.aero.has_plot and len(gui.aero.figure.axes) == 3  # CL, CD, Cm against alpha
    model = load_surrogate(surrogate_file)
    expected = model.table(1.0, 0.0, chord_m=0.2, span_m=0.2, airfoil="0012")
    np.testing.assert_array_equal(gui.aero_preview.table.cl, expected.cl)
    status = gui.form.aero_status.text()
    assert status.startswith(f"read {surrogate_file}") and model.report() in status
    assert "48 samples" in status and "bounds: L1 0.8 to 1.2 c, L2 -0.2 to 0.2 c" in status
    assert not gui.form.editor("aero.surrogate").error
    _run(qtbot, gui)
    _same_flight(gui.result.flight, tailglide.simulate(scenario))


@pytest.mark.parametrize("content", [b"\x89HDF\r\n garbage" + bytes(range(256)), "table"])
def test_malformed_surrogate_shows_the_loader_message(qtbot, gui, tmp_path, content):
    from tailglide.errors import AeroDataError
    from tailglide.surrogate.kriging import load_surrogate

    bad = tmp_path / "bad.nc"
    if content == "table":  # a CSV table given as the surrogate
        bad.write_text((EXAMPLES / "tables" / "baseline_example.csv").read_text())
    else:
        bad.write_bytes(content)
    with pytest.raises(AeroDataError) as exc:
        load_surrogate(bad)
    _use_surrogate(qtbot, gui, bad)
    assert gui.form.aero_status.text() == str(exc.value)
    assert gui.form.editor("aero.surrogate").error == str(exc.value)
    assert not gui.aero.has_plot and gui.aero_preview is None
    if content == "table":
        assert not gui.run()  # refused with the same message, in a message box
        assert gui.result is None and gui.message_box.text() == str(exc.value)
        gui.message_box.close()


def test_shape_outside_the_surrogate_bounds_is_marked(qtbot, gui, surrogate_file):
    _use_surrogate(qtbot, gui, surrogate_file)
    assert gui.aero.has_plot
    _type(qtbot, gui, "shape.l1_c", "1.5")
    qtbot.waitUntil(lambda: not gui.checking(), timeout=TIMEOUT_MS)
    message = ("l1_c = 1.5 is outside the surrogate's design bounds [0.8, 1.2]; "
               "allowed: values inside the bounds (no extrapolation)")
    assert gui.form.aero_status.text() == message
    assert gui.form.editor("aero.surrogate").error == message and gui.form.editor("shape.l1_c").error == message
    assert not gui.aero.has_plot
    _type(qtbot, gui, "shape.l1_c", "1.1")
    qtbot.waitUntil(lambda: not gui.checking(), timeout=TIMEOUT_MS)
    assert gui.aero.has_plot and gui.form.aero_status.text().startswith("read ")
    assert not gui.form.editor("aero.surrogate").error and not gui.form.editor("shape.l1_c").error


def test_surrogate_path_saved_relative_and_reopened(qtbot, gui, surrogate_file, tmp_path):
    """Switching from a table to the surrogate leaves the table out; the saved file names the
    surrogate relative to itself and opens as the same scenario."""
    (tmp_path / "models").mkdir()
    copy = tmp_path / "models" / "tail.nc"
    copy.write_bytes(surrogate_file.read_bytes())
    _use_table(qtbot, gui, EXAMPLES / "tables" / "baseline_example.csv", cmq=-3.0)
    _use_surrogate(qtbot, gui, copy)
    scenario = gui.form.scenario
    assert scenario is not None and scenario.aero.table is None and scenario.aero.cmq_per_rad == -3.0
    path = tmp_path / "saved.toml"
    assert gui.save_scenario(path)
    assert 'surrogate = "models/tail.nc"' in path.read_text()
    loaded = load_scenario(path)
    assert loaded.surrogate_path() == copy
    assert loaded.model_dump() == {**scenario.model_dump(),
                                   "aero": {**scenario.aero.model_dump(), "surrogate": "models/tail.nc"}}
    assert gui.open_scenario(path)
    assert gui.form.scenario == loaded and gui.form.editor("aero.surrogate").value() == "models/tail.nc"
    assert gui.form.editor("aero.surrogate").isEnabled()


def test_transition_is_previewed_and_only_enabled_for_the_builtin_model(qtbot, gui, surrogate_file):
    """[aero] transition = "turbulent": the plotted table is the turbulent one the flight uses
    (tailglide.aero.builtin_aero(..., transition="turbulent")); the choice is off for other sources."""
    from tailglide.aero.builtin import builtin_aero

    gui.form.editor("aero.transition").set_value("turbulent")
    qtbot.waitUntil(lambda: not gui.checking(), timeout=TIMEOUT_MS)
    assert gui.form.editor("aero.transition").isEnabled()
    expected = builtin_aero(gui.form.scenario.shape.tail(), span_model="3d", transition="turbulent").table
    np.testing.assert_array_equal(gui.aero_preview.table.cl, expected.cl)
    assert "turbulent transition" in gui.form.aero_status.text()
    _use_surrogate(qtbot, gui, surrogate_file)
    assert not gui.form.editor("aero.transition").isEnabled()

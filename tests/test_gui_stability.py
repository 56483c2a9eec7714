"""The Stability page of the desktop application: the report of the form's scenario computed in the
worker equals :func:`tailglide.studies.stability.stability_report` (and the command line's
``tailglide stability --json``), follows the form's edits with the old report marked stale,
adds the lateral derivatives when ticked, can be cancelled, renders any mode the report lists
(as a 6-DOF report will add the lateral modes), and exports JSON and CSV."""

import csv
import dataclasses
import json

import pytest
from typer.testing import CliRunner

import tailglide
from tailglide.cli import app as cli_app
from tailglide.flight.linear import Mode
from tailglide.gui.runs import Cancelled
from tailglide.studies.stability import StabilityReport, stability_report
from test_gui import TIMEOUT_MS, _answers, _private_cache, _private_settings, window  # noqa: F401

pytest.importorskip("pytestqt", reason="GUI tests need pytest-qt")

from PySide6.QtCore import Qt  # noqa: E402

from tailglide.gui.stability import StabilityPanel, report_job  # noqa: E402
from tailglide.gui.stability_rows import csv_text, find_modes, mode_rows  # noqa: E402


@pytest.fixture
def gui(window):  # noqa: F811 (the fixture of test_gui)
    return window


def shown_report(qtbot, w):
    """Show the Stability page and wait for its report of the form's scenario."""
    panel = w.view.stability
    w.plots.setCurrentWidget(panel)
    qtbot.waitUntil(lambda: not w.form.pending(), timeout=5000)
    qtbot.waitUntil(lambda: panel.report is not None and not panel.busy() and not panel.stale, timeout=TIMEOUT_MS)
    return panel


def column(table, header):
    j = next(j for j in range(table.columnCount()) if table.horizontalHeaderItem(j).text() == header)
    return [table.item(i, j).text() for i in range(table.rowCount())]


def test_report_of_the_form_equals_the_api_and_the_command_line(qtbot, gui, tmp_path):
    panel = shown_report(qtbot, gui)
    expected = stability_report(gui.form.scenario)
    assert panel.report.to_dict() == expected.to_dict()
    assert not gui.checking() and panel.thread is None  # computed in a worker thread, now finished
    trim = dict(zip(column(panel.trim_table, "quantity"), column(panel.trim_table, "value")))
    assert trim["trim speed"] == f"{expected.trim.speed_m_s:.2f}"
    assert trim["static margin"] == f"{expected.trim.static_margin_c:.4f}"
    assert trim["L/D"] == "0.000" and trim["statically stable"] == "yes"
    modes = column(panel.mode_table, "mode")
    assert modes == ["short period", "phugoid"]
    assert column(panel.mode_table, "natural frequency [rad/s]")[0] == \
        f"{expected.short_period.natural_frequency_rad_s:.4g}"
    assert column(panel.mode_table, "time to half [s]")[1] == f"{expected.phugoid.time_to_half_s:.4g}"
    assert not panel.lateral_table.isVisibleTo(panel)
    # the root locus holds each eigenvalue
    points = {(round(x, 9), round(y, 9)) for ax in panel.canvas.figure.axes[:1] for line in ax.lines
              if line.get_label() in modes for x, y in line.get_xydata()}
    roots = [*expected.short_period.eigenvalues, *expected.phugoid.eigenvalues]
    assert points == {(round(e.real, 9), round(e.imag, 9)) for e in roots}
    # the same JSON as the command line's for the same scenario
    path = tmp_path / "s.toml"
    assert gui.save_scenario(path)
    out = CliRunner().invoke(cli_app, ["stability", str(path), "--json"])
    assert out.exit_code == 0, out.output
    assert panel.export(tmp_path / "report.json")
    qtbot.waitUntil(lambda: not panel.exporting(), timeout=TIMEOUT_MS)
    assert json.loads((tmp_path / "report.json").read_text()) == json.loads(out.output)


def test_follows_the_form_and_marks_the_old_report_stale(qtbot, gui):
    panel = shown_report(qtbot, gui)
    before = panel.report
    gui.form.editor("mass.static_margin_c").set_value(-0.05)
    gui.form.validate()
    assert panel.stale and panel.heading.text().startswith("STALE")
    qtbot.waitUntil(lambda: not panel.busy() and not panel.stale, timeout=TIMEOUT_MS)
    assert panel.report is not before
    assert panel.report.to_dict() == stability_report(gui.form.scenario).to_dict()
    assert "no statically stable trim" in panel.heading.text() and not panel.heading.text().startswith("STALE")
    stable = column(panel.mode_table, "stable")
    assert stable[0] == "NO"  # the short period diverges behind the neutral point
    # an invalid form: the report shown is marked stale, with why
    gui.form.editor("deviations.seed").edit.setText("x")
    assert gui.form.validate() is None
    assert panel.stale and "not valid" in panel.heading.text()


def test_lateral_derivatives_when_ticked(qtbot, gui):
    panel = shown_report(qtbot, gui)
    panel.lateral.setChecked(True)
    assert panel.stale
    qtbot.waitUntil(lambda: not panel.busy() and not panel.stale, timeout=TIMEOUT_MS)
    lateral = stability_report(gui.form.scenario, lateral=True).lateral
    assert panel.report.lateral == lateral and panel.lateral_table.isVisibleTo(panel)
    shown = dict(zip(column(panel.lateral_table, "derivative"), column(panel.lateral_table, "value")))
    assert shown["Cn_beta"] == f"{lateral['Cn_beta']:+.4f}" and shown["Cl_p"] == f"{lateral['Cl_p']:+.4f}"
    assert set(shown) == {k for k, v in lateral.items() if isinstance(v, float)}


def test_cancel_during_the_lateral_derivatives(qtbot, gui):
    panel = gui.view.stability
    panel.lateral.setChecked(True)
    gui.plots.setCurrentWidget(panel)
    qtbot.waitUntil(lambda: panel.thread is not None and "lateral" in panel.progress.toolTip(), timeout=TIMEOUT_MS)
    qtbot.mouseClick(panel.cancel_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: not panel.busy(), timeout=TIMEOUT_MS)
    assert panel.report is None and "cancelled" in panel.heading.text()


def test_job_checks_cancel_before_each_part():
    asked = iter([False, True])
    with pytest.raises(Cancelled, match="before the lateral"):
        report_job(tailglide.Scenario(), True)(lambda *a: None, lambda: next(asked))
    with pytest.raises(Cancelled):
        report_job(tailglide.Scenario(), False)(lambda *a: None, lambda: True)


@dataclasses.dataclass(frozen=True)
class SixDofReport(StabilityReport):
    """A report as a 6-DOF one will be: the lateral modes listed beside the longitudinal ones."""

    lateral_modes: tuple = ()


def test_any_mode_the_report_lists_is_shown(qtbot, tmp_path):
    base = stability_report(tailglide.Scenario(name="six"))
    nan = float("nan")
    roll = Mode("roll subsidence", (-4.0 + 0j, -4.0 + 0j), False, 4.0, 1.0, float("inf"), 0.1733, nan)
    dutch = Mode("Dutch roll", (-0.3 + 2.5j, -0.3 - 2.5j), True, 2.518, 0.119, 2.513, 2.31, nan)
    spiral = Mode("spiral", (0.02 + 0j, -9.0 + 0j), False, nan, nan, float("inf"), nan, 34.66)
    report = SixDofReport(**{f.name: getattr(base, f.name) for f in dataclasses.fields(base)},
                          lateral_modes=(roll, dutch, spiral))
    panel = StabilityPanel()
    qtbot.addWidget(panel)
    panel.show()
    panel.report = report
    panel.show_report(report)
    names = column(panel.mode_table, "mode")
    assert names == ["short period", "phugoid", "roll subsidence", "Dutch roll", "spiral"]
    assert column(panel.mode_table, "stable") == ["yes", "yes", "yes", "yes", "NO"]
    assert column(panel.mode_table, "time to double [s]")[4] == "34.66"
    assert column(panel.mode_table, "eigenvalues [1/s]")[3] == "-0.3+2.5j, -0.3-2.5j"
    labels = {line.get_label() for ax in panel.canvas.figure.axes for line in ax.lines}
    assert {"roll subsidence", "Dutch roll", "spiral", "short period"} <= labels
    assert [m["name"] for m in find_modes(report.to_dict())] == names
    # exported as CSV: one number a line, each mode's eigenvalues included
    assert panel.export(tmp_path / "six.csv")
    qtbot.waitUntil(lambda: not panel.exporting(), timeout=TIMEOUT_MS)
    rows = list(csv.DictReader((tmp_path / "six.csv").open()))
    assert rows == list(csv.DictReader(csv_text(report.to_dict()).splitlines()))
    value = {(r["part"], r["name"], r["quantity"]): r["value"] for r in rows}
    assert float(value[("mode", "Dutch roll", "eigenvalue_1_imag")]) == 2.5
    assert float(value[("trim", "", "static_margin_c")]) == base.trim.static_margin_c
    assert value[("mode", "spiral", "time_to_half_s")] == ""  # NaN: empty, as JSON's null
    assert mode_rows(report.to_dict())[4]["kind"] == "real roots"


def test_ctrl_e_on_the_page_exports_the_report_and_its_figure(qtbot, gui, tmp_path):
    """On the Stability page, Export results writes the report (the suffix chooses CSV or JSON)
    and Export figure the eigenvalue figure (the page is not itself a canvas)."""
    panel = shown_report(qtbot, gui)
    assert gui.export_results(tmp_path / "report.csv")
    qtbot.waitUntil(lambda: not panel.exporting(), timeout=TIMEOUT_MS)
    assert (tmp_path / "report.csv").read_text() == csv_text(panel.report.to_dict())
    assert gui.export_figure(tmp_path / "modes.png") == tmp_path / "modes.png"
    assert (tmp_path / "modes.png").stat().st_size > 0

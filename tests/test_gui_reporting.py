"""Reporting from the desktop application: the verdict and tables copied to the clipboard,
exported figures stamped with the scenario, a one-page PDF report, and a campaign's histograms
with the convergence of P(success)."""

import numpy as np
import pytest

from tailglide.studies.statistics import wilson_interval
from test_gui import EXAMPLES, TIMEOUT_MS, _answers, _private_cache, _private_settings, _run, window  # noqa: F401


@pytest.fixture
def gui(window):  # noqa: F811 (the fixture of test_gui)
    return window


def test_copy_verdict_and_table(qtbot, gui):
    from PySide6.QtWidgets import QApplication

    gui.run_panel.study.setCurrentText("posture")
    gui.run_panel.postures.setText("0,8")
    _run(qtbot, gui, mode=1)
    text = gui.copy_results()
    assert QApplication.clipboard().text() == text
    lines = text.splitlines()
    rng = gui.result.studies["posture"]["range_at_crossing_m"].values[0]
    assert any(line.startswith("range at T_b: ") and f"{rng:.1f} m" in line for line in lines)
    header = next(line for line in lines if line.startswith("study\t"))
    assert "range at T_b [m]" in header.split("\t")
    assert sum(line.startswith("posture\t") for line in lines) == 2


def test_exported_figure_is_stamped_with_the_scenario(qtbot, gui, tmp_path, monkeypatch):
    import tailglide.io

    assert gui.open_scenario(EXAMPLES / "paper_baseline.toml")
    _run(qtbot, gui)
    seen = []
    real = tailglide.io.save_figure

    def save_figure(fig, path, **kw):
        seen.extend(t.get_text() for t in fig.texts)
        return real(fig, path, **kw)

    monkeypatch.setattr(tailglide.io, "save_figure", save_figure)
    gui.plots.setCurrentWidget(gui.trajectory)
    out = gui.export_figure(tmp_path / "f.png")
    assert out.read_bytes().startswith(b"\x89PNG")
    stamp = next(t for t in seen if t.startswith("tailglide "))
    assert "'paper_baseline'" in stamp and "paper_baseline.toml" in stamp
    assert not any(t.get_text().startswith("tailglide ") for t in gui.trajectory.figure.texts)  # only on the file


def test_one_page_pdf_report(qtbot, gui, tmp_path):
    _run(qtbot, gui)
    assert gui.export_report(tmp_path / "report.pdf")
    qtbot.waitUntil(lambda: not gui.exporting(), timeout=TIMEOUT_MS)
    assert gui.message_box is None, gui.message_box and gui.message_box.detailedText()
    data = (tmp_path / "report.pdf").read_bytes()
    assert data.startswith(b"%PDF") and data.count(b"/Type /Page") - data.count(b"/Type /Pages") == 1


def test_campaign_histograms_and_convergence(qtbot, gui):
    pytest.importorskip("tailglide.studies.montecarlo")
    gui.run_panel.samples.setValue(60)
    _run(qtbot, gui, mode=2)
    ds, stats = gui.result.campaign, gui.result.statistics
    axes = gui.view.histograms.figure.axes
    assert len(axes) == 3
    counts = sum(p.get_height() for p in axes[0].patches)
    assert counts == np.isfinite(ds["range_at_crossing_m"].values).sum()
    line = axes[2].get_lines()[0]
    n, p = line.get_xdata(), line.get_ydata()
    ok = ds["mission_success"].values.astype(bool)
    assert n[-1] == 60 and p[-1] == pytest.approx(stats["probabilities"]["mission_success"]["probability"])
    assert p[0] == float(ok[0])
    lo, hi = wilson_interval(int(ok.sum()), 60, stats["confidence"])
    assert f"[{lo:.4f}, {hi:.4f}]" in axes[2].get_title()

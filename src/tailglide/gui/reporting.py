"""Reporting from the window: the verdict and the table shown copied to the clipboard (tab-separated,
ready for a spreadsheet), the stamp written on exported figures (which scenario, which version,
when), and a one-page PDF report of the run (one A4 figure saved as PDF through
:func:`tailglide.io.save_figure`, in the worker)."""

from __future__ import annotations

import datetime as _dt
from pathlib import Path

from PySide6.QtWidgets import QApplication, QFileDialog, QMessageBox, QTableWidget

from tailglide.gui.results import ROWS


def table_text(table: QTableWidget) -> str:
    """A table widget as tab-separated lines, its header first."""
    columns = range(table.columnCount())
    header = [table.horizontalHeaderItem(j).text() if table.horizontalHeaderItem(j) else "" for j in columns]
    lines = ["\t".join(header)]
    for i in range(table.rowCount()):
        lines.append("\t".join(table.item(i, j).text() if table.item(i, j) else "" for j in columns))
    return "\n".join(lines)


class ReportMixin:
    """Clipboard, stamps and the PDF report of :class:`tailglide.gui.window.MainWindow`."""

    def stamp_text(self) -> str:
        """What an exported figure says about its origin."""
        from tailglide import __version__

        scenario = self.result.scenario if self.result is not None else self.form.scenario
        name = scenario.name if scenario is not None else "invalid scenario"
        where = str(self.path) if self.path else "unsaved scenario"
        when = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        return f"tailglide {__version__} · scenario {name!r} ({where}) · {when}"

    def verdict_lines(self) -> list[str]:
        v = self.verdict
        lines = [f"{ROWS[key]}: {label.text()}" for key, label in v.values.items() if label.text() != "—"]
        return [v.heading.text(), *lines, *([v.note.text()] if v.note.text() else [])]

    def copy_results(self) -> str:
        """The verdict and the table shown (the comparison's when the Compare tab is shown) to the
        clipboard; the text copied."""
        table = self.view.compare.table if self.plots.currentWidget() is self.view.compare else self.table.table
        text = "\n".join(self.verdict_lines())
        if table.rowCount():
            text += "\n\n" + table_text(table)
        QApplication.clipboard().setText(text)
        self.statusBar().showMessage("verdict and table copied")
        return text

    def report_blocks(self) -> list[tuple[str, list[str]]]:
        sc = self.result.scenario
        sh, dep, mis, mass = sc.shape, sc.deployment, sc.mission, sc.mass
        scenario = [f"file: {self.path.name if self.path else 'unsaved'}",
                    f"shape: NACA {sh.airfoil}, c = {sh.chord_m:g} m, b = {sh.span_m:g} m",
                    f"       L1 = {sh.l1_c:g} c, L2 = {sh.l2_c:g} c",
                    f"mass {mass.mass_kg:g} kg, aero: {sc.aero.source}",
                    f"release: {dep.altitude_m:g} m, {dep.speed_m_s:g} m/s, posture {dep.posture_deg:g} deg",
                    f"zone: R = {mis.zone_radius_m:g} m, UAV at {mis.uav_altitude_m:g} m, {mis.uav_speed_m_s:g} m/s"]
        return [("Scenario", scenario), ("Verdict", self.verdict_lines()[1:]),
                ("Run", [f"{self.result.kind}, {self.result.elapsed_s:.2f} s", *self.stamp_text().split(" · ")])]

    def export_report(self, path: str | Path | None = None) -> bool:
        """A one-page PDF of the run shown: scenario, verdict and its six trajectory panels."""
        from tailglide.gui.figures import overlay_figure
        from tailglide.plots.report import report_figure

        if self.result is None or self.result.kind not in ("flight", "montecarlo", "sweep", "parameter", "optimize"):
            self._message(QMessageBox.Icon.Information, "Nothing to report", "Run a flight first.")
            return False
        if path is None:
            path, _ = QFileDialog.getSaveFileName(self, "Report (one page, PDF)", "report.pdf", "PDF (*.pdf)")
            if not path:
                return False
            path = path if Path(path).suffix else path + ".pdf"
        flights, labels = self.view.views.flights, self.view.views.labels
        title = f"tailglide report: {self.result.scenario.name}"
        blocks = self.report_blocks()

        def job(progress, cancelled):
            from tailglide.io import save_figure

            fig = report_figure(title, blocks, overlay_figure, list(flights), list(labels))
            return [save_figure(fig, path)]  # one figure: one page of PDF, written atomically

        return self._write_in_worker(job, path)

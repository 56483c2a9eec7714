"""The "Stability" tab: :func:`tailglide.studies.stability.stability_report` of the form's
scenario (what ``tailglide stability [--lateral]`` prints), computed in a worker thread while the
tab is shown and following the form's edits (debounced; a report of an older form is marked
stale until the new one arrives). The trim point, every mode the report lists (eigenvalues,
frequency, damping, time to half or double) and, ticked, the lateral-directional derivatives;
the modes' eigenvalues in the complex plane; the report exported as JSON or CSV."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import Qt, QTimer, Signal
from PySide6.QtWidgets import (
    QAbstractItemView,
    QCheckBox,
    QFileDialog,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QProgressBar,
    QPushButton,
    QSplitter,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from tailglide.gui.canvas import PlotCanvas
from tailglide.gui.runs import Cancelled
from tailglide.gui.stability_rows import csv_text, eigenvalues, find_modes, lateral_rows, mode_rows, trim_rows
from tailglide.gui.worker import RunThread

#: Quiet time after the form's last validated change before the report is recomputed [ms].
DELAY_MS = 300
REPORT_FILTERS = "JSON (*.json);;CSV (*.csv)"
GOOD, BAD, STALE, DIM = "#1e8449", "#c0392b", "#b9770e", "#7f8c8d"


def report_job(scenario, lateral: bool):
    """``job(progress, cancelled)`` of the report: the longitudinal part, then (ticked) the report
    with the lateral derivatives, the vortex lattice's seconds; cancel is honoured before each."""
    def job(progress, cancelled):
        from tailglide.studies.stability import stability_report

        if cancelled():
            raise Cancelled("stability report cancelled")
        progress(0, 0, "trim and longitudinal modes…")
        report = stability_report(scenario, lateral=False)
        if lateral:
            if cancelled():
                raise Cancelled("stability report cancelled before the lateral derivatives")
            progress(0, 0, "lateral derivatives (vortex lattice)…")
            report = stability_report(scenario, lateral=True)
            if cancelled():  # asked while the lattice ran: its result is not shown
                raise Cancelled("stability report cancelled during the lateral derivatives")
        return scenario, lateral, report

    return job


def _table() -> QTableWidget:
    t = QTableWidget()
    t.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
    t.setAlternatingRowColors(True)
    t.verticalHeader().setVisible(False)
    t.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
    t.horizontalHeader().setStretchLastSection(True)
    return t


def fill(table: QTableWidget, rows: list[dict]) -> None:
    columns = list(rows[0]) if rows else []
    table.clear()
    table.setColumnCount(len(columns))
    table.setRowCount(len(rows))
    table.setHorizontalHeaderLabels(columns)
    for i, row in enumerate(rows):
        for j, col in enumerate(columns):
            item = QTableWidgetItem(str(row[col]))
            item.setTextAlignment((Qt.AlignmentFlag.AlignLeft if j == 0 else Qt.AlignmentFlag.AlignRight)
                                  | Qt.AlignmentFlag.AlignVCenter)
            table.setItem(i, j, item)


class StabilityPanel(QWidget):
    """``request(scenario)`` after each validation of the form (None: not valid). ``shown`` is
    emitted with the report each time one is displayed."""

    shown = Signal(object)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.report = None  # the StabilityReport shown
        self.report_scenario = None  # ... and the scenario it is of
        self.stale = False
        self.message = ""  # why no (new) report: a failure, or the form not valid
        self._wanted = None  # (scenario, lateral) the form asks for
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(DELAY_MS)
        self._timer.timeout.connect(self._start)
        self.thread: RunThread | None = None
        self.export_thread: RunThread | None = None
        self.exported: list[Path] = []
        self.lateral = QCheckBox("lateral derivatives (vortex lattice, a few seconds)")
        self.lateral.setToolTip("Add the duct's lateral-directional derivatives (tailglide stability --lateral)")
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setEnabled(False)
        self.json_button, self.csv_button = QPushButton("Export JSON…"), QPushButton("Export CSV…")
        self.progress = QProgressBar()  # busy while a report is computed; its tooltip says which step
        self.progress.setMaximumWidth(120)
        self.progress.setRange(0, 1)
        self.progress.setTextVisible(False)
        self.progress.setVisible(False)
        top = QHBoxLayout()
        for w in (self.lateral, self.progress, self.cancel_button, self.json_button, self.csv_button):
            top.addWidget(w)
        top.insertStretch(1, 1)
        self.heading = QLabel("The trim and stability report of the form's scenario appears here")
        self.heading.setWordWrap(True)
        self.heading.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        self.trim_table, self.mode_table, self.lateral_table = _table(), _table(), _table()
        tables = QWidget()
        box = QVBoxLayout(tables)
        box.setContentsMargins(0, 0, 0, 0)
        for title, table, stretch in (("trim point", self.trim_table, 3), ("linear modes", self.mode_table, 2),
                                      ("lateral-directional derivatives (body axes, about the cg; per rad, rates as "
                                       "p b/2V, r b/2V)", self.lateral_table, 2)):
            label = QLabel(title)
            label.setStyleSheet("font-weight: bold;")
            label.setWordWrap(True)
            box.addWidget(label)
            box.addWidget(table, stretch)
            table.setProperty("title_label", label)
        self.canvas = PlotCanvas("Eigenvalues of the modes appear here")
        split = QSplitter(Qt.Orientation.Horizontal)
        split.addWidget(tables)
        split.addWidget(self.canvas)
        split.setStretchFactor(0, 1)
        split.setStretchFactor(1, 1)
        split.setSizes([500, 500])  # the figure half the page (its two panels are squeezed otherwise)
        layout = QVBoxLayout(self)
        layout.addLayout(top)
        layout.addWidget(self.heading)
        layout.addWidget(split, 1)
        self.lateral.toggled.connect(lambda _on: self.request(self._wanted[0]) if self._wanted else None)
        self.cancel_button.clicked.connect(self.cancel)
        self.json_button.clicked.connect(lambda: self.export(kind="json"))
        self.csv_button.clicked.connect(lambda: self.export(kind="csv"))
        self._show_lateral_table(False)
        self._enable_exports()

    # -- following the form ---------------------------------------------------------------------
    def request(self, scenario) -> None:
        """The form's scenario changed (None: it is not valid now)."""
        if scenario is None:
            self.message = "the scenario is not valid: fix the marked fields"
            self._wanted = None  # the report shown is no longer the form's
            self._timer.stop()
            self._mark()
            return
        self.message = ""
        wanted = (scenario, self.lateral.isChecked())
        if wanted == self._wanted and (self._current() or self.busy()):
            self._mark()
            return
        self._wanted = wanted
        if self._current():
            self._mark()
            return
        if self.isVisible():
            self._timer.start()
        self._mark()

    def _current(self) -> bool:
        """The report shown is of what the form asks for."""
        return (self.report is not None and self._wanted is not None
                and (self.report_scenario, self.report.lateral is not None) == self._wanted)

    def busy(self) -> bool:
        """A report is waiting to start, running, or its result not yet shown."""
        return self._timer.isActive() or self.thread is not None

    def showEvent(self, event) -> None:  # noqa: N802 (Qt override)
        super().showEvent(event)
        if self._wanted is not None and not self._current() and not self.message:
            self._timer.start()

    def _start(self) -> None:
        if self._wanted is None or self._current():
            return
        if self.thread is not None:  # one at a time: the running one is asked to stop, the new one follows
            self.thread.request_cancel()
            self._timer.start()
            return
        scenario, lateral = self._wanted
        thread = RunThread(report_job(scenario, lateral), self)
        thread.succeeded.connect(self._succeeded)
        thread.failed.connect(self._failed)
        thread.cancelled.connect(lambda text: self._ended(text))
        thread.progressed.connect(lambda done, total, text: self.progress.setToolTip(text))
        thread.finished.connect(lambda: self._release(thread))
        self.thread = thread
        self.progress.setRange(0, 0)
        self.progress.setVisible(True)
        self.cancel_button.setEnabled(True)
        self._mark()
        thread.start()

    def _release(self, thread: RunThread) -> None:
        if self.thread is thread:
            self.thread = None
        thread.deleteLater()
        self.progress.setRange(0, 1)
        self.progress.setVisible(False)
        self.cancel_button.setEnabled(False)
        self._mark()

    def cancel(self) -> None:
        """Stop the report being computed (at its next check) and the one waiting."""
        self._timer.stop()
        if self.thread is not None:
            self.thread.request_cancel()

    def wait(self) -> None:
        self._timer.stop()
        for thread in (self.thread, self.export_thread):
            if thread is not None:
                thread.wait()

    # -- results --------------------------------------------------------------------------------
    def _succeeded(self, outcome) -> None:
        scenario, lateral, report = outcome
        self.report, self.report_scenario, self.message = report, scenario, ""
        self.show_report(report)
        self.shown.emit(report)

    def _failed(self, message: str, details: str) -> None:
        from tailglide.gui.checks import in_user_words

        self.message = f"no report for the form's scenario: {in_user_words(message)[0]}"
        self._mark()

    def _ended(self, text: str) -> None:
        if not self._timer.isActive():
            self.message = text
        self._mark()

    def show_report(self, report) -> None:
        from tailglide.plots.stability import root_locus_figure

        data = report.to_dict()
        fill(self.trim_table, trim_rows(data))
        fill(self.mode_table, mode_rows(data))
        fill(self.lateral_table, lateral_rows(data))
        self._show_lateral_table(report.lateral is not None)
        modes = [(m["name"], eigenvalues(m)) for m in find_modes(data)]
        self.canvas.plot(root_locus_figure, modes, title=f"{report.scenario_name}: linear modes at the trim")
        self._mark()
        self._enable_exports()

    def _show_lateral_table(self, visible: bool) -> None:
        self.lateral_table.setVisible(visible)
        self.lateral_table.property("title_label").setVisible(visible)

    def _mark(self) -> None:
        """The heading: what is shown, and whether it is stale (the form changed since)."""
        self.stale = self.report is not None and not self._current()
        r = self.report
        if r is None:
            text = self.message or ("computing the report…" if self.busy() else
                                    "The trim and stability report of the form's scenario appears here")
            colour = BAD if self.message else DIM
        else:
            text = f"{r.scenario_name}: {r.reason}"
            colour = GOOD if r.trim is not None and "stable steady glide" in r.reason else "black"
            if self.stale:
                why = self.message or ("recomputing…" if self.busy() else
                                       "recomputed when this page is shown" if not self.isVisible() else "waiting")
                text = f"STALE (the form has changed since; {why})\n{text}"
                colour = STALE
        self.heading.setText(text)
        self.heading.setStyleSheet(f"color: {colour};")
        for table in (self.trim_table, self.mode_table, self.lateral_table):
            table.setStyleSheet(f"color: {DIM};" if self.stale else "")

    # -- export ---------------------------------------------------------------------------------
    def _enable_exports(self) -> None:
        for button in (self.json_button, self.csv_button):
            button.setEnabled(self.report is not None and self.export_thread is None)

    def exporting(self) -> bool:
        return self.export_thread is not None

    def export(self, path: str | Path | None = None, *, kind: str | None = None) -> bool:
        """Write the report shown as JSON (``to_dict()``, as ``tailglide stability --json``) or CSV
        (:func:`~tailglide.gui.stability_rows.csv_text`), in the worker thread; the kind follows the
        suffix (a file dialog when ``path`` is None). False if nothing was started."""
        from tailglide.gui.exporting import with_filter_suffix

        if self.report is None or self.exporting():
            return False
        if path is None:
            default = f"{self.report.scenario_name.replace(' ', '_')}-stability.{kind or 'json'}"
            filters = REPORT_FILTERS if kind != "csv" else "CSV (*.csv);;JSON (*.json)"
            path, chosen = QFileDialog.getSaveFileName(self, "Export the stability report", default, filters)
            path = with_filter_suffix(path, chosen)
            if not path:
                return False
        path = Path(path)
        kind = "csv" if path.suffix.lower() == ".csv" else "json"
        path = path if path.suffix else path.with_suffix(".json")
        data = self.report.to_dict()

        def job(progress, cancelled):
            from tailglide.io import save_json, save_text

            return [save_text(path, csv_text(data)) if kind == "csv" else save_json(path, data, indent=2)]

        self.exported = []
        thread = RunThread(job, self)
        thread.succeeded.connect(lambda written: setattr(self, "exported", list(written)))
        thread.failed.connect(lambda message, details: self.heading.setText(f"export failed: {message}"))
        thread.finished.connect(lambda: self._export_done(thread))
        self.export_thread = thread
        self._enable_exports()
        thread.start()
        return True

    def _export_done(self, thread: RunThread) -> None:
        if self.export_thread is thread:
            self.export_thread = None
        thread.deleteLater()
        self._enable_exports()

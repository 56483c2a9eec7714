"""The main window: scenario forms on the left, run controls below them; figures, the mission
verdict and result tables on the right. Files: scenario TOML, results (NetCDF, CSV), figures."""

from __future__ import annotations

import re
from pathlib import Path

from PySide6.QtCore import QEvent, Qt
from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import QApplication, QMainWindow, QMessageBox, QSplitter, QVBoxLayout, QWidget

from tailglide.config import Scenario
from tailglide.errors import TailglideError
from tailglide.gui.exporting import ExportMixin
from tailglide.gui.filing import FilesMixin
from tailglide.gui.forms import ScenarioForm
from tailglide.gui.preview import AeroPreviewer
from tailglide.gui.reporting import ReportMixin
from tailglide.gui.runpanel import RunPanel
from tailglide.gui.runs import RunResult
from tailglide.gui.view import ResultsView
from tailglide.gui.worker import RunThread

#: Window shortcuts that win over a text field's own binding of the same keys (Ctrl+E moves a
#: QLineEdit's cursor to the end on Linux, so the export never fired while a field had focus).
WINDOW_SHORTCUTS = ("Ctrl+E", "Ctrl+Shift+E", "Ctrl+Z", "Ctrl+Shift+Z")
#: What each kind of result is called in the status.
KIND_WORDS = {"flight": "flight", "sweep": "sweep", "montecarlo": "Monte Carlo", "parameter": "parameter sweep",
              "optimize": "shape optimisation"}
#: Least width of the form's column [px]: the labels and spin boxes fit (it was squeezed to 200 px).
FORM_MIN_WIDTH = 400


class MainWindow(FilesMixin, ExportMixin, ReportMixin, QMainWindow):
    def __init__(self, parent=None):
        super().__init__(parent)
        self.path: Path | None = None
        self.result: RunResult | None = None
        self.aero_preview = None  # the AeroPreview shown (None after a failed one)
        self.thread: RunThread | None = None
        self.export_thread: RunThread | None = None
        self.exported: list[Path] = []  # what the last export wrote
        self.problem = ""  # why a run of the form's scenario would fail (the background check), "" if none
        self._shape_drawn = None  # the [shape] data drawn last
        self.message_box: QMessageBox | None = None
        self.form = ScenarioForm()
        self.run_panel = RunPanel()
        self.view = ResultsView()
        self.plots, self.verdict, self.table = self.view.tabs, self.view.verdict, self.view.table
        self.trajectory, self.shape, self.aero = self.view.trajectory, self.view.shape, self.view.aero
        self.dispersion, self.footprint = self.view.dispersion, self.view.footprint
        self.previewer = AeroPreviewer(self)
        self._build_layout()
        self._build_actions()
        self.form.validated.connect(self._validated)
        self.previewer.ready.connect(self._show_aero)
        self.previewer.failed.connect(self._aero_failed)
        self.run_panel.run_requested.connect(self.run)
        self.run_panel.cancel_requested.connect(self.cancel)
        self._validated(self.form.scenario)
        self._update_title()
        self.restore_layout()
        self._window_keys = [QKeySequence(s) for s in WINDOW_SHORTCUTS]
        QApplication.instance().installEventFilter(self)

    def eventFilter(self, obj, event) -> bool:  # noqa: N802 (Qt override)
        """Keep the window's own shortcuts (:data:`WINDOW_SHORTCUTS`) from being taken by a text
        field of this window: its ShortcutOverride is filtered out, so the shortcut fires."""
        if event.type() == QEvent.Type.ShortcutOverride and isinstance(obj, QWidget) and obj.window() is self:
            pressed = QKeySequence(event.keyCombination())
            if any(pressed.matches(k) == QKeySequence.SequenceMatch.ExactMatch for k in self._window_keys):
                event.ignore()
                return True
        return super().eventFilter(obj, event)

    # -- layout ----------------------------------------------------------------------------------
    def _build_layout(self) -> None:
        left = QWidget()
        box = QVBoxLayout(left)
        box.setContentsMargins(6, 6, 0, 6)
        box.addWidget(self.form, 1)
        box.addWidget(self.run_panel)
        left.setMinimumWidth(FORM_MIN_WIDTH)
        split = QSplitter(Qt.Orientation.Horizontal)
        split.addWidget(left)
        split.addWidget(self.view)
        split.setCollapsible(0, False)
        split.setStretchFactor(0, 1)  # a growing window widens the form too (it stayed squeezed)
        split.setStretchFactor(1, 3)
        split.setSizes([460, 980])
        self.splitter = split
        self.setCentralWidget(split)
        self.resize(1440, 900)
        self.statusBar().showMessage("ready")

    def _build_actions(self) -> None:
        def action(menu, text, slot, shortcut=None, tip=""):
            act = QAction(text, self)
            act.triggered.connect(lambda checked=False: slot())
            if shortcut:
                act.setShortcut(QKeySequence(shortcut))
            act.setStatusTip(tip)
            menu.addAction(act)
            return act

        files = self.menuBar().addMenu("&File")
        action(files, "&New scenario", self.new_scenario, QKeySequence.StandardKey.New, "The defaults (paper baseline)")
        action(files, "&Open scenario…", self.open_scenario, QKeySequence.StandardKey.Open, "Read a scenario TOML file")
        self.recent_menu = files.addMenu("Open &recent")
        self._fill_recent_menu()
        action(files, "&Save scenario", self.save_scenario, QKeySequence.StandardKey.Save)
        action(files, "Save scenario &as…", lambda: self.save_scenario(ask=True), QKeySequence.StandardKey.SaveAs)
        files.addSeparator()
        action(files, "Export &results…", self.export_results, "Ctrl+E",
               "NetCDF or CSV (as the command line writes them)")
        action(files, "Export &figure…", self.export_figure, "Ctrl+Shift+E",
               "The figure shown, as PNG or PDF, stamped with the scenario")
        action(files, "&Report (PDF)…", self.export_report, "Ctrl+P", "One page: scenario, verdict, trajectory")
        files.addSeparator()
        action(files, "&Quit", self.close, QKeySequence.StandardKey.Quit)
        edit = self.menuBar().addMenu("&Edit")
        action(edit, "&Undo", self.form.undo, "Ctrl+Z", "Undo the last change of the form")
        action(edit, "&Redo", self.form.redo, "Ctrl+Shift+Z", "Redo a change undone")
        edit.addSeparator()
        action(edit, "&Copy verdict and table", self.copy_results, "Ctrl+Shift+C",
               "The verdict and the table shown, tab-separated, to the clipboard")
        run = self.menuBar().addMenu("&Run")
        action(run, "&Run", self.run, "F5")
        action(run, "&Cancel", self.cancel, "Esc")

    # -- messages --------------------------------------------------------------------------------
    def _message(self, icon, title: str, text: str, details: str = "") -> QMessageBox:
        """A window-modal message that does not block the event loop."""
        box = QMessageBox(icon, title, text, QMessageBox.StandardButton.Ok, self)
        if details:
            box.setDetailedText(details)
        box.setWindowModality(Qt.WindowModality.WindowModal)
        box.open()
        self.message_box = box
        return box

    def _valid_scenario(self) -> Scenario | None:
        scenario = self.form.validate() if self.form.pending() else self.form.scenario
        if scenario is None:
            self._message(QMessageBox.Icon.Warning, "Scenario not valid",
                          "Fix the marked fields first:\n\n" + "\n".join(self.form.errors))
        return scenario

    def checking(self) -> bool:
        """The form's validation or the background check of the scenario is still to come."""
        return self.form.pending() or self.previewer.busy()

    def _update_title(self) -> None:
        name = self.path.name if self.path else "unsaved scenario"
        self.setWindowTitle(f"tailglide — {name}" + (" *" if self.form.is_modified() else ""))

    # -- previews and checks ----------------------------------------------------------------------
    def _validated(self, scenario: Scenario | None) -> None:
        self._update_title()  # the modified mark follows every edit
        self._draw_shape()
        self.view.stability.request(scenario)  # recomputed while its tab is shown
        self.run_panel.set_form_release(scenario)
        if scenario is None:
            self.form.set_checking(False)
        else:
            self.previewer.request(scenario)
            self.form.set_checking(self.previewer.busy())
        self._update_run_button()

    def _update_run_button(self) -> None:
        self.run_panel.run_button.setEnabled(self.form.scenario is not None and not self.problem
                                             and not self.running() and not self.run_panel.cancel_button.isEnabled())

    def _draw_shape(self) -> None:
        """The shape being edited, valid or not (an overlap is drawn and marked); drawn only when
        [shape] changed, and when the Shape tab is shown."""
        from tailglide.geometry.tail import DuctedTail
        from tailglide.plots.shape_check import shape_check_figure

        data = self.form.sections["shape"].data()
        if data == self._shape_drawn:
            return
        self._shape_drawn = data
        try:
            tail = DuctedTail(data["airfoil"], data["chord_m"], data["span_m"], data["l1_c"] * data["chord_m"],
                              data["l2_c"] * data["chord_m"])
            tail.section  # noqa: B018 (a bad NACA code raises here)
        except (ValueError, TypeError) as exc:
            self.shape.show_message(f"cannot draw this shape: {exc}", colour="#c0392b")
            return
        self.shape.plot(shape_check_figure, tail)

    def _show_aero(self, preview) -> None:
        from tailglide.plots import coefficient_figure

        self.aero_preview = preview
        self.aero.plot(coefficient_figure, preview.table, [preview.label], reynolds=preview.reynolds)
        self._set_problem(preview.problem, preview.problem_keys)
        self.form.set_automatic(preview.auto)
        bad = "color: #c0392b;" if preview.problem else "color: #b9770e;" if preview.warning else "color: #555;"
        self.form.aero_status.setStyleSheet(bad)
        self.form.aero_status.setText("\n".join(t for t in (preview.summary, preview.warning, preview.problem) if t))

    def _aero_failed(self, message: str, key: str) -> None:
        self.aero_preview = None
        self.aero.show_message(message, colour="#c0392b")
        keys = [key] if key else []
        if key == "aero.surrogate" and (named := re.match(r"(l1_c|l2_c|airfoil) = ", message)):
            keys.append(f"shape.{named[1]}")  # a surrogate's "l1_c = 1.5 is outside the design bounds ..."
        self._set_problem(message, keys)
        self.form.set_automatic({})
        self.form.aero_status.setStyleSheet("color: #c0392b;")
        self.form.aero_status.setText(message)

    def _set_problem(self, message: str, keys) -> None:
        """Show why a run would fail at the fields it concerns and in the status; Run follows."""
        from tailglide.gui.checks import keys_named

        self.problem = message
        keys = list(dict.fromkeys([*keys, *keys_named(message, self.form.editors())])) if message else []
        self.form.checking = self.previewer.waiting()
        self.form.set_external_errors({k: message for k in keys} if keys else ({"": message} if message else {}))
        self._update_run_button()

    # -- running ---------------------------------------------------------------------------------
    def running(self) -> bool:
        return self.thread is not None and self.thread.isRunning()

    def run(self) -> bool:
        """Start the chosen run of the form's scenario in a worker thread."""
        if self.running():
            return False
        scenario = self._valid_scenario()
        if scenario is None:
            return False
        if self.problem and not self.checking():
            self._message(QMessageBox.Icon.Warning, "Cannot run", self.problem)
            return False
        try:
            job = self.run_panel.job(scenario)
        except TailglideError as exc:
            self._message(QMessageBox.Icon.Warning, "Cannot run", str(exc))
            return False
        if self.thread is not None:
            self.thread.deleteLater()  # the previous run's, finished
        self.thread = RunThread(job, self)
        self.thread.progressed.connect(self.run_panel.report)
        self.thread.succeeded.connect(self._succeeded)
        self.thread.failed.connect(self._failed)
        self.thread.cancelled.connect(self._cancelled)
        self.thread.finished.connect(self._thread_finished)

        self.run_panel.set_running(True)
        self.run_panel.status.setText(f"{self.run_panel.mode.currentText()}: starting")
        self.statusBar().showMessage("running…")
        self.thread.start()
        return True

    def cancel(self) -> None:
        if self.running():
            self.thread.request_cancel()
            self.run_panel.status.setText("cancelling…")

    def _done(self, text: str, *, stopped: bool = False) -> None:
        self.run_panel.set_running(False)
        self._update_run_button()
        self.run_panel.status.setText(text)
        self.statusBar().showMessage(text)
        if stopped or self.run_panel.progress.maximum() == 0:  # a busy bar stops
            self.run_panel.progress.setRange(0, 1)
            self.run_panel.progress.setValue(0 if stopped else 1)

    def _thread_finished(self) -> None:
        if self.run_panel.cancel_button.isEnabled():  # ended without reporting (cannot happen for an Exception)
            self._done("run ended", stopped=True)
        self._update_run_button()  # the result may have arrived while the thread was still running

    def _failed(self, message: str, details: str) -> None:
        from tailglide.gui.checks import in_user_words

        self._done("run failed", stopped=True)
        message = in_user_words(message)[0]
        self._message(QMessageBox.Icon.Critical, "Run failed", message, details)

    def _cancelled(self, message: str) -> None:
        self._done(message, stopped=True)

    def _succeeded(self, result: RunResult) -> None:
        self.result = result
        self._done(f"{KIND_WORDS.get(result.kind, result.kind)} done in {result.elapsed_s:.2f} s")
        self.view.show_result(result)
        if result.kind == "flight":
            self.view.compare.add(result)  # kept to compare with the next runs

    def closeEvent(self, event) -> None:  # noqa: N802 (Qt override)
        if not self.may_discard_edits("quitting"):
            event.ignore()
            return
        if self.running():
            self.thread.request_cancel()
            self.thread.wait()
        if self.exporting():
            self.export_thread.wait()  # a file half-written is never left: let it finish
        self.previewer.wait()
        self.view.stability.wait()
        self.save_layout()
        QApplication.instance().removeEventFilter(self)
        super().closeEvent(event)

"""The run controls: what to run (single flight, deployment sweep, Monte Carlo) and its options,
Run and Cancel, the progress bar."""

from __future__ import annotations

import functools
import importlib.util

from PySide6.QtCore import Signal
from PySide6.QtGui import QStandardItemModel
from PySide6.QtWidgets import (
    QComboBox,
    QDoubleSpinBox,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QProgressBar,
    QPushButton,
    QSpinBox,
    QStackedWidget,
    QVBoxLayout,
    QWidget,
)

from tailglide.gui import runs

MODES = ("Single flight", "Deployment sweep", "Monte Carlo", "Parameter sweep", "Shape optimisation")
MONTECARLO_AVAILABLE = importlib.util.find_spec("tailglide.studies.montecarlo") is not None


class RunPanel(QGroupBox):
    """Emits ``run_requested`` / ``cancel_requested``; :meth:`job` builds the job for a scenario."""

    run_requested = Signal()
    cancel_requested = Signal()

    def __init__(self, parent=None):
        super().__init__("Run", parent)
        layout = QVBoxLayout(self)
        form = QFormLayout()
        self.mode = QComboBox()
        self.mode.addItems(MODES)
        form.addRow("Run", self.mode)
        layout.addLayout(form)
        self.options = QStackedWidget()
        self.options.addWidget(self._note("One deterministic flight, as  tailglide simulate  flies it."))
        self.options.addWidget(self._sweep_options())
        self.options.addWidget(self._montecarlo_options())
        self.options.addWidget(self._parameter_options())
        self.options.addWidget(self._optimize_options())
        layout.addWidget(self.options)
        self.mode.currentIndexChanged.connect(self.options.setCurrentIndex)
        if not MONTECARLO_AVAILABLE:
            item = self.mode.model().item(2) if isinstance(self.mode.model(), QStandardItemModel) else None
            if item is not None:
                item.setEnabled(False)
                item.setToolTip("needs tailglide.studies.montecarlo, which this installation does not have")
        buttons = QHBoxLayout()
        self.run_button = QPushButton("Run")
        self.run_button.setDefault(True)
        self.run_button.setToolTip("Run (F5)")
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setEnabled(False)
        self.cancel_button.setToolTip("Stop the run (between sweep studies, after a chunk of Monte Carlo flights)")
        buttons.addWidget(self.run_button, 1)
        buttons.addWidget(self.cancel_button)
        layout.addLayout(buttons)
        self.progress = QProgressBar()
        self.progress.setRange(0, 1)
        self.progress.setValue(0)
        self.progress.setTextVisible(True)
        layout.addWidget(self.progress)
        self.status = QLabel("ready")
        self.status.setWordWrap(True)
        layout.addWidget(self.status)
        self.run_button.clicked.connect(self.run_requested.emit)
        self.cancel_button.clicked.connect(self.cancel_requested.emit)

    @staticmethod
    def _note(text: str) -> QLabel:
        label = QLabel(text)
        label.setWordWrap(True)
        label.setStyleSheet("color: #555;")
        return label

    def _sweep_options(self) -> QWidget:
        from tailglide.studies.sweep import PAPER_POSTURES_DEG, PAPER_SPEEDS_M_S, STUDY_NAMES

        page = QWidget()
        form = QFormLayout(page)
        form.setContentsMargins(0, 0, 0, 0)
        self.study = QComboBox()
        self.study.addItems(["all", *STUDY_NAMES])
        self.study.setToolTip("posture: posture angles at 60 m/s (paper Fig. 6); speed4 / speed8: release speeds "
                              "at posture 4 / 8 deg (Figs. 7, 8)")
        self.postures = QLineEdit()
        self.postures.setPlaceholderText(",".join(f"{p:g}" for p in PAPER_POSTURES_DEG))
        self.postures.setToolTip("Posture angles of the posture study [deg], comma-separated (empty: the paper's)")
        self.speeds = QLineEdit()
        self.speeds.setPlaceholderText(",".join(f"{v:g}" for v in PAPER_SPEEDS_M_S))
        self.speeds.setToolTip("Release speeds of the speed studies [m/s], comma-separated (empty: the paper's)")
        form.addRow("study", self.study)
        form.addRow("postures [deg]", self.postures)
        form.addRow("speeds [m/s]", self.speeds)
        self.sweep_note = self._note("")
        form.addRow(self.sweep_note)
        self.set_form_release(None)
        return page

    def set_form_release(self, scenario) -> None:
        """Say which release each study flies, against the form's (the posture study flies at the
        paper's 60 m/s whatever the form says)."""
        from tailglide.studies.sweep import paper_studies

        studies = paper_studies()
        speed = studies["posture"].cases[0][0]
        postures = [studies[n].cases[0][1] for n in ("speed4", "speed8")]
        form = (f", not the form's {scenario.deployment.speed_m_s:g} m/s"
                if scenario is not None and scenario.deployment.speed_m_s != speed else "")
        self.sweep_note.setText(f"The posture study flies at {speed:g} m/s (paper Fig. 6){form}; the speed studies at "
                                f"posture {postures[0]:g} and {postures[1]:g} deg (Figs. 7, 8). The rest is the "
                                "form's scenario.")

    def _montecarlo_options(self) -> QWidget:
        page = QWidget()
        form = QFormLayout(page)
        form.setContentsMargins(0, 0, 0, 0)
        self.samples = QSpinBox()
        self.samples.setRange(1, 10_000_000)
        self.samples.setValue(1000)
        self.samples.setSingleStep(1000)
        self.samples.setGroupSeparatorShown(True)
        self.samples.setToolTip("Number of flights; each draws its deviations (Deviations tab) from (seed, index)")
        form.addRow("flights", self.samples)
        form.addRow(self._note(f"Flown in this process in chunks of {runs.MC_CHUNK_SIZE}; "
                               "the numbers do not depend on the chunking."))
        return page

    def _parameter_options(self) -> QWidget:
        from tailglide.gui.fields import field_specs
        from tailglide.gui.forms import form_pages

        page = QWidget()
        form = QFormLayout(page)
        form.setContentsMargins(0, 0, 0, 0)
        self.parameter = QComboBox()
        self.parameter.setToolTip("The scenario field to sweep (every other field as in the form)")

        def add(model, path):
            for spec in field_specs(model):
                if spec.kind == "model":
                    add(spec.model, f"{path}.{spec.name}")
                elif spec.kind == "float":
                    self.parameter.addItem(f"{path}.{spec.name} ({spec.label})", f"{path}.{spec.name}")

        for _title, sections in form_pages():
            for key, _group, model, _optional in sections:
                if key in ("shape", "mass", "deployment", "mission", "aero"):
                    add(model, key)
        self.parameter.setCurrentIndex(max(self.parameter.findData("shape.l1_c"), 0))
        self.start, self.stop = QDoubleSpinBox(), QDoubleSpinBox()
        for spin, value in ((self.start, 0.3), (self.stop, 1.2)):
            spin.setRange(-1e6, 1e6)
            spin.setDecimals(4)
            spin.setValue(value)
        self.count = QSpinBox()
        self.count.setRange(2, 200)
        self.count.setValue(10)
        form.addRow("field", self.parameter)
        form.addRow("from", self.start)
        form.addRow("to", self.stop)
        form.addRow("values", self.count)
        form.addRow(self._note("Range and height at T_b against the field (Table and Trajectory tabs); a value "
                               "the scenario refuses is listed with its message."))
        return page

    def _optimize_options(self) -> QWidget:
        from PySide6.QtWidgets import QCheckBox

        page = QWidget()
        form = QFormLayout(page)
        form.setContentsMargins(0, 0, 0, 0)
        self.optimize_out = QLineEdit()
        self.optimize_out.setPlaceholderText("default: NAME-optimization beside the scenario")
        self.optimize_out.setToolTip("Folder of the optimisation's files (tailglide optimize --out)")
        self.optimize_resume = QCheckBox("continue the optimisation in that folder (--resume)")
        form.addRow("files in", self.optimize_out)
        form.addRow(self.optimize_resume)
        form.addRow(self._note("The [optimize] section (Optimise page) in this process, as  tailglide optimize "
                               "--scheduler inprocess  runs it; then the shapes before and after are flown "
                               "(Studies tab)."))
        return page

    def optimize_dir(self, scenario):
        """The optimisation's folder: the one typed, else NAME-optimization beside the scenario."""
        from pathlib import Path

        text = self.optimize_out.text().strip()
        base = Path(scenario.base_dir)
        return (base / text if not Path(text).is_absolute() else Path(text)) if text else \
            base / f"{scenario.name.replace(' ', '_')}-optimization"

    def job(self, scenario):
        """``job(progress, cancelled)`` for the chosen mode (a bad list raises ScenarioError)."""
        mode = self.mode.currentIndex()
        if mode == 0:
            return functools.partial(runs.single_flight, scenario)
        if mode == 1:
            postures = (runs.number_list(self.postures.text(), "postures", "posture_deg", "deg")
                        if self.postures.text().strip() else None)
            speeds = (runs.number_list(self.speeds.text(), "speeds", "speed_m_s", "m/s")
                      if self.speeds.text().strip() else None)
            return functools.partial(runs.sweep, scenario, study=self.study.currentText(), postures_deg=postures,
                                     speeds_m_s=speeds)
        if mode == 2:
            return functools.partial(runs.monte_carlo, scenario, n_samples=self.samples.value())
        if mode == 3:
            import numpy as np

            values = np.linspace(self.start.value(), self.stop.value(), self.count.value())
            return functools.partial(runs.parameter_sweep, scenario, key=self.parameter.currentData(), values=values)
        out = self.optimize_dir(scenario)
        started = (out / "optimization.json").exists() or any(out.glob("evaluations_*.nc"))
        if started and not self.optimize_resume.isChecked():
            from tailglide.errors import ScenarioError

            raise ScenarioError(f"{out} already holds an optimisation; tick \"continue the optimisation in that "
                                "folder\" to resume it, or choose another folder")
        return functools.partial(runs.optimize, scenario, out_dir=out, resume=self.optimize_resume.isChecked())

    def set_running(self, running: bool) -> None:
        self.run_button.setEnabled(not running)
        self.cancel_button.setEnabled(running)
        self.mode.setEnabled(not running)
        self.options.setEnabled(not running)
        if running:
            self.progress.setRange(0, 0)  # busy until the first report

    def report(self, done: int, total: int, text: str) -> None:
        """``total`` 0: not known (a busy bar)."""
        self.progress.setRange(0, total if total > 0 else 0)
        self.progress.setValue(done)
        self.status.setText(text)

"""The right-hand side of the window: figure tabs (trajectory, shape, aerodynamics, dispersion,
footprint, table) over the mission verdict, and how each kind of result is shown in them."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QSplitter, QTabWidget

from tailglide.gui.canvas import PlotCanvas
from tailglide.gui.compare import ComparePanel
from tailglide.gui.results import ResultTable, VerdictPanel, in_words, statistics_rows
from tailglide.gui.runs import RunResult
from tailglide.gui.trajviews import ViewsPanel

#: Trajectories of a campaign drawn in the six panels (the first ones; all are in the file).
MC_TRAJECTORIES = 25


class ResultsView(QSplitter):
    def __init__(self, parent=None):
        super().__init__(Qt.Orientation.Vertical, parent)
        self.result: RunResult | None = None
        self.tabs = QTabWidget()
        self.trajectory = PlotCanvas("Run a flight (F5) to see its trajectory")
        self.shape = PlotCanvas()
        self.aero = PlotCanvas("Aerodynamic coefficients appear here")
        self.dispersion = PlotCanvas("Run a Monte Carlo campaign to see the dispersion")
        self.footprint = PlotCanvas("Run a Monte Carlo campaign to see the footprint")
        self.table = ResultTable()
        self.views = ViewsPanel()
        self.compare = ComparePanel()
        for widget, title in ((self.trajectory, "Trajectory"), (self.views, "Views"), (self.compare, "Compare"),
                              (self.shape, "Shape"), (self.aero, "Aerodynamics"), (self.dispersion, "Dispersion"),
                              (self.footprint, "Footprint"), (self.table, "Table")):
            self.tabs.addTab(widget, title)
        self.verdict = VerdictPanel()
        self.addWidget(self.tabs)
        self.addWidget(self.verdict)
        self.setStretchFactor(0, 1)
        self.setCollapsible(1, False)
        self.verdict.case.currentIndexChanged.connect(self._show_case)
        self.verdict.study.currentTextChanged.connect(self._show_study)

    def show_result(self, result: RunResult) -> None:
        self.result = result
        if result.kind == "flight":
            self._show_flight(result)
        elif result.kind == "sweep":
            from tailglide.studies import sweep as sw

            rows = [r for name, ds in result.studies.items() for r in in_words(sw.summary_rows(ds), name)]
            self.table.set_choices([])
            self.table.set_rows(f"sweep: {len(result.studies)} studies, {len(rows)} flights", rows)
            study = self.verdict.study
            study.blockSignals(True)
            study.clear()
            study.addItems(list(result.studies))
            study.blockSignals(False)
            study.setVisible(True)
            self._show_study(study.currentText())
        else:
            self._show_campaign(result)

    def _show_flight(self, result: RunResult) -> None:
        from tailglide.plots import trajectory_figure

        sc, ds = result.scenario, result.flight
        dep = sc.deployment
        label = f"V1 = {dep.speed_m_s:g} m/s, posture {dep.posture_deg:g} deg"
        self.trajectory.plot(trajectory_figure, [ds], [label], title=sc.name)
        self.views.set_flights([ds], [label], sc)
        self.verdict.case.setVisible(False)
        self.verdict.study.setVisible(False)
        self.verdict.show_flight(ds.attrs, dep.altitude_m, f"single flight: {sc.name} ({ds.attrs['aero_source']})")
        self.tabs.setCurrentWidget(self.trajectory)

    def _show_study(self, name: str) -> None:
        """One study of the sweep in the figures and the verdict (the table lists them all)."""
        if self.result is None or self.result.kind != "sweep" or name not in self.result.studies:
            return
        ds = self.result.studies[name]
        flights = [ds.isel(case=i) for i in range(ds.sizes["case"])]
        labels = [str(s) for s in ds["label"].values]
        self.trajectory.plot(overlay_figure, flights, labels, title=f"{name}: {ds.attrs['study_title']}")
        self.views.set_flights(flights, labels, self.result.scenario)
        self.verdict.case.blockSignals(True)
        self.verdict.case.clear()
        self.verdict.case.addItems([str(label) for label in ds["label"].values])
        self.verdict.case.blockSignals(False)
        self.verdict.case.setVisible(True)
        self._show_case(0)
        self.tabs.setCurrentWidget(self.trajectory)

    def _show_case(self, index: int) -> None:
        if self.result is None or self.result.kind != "sweep" or index < 0:
            return
        name = self.verdict.study.currentText() or next(iter(self.result.studies))
        ds = self.result.studies[name]
        case = ds.isel(case=index)
        values = {**ds.attrs, **{k: case[k].item() for k in (*case.data_vars, *case.coords) if case[k].ndim == 0}}
        self.verdict.show_flight(values, self.result.scenario.deployment.altitude_m,
                                 f"sweep {name}, case {self.verdict.case.currentText()}: "
                                 f"V1 = {values['speed_m_s']:g} m/s, posture {values['posture_deg']:g} deg")

    def _show_campaign(self, result: RunResult) -> None:
        from tailglide import plots

        ds, stats = result.campaign, result.statistics
        n = min(MC_TRAJECTORIES, ds.sizes["sample"])
        self.views.set_flights([ds.isel(sample=i) for i in range(n)], [""] * n, result.scenario)
        self.trajectory.plot(plots.trajectory_figure, [ds.isel(sample=i) for i in range(n)],
                             title=f"{result.scenario.name}: first {n} of {ds.sizes['sample']:,} Monte Carlo flights")
        for canvas, name in ((self.dispersion, "dispersion_figure"), (self.footprint, "footprint_figure")):
            if hasattr(plots, name):
                canvas.plot(getattr(plots, name), ds)
            else:
                canvas.show_message(f"tailglide.plots.{name} is not available in this version")
        self.table.set_choices([])
        self.table.set_rows(f"Monte Carlo statistics, {stats['n_samples']:,} flights", statistics_rows(stats))
        self.verdict.show_campaign(ds, stats, f"Monte Carlo: {result.scenario.name}, {stats['n_samples']:,} flights")
        self.tabs.setCurrentWidget(self.footprint if self.footprint.has_plot else self.trajectory)


def overlay_figure(datasets, labels, *, title=None, fig=None):
    """:func:`tailglide.plots.trajectory_figure` of several flights, each curve with its own line style
    and marker (:func:`tailglide.plots.styles.distinguish_lines`)."""
    from tailglide.plots import trajectory_figure
    from tailglide.plots.styles import distinguish_lines

    fig = trajectory_figure(datasets, labels, title=title, fig=fig)
    distinguish_lines(fig)
    return fig

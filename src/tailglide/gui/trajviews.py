"""The "Views" tab: the flights of the result shown, as altitude against range over the defended
zone with the UAV's path, as α, CL and q against time, or as any variables against any other
(:mod:`tailglide.plots.views`)."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QComboBox, QHBoxLayout, QLabel, QListWidget, QListWidgetItem, QVBoxLayout, QWidget

from tailglide.gui.canvas import PlotCanvas

VIEWS = ("altitude against range (defended zone)", "α, CL, q against time", "chosen variables")


class ViewsPanel(QWidget):
    def __init__(self, parent=None):
        super().__init__(parent)
        from tailglide.plots.views import TIME_VIEW, VARIABLES

        self.flights: list = []
        self.labels: list[str] = []
        self.scenario = None
        self.view = QComboBox()
        self.view.addItems(VIEWS)
        self.x = QComboBox()
        for name, label in VARIABLES.items():
            self.x.addItem(label, name)
        self.ys = QListWidget()
        self.ys.setMaximumHeight(90)
        self.ys.setFlow(QListWidget.Flow.LeftToRight)
        self.ys.setWrapping(True)
        for name, label in VARIABLES.items():
            if name == "time":
                continue
            item = QListWidgetItem(label)
            item.setData(Qt.ItemDataRole.UserRole, name)
            item.setFlags(item.flags() | Qt.ItemFlag.ItemIsUserCheckable)
            item.setCheckState(Qt.CheckState.Checked if name in TIME_VIEW else Qt.CheckState.Unchecked)
            self.ys.addItem(item)
        top = QHBoxLayout()
        top.addWidget(QLabel("view"))
        top.addWidget(self.view, 1)
        top.addWidget(QLabel("against"))
        top.addWidget(self.x, 1)
        self.canvas = PlotCanvas("Run a flight to see its views")
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addLayout(top)
        layout.addWidget(self.ys)
        layout.addWidget(self.canvas, 1)
        self.view.currentIndexChanged.connect(self.refresh)
        self.x.currentIndexChanged.connect(self.refresh)
        self.ys.itemChanged.connect(lambda _item: self.refresh())
        self._enable()

    def _enable(self) -> None:
        chosen = self.view.currentIndex() == 2
        self.x.setEnabled(chosen)
        self.ys.setEnabled(chosen)

    def chosen_variables(self) -> list[str]:
        return [self.ys.item(i).data(Qt.ItemDataRole.UserRole) for i in range(self.ys.count())
                if self.ys.item(i).checkState() == Qt.CheckState.Checked]

    def set_flights(self, flights, labels, scenario) -> None:
        self.flights, self.labels, self.scenario = list(flights), list(labels), scenario
        self.refresh()

    def refresh(self) -> None:
        from tailglide.plots import views

        self._enable()
        if not self.flights:
            return
        index = self.view.currentIndex()
        if index == 0:
            m = self.scenario.mission
            self.canvas.plot(views.zone_figure, self.flights, self.labels, zone_radius_m=m.zone_radius_m,
                             uav_altitude_m=m.uav_altitude_m, uav_speed_m_s=m.uav_speed_m_s,
                             crossing_time_s=m.crossing_time_s)
        elif index == 1:
            self.canvas.plot(views.variables_figure, self.flights, self.labels, "time", views.TIME_VIEW,
                             title=self.scenario.name)
        else:
            self.canvas.plot(views.variables_figure, self.flights, self.labels, self.x.currentData(),
                             self.chosen_variables(), title=self.scenario.name)

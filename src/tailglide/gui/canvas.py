"""Matplotlib canvases for Qt: the figure code is the command line's (:mod:`tailglide.plots`),
drawn into the canvas's own figure. A canvas that is not shown defers its figure until it is
(or until its figure is asked for), so a run's result does not draw every tab at once."""

from __future__ import annotations

from matplotlib.backends.backend_qtagg import FigureCanvasQTAgg, NavigationToolbar2QT
from matplotlib.figure import Figure
from PySide6.QtWidgets import QSizePolicy, QVBoxLayout, QWidget


class PlotCanvas(QWidget):
    """A figure with the matplotlib toolbar (zoom, pan, save)."""

    def __init__(self, message: str = "", parent=None):
        super().__init__(parent)
        self._figure = Figure(layout="constrained")
        self.canvas = FigureCanvasQTAgg(self._figure)
        self.canvas.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Expanding)
        self.toolbar = NavigationToolbar2QT(self.canvas, self)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.toolbar)
        layout.addWidget(self.canvas, 1)
        self.has_plot = False
        self._pending = None  # (function, args, kwargs) of a figure not drawn yet
        self.stamp = ""  # written in a corner of exported figures (the scenario)
        self.show_message(message)

    @property
    def figure(self) -> Figure:
        """The figure, with a deferred plot drawn first."""
        self._flush()
        return self._figure

    def plot(self, function, *args, **kwargs):
        """Call ``function(*args, fig=self.figure, **kwargs)`` (a :mod:`tailglide.plots` figure) and
        redraw; deferred while the canvas is hidden (its figure is drawn when shown or asked for)."""
        self._pending = (function, args, kwargs)
        self.has_plot = True
        if self.isVisible():
            self._flush()

    def _flush(self) -> None:
        if self._pending is None:
            return
        function, args, kwargs = self._pending
        self._pending = None
        function(*args, fig=self._figure, **kwargs)
        self.canvas.draw_idle()

    def showEvent(self, event) -> None:  # noqa: N802 (Qt override)
        self._flush()
        super().showEvent(event)

    def show_message(self, text: str, colour: str = "0.4") -> None:
        """An empty figure with a centred note (nothing to plot yet, or why not)."""
        self._pending = None
        self._figure.clear()
        if text:
            self._figure.text(0.5, 0.5, text, ha="center", va="center", wrap=True, color=colour, fontsize=11)
        self.has_plot = False
        self.canvas.draw_idle()

"""The window's exports, written in the worker thread: results (NetCDF, CSV, a sweep's folders, an
optimisation's files) and the figure shown (PNG, PDF)."""

from __future__ import annotations

import re
from pathlib import Path

from PySide6.QtWidgets import QFileDialog, QMessageBox

from tailglide.gui.canvas import PlotCanvas
from tailglide.gui.worker import RunThread

RESULT_FILTERS = "NetCDF (*.nc);;CSV (*.csv)"
FIGURE_FILTERS = "PNG (*.png);;PDF (*.pdf)"


def with_filter_suffix(path: str, chosen_filter: str) -> str:
    """``path`` with the suffix of the file-type filter chosen in the dialog when it has none
    (a name typed without an extension under "CSV (*.csv)" is written as CSV, not NetCDF)."""
    if not path or Path(path).suffix:
        return path
    match = re.search(r"\(\*(\.[A-Za-z0-9]+)", chosen_filter or "")
    return path + match.group(1) if match else path


class ExportMixin:
    """Exports of :class:`tailglide.gui.window.MainWindow`."""

    def exporting(self) -> bool:
        """An export is being written or its outcome not yet shown."""
        return self.export_thread is not None

    def export_results(self, path: str | Path | None = None) -> bool:
        """Write the result shown (a file dialog when ``path`` is None) in the worker thread; the
        status bar says what was written (:attr:`exported`). False if nothing was started. On the
        Stability page, its report (:meth:`tailglide.gui.stability.StabilityPanel.export`)."""
        from tailglide.gui import export

        if self.plots.currentWidget() is self.view.stability:  # that page's report (JSON or CSV)
            return self.view.stability.export(path)
        if self.result is None:
            self._message(QMessageBox.Icon.Information, "Nothing to export",
                          "Run a flight, a sweep or a campaign first.")
            return False
        if self.exporting():
            self._message(QMessageBox.Icon.Information, "Export running", "The last export is still being written.")
            return False
        if path is None:
            if self.result.kind in ("sweep", "optimize"):
                title = "Export sweep (one folder per study)" if self.result.kind == "sweep" else \
                    "Export the optimisation (optimization.json, range_map.nc, optimum.toml)"
                path = QFileDialog.getExistingDirectory(self, title, ".")
            else:
                path, chosen = QFileDialog.getSaveFileName(self, "Export results",
                                                           "trajectory.nc" if self.result.kind == "flight"
                                                           else "montecarlo.nc", RESULT_FILTERS)
                path = with_filter_suffix(path, chosen)
            if not path:
                return False
        result = self.result
        return self._write_in_worker(lambda progress, cancelled: export.export_results(result, path), path)

    def _write_in_worker(self, job, path) -> bool:
        """Run ``job(progress, cancelled) -> paths written`` in the worker thread (one at a time)."""
        self.exported = []
        thread = RunThread(job, self)
        thread.succeeded.connect(self._exported)
        thread.failed.connect(lambda message, details: self._message(QMessageBox.Icon.Critical, "Export failed",
                                                                     message, details))
        thread.finished.connect(lambda: self._export_finished(thread))
        self.export_thread = thread
        self.statusBar().showMessage(f"writing {path}…")
        thread.start()
        return True

    def _export_finished(self, thread: RunThread) -> None:
        if self.export_thread is thread:
            self.export_thread = None
        thread.deleteLater()

    def _exported(self, written) -> None:
        self.exported = list(written)
        self.statusBar().showMessage("wrote " + ", ".join(map(str, written)))

    def export_figure(self, path: str | Path | None = None) -> Path | None:
        from tailglide.io import save_figure

        canvas = self.plots.currentWidget()
        if not isinstance(canvas, PlotCanvas):  # a page with a figure in it (Views, Stability)
            canvas = getattr(canvas, "canvas", None)
        if not isinstance(canvas, PlotCanvas) or not canvas.has_plot:
            self._message(QMessageBox.Icon.Information, "No figure", "The tab shown has no figure to export.")
            return None
        if path is None:
            path, chosen = QFileDialog.getSaveFileName(self, "Export figure", "figure.png", FIGURE_FILTERS)
            path = with_filter_suffix(path, chosen)
            if not path:
                return None
        fig = canvas.figure
        stamp = fig.text(0.004, 0.004, self.stamp_text(), fontsize=6, color="0.45", ha="left", va="bottom")
        try:
            out = save_figure(fig, path, dpi=150)
        except (OSError, ValueError) as exc:
            self._message(QMessageBox.Icon.Critical, "Export failed", str(exc))
            return None
        finally:
            stamp.remove()
        self.statusBar().showMessage(f"wrote {out}")
        return out

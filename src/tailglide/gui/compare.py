"""Runs kept for comparison, as XFLR5 keeps polars: every single flight of the session in a list;
the ones ticked are overlaid in the six panels and set side by side in a table of what differs
(the scenario keys whose values differ, then the verdicts)."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtGui import QFont
from PySide6.QtWidgets import (
    QAbstractItemView,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QListWidget,
    QListWidgetItem,
    QPushButton,
    QSplitter,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from tailglide.gui.canvas import PlotCanvas
from tailglide.gui.figures import overlay_figure
from tailglide.gui.runs import RunResult

#: Verdict rows of the comparison: label -> (flight attribute, format).
VERDICT_ROWS = {
    "crossing time T_b [s]": ("crossing_time_s", "{:.3f}"), "range at T_b [m]": ("range_at_crossing_m", "{:.1f}"),
    "altitude at T_b [m]": ("height_at_crossing_m", "{:.1f}"), "minimum airspeed [m/s]": ("min_airspeed_m_s", "{:.2f}"),
    "above ground": ("above_ground", "flag"), "inside zone chord": ("inside_chord", "flag"),
    "not above release height": ("below_release", "flag"), "constraints met": ("mission_success", "flag"),
    "largest |alpha| [deg]": ("alpha_max_deg", "{:.1f}"), "time step [s]": ("dt_s", "{:.4g}"),
}


def flat_keys(data: dict, prefix: str = "") -> dict:
    """A nested dict as dotted keys (``{"shape": {"l1_c": 1}}`` -> ``{"shape.l1_c": 1}``)."""
    out = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flat_keys(value, name + "."))
        else:
            out[name] = value
    return out


def _fmt(value, spec: str) -> str:
    if spec == "flag":
        return "yes" if bool(value) else "NO"
    return spec.format(float(value))


def difference_rows(runs: list[tuple[str, RunResult]]) -> list[dict]:
    """Rows of the comparison: first the scenario keys whose values differ between the ``runs``
    (label, flight result), then every verdict row; one column per run. Each row has ``kind``
    ("parameter" or "verdict") and ``differs``."""
    flats = [flat_keys(r.scenario.model_dump()) for _, r in runs]
    keys = [k for k in dict.fromkeys(k for f in flats for k in f) if k != "base_dir"]
    rows = []
    for key in keys:
        values = [f.get(key) for f in flats]
        if any(v != values[0] for v in values[1:]):
            rows.append({"": key, "kind": "parameter", "differs": True,
                         **{label: "auto" if v is None else str(v) for (label, _), v in zip(runs, values)}})
    for name, (attr, spec) in VERDICT_ROWS.items():
        values = [_fmt(r.flight.attrs[attr], spec) if attr in r.flight.attrs else "" for _, r in runs]
        rows.append({"": name, "kind": "verdict", "differs": len(set(values)) > 1,
                     **dict(zip((label for label, _ in runs), values))})
    return rows


def legend_labels(runs, rows, most: int = 3) -> list[str]:
    """Each run's legend entry: its label and name, with the values of (at most ``most``) keys that differ."""
    keys = [r for r in rows if r["kind"] == "parameter"][:most]
    out = []
    for label, result in runs:
        values = ", ".join(f"{r[''].rsplit('.', 1)[-1]} = {r[label]}" for r in keys)
        out.append(f"{label} {result.scenario.name}" + (f" ({values})" if values else ""))
    return out


class ComparePanel(QWidget):
    """The list of runs, their overlay and the table of what differs."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.runs: list[tuple[str, RunResult]] = []
        self.list = QListWidget()
        self.list.setToolTip("Tick the runs to overlay and compare")
        self.remove = QPushButton("Remove")
        self.clear_button = QPushButton("Clear")
        left = QWidget()
        box = QVBoxLayout(left)
        box.setContentsMargins(0, 0, 0, 0)
        box.addWidget(QLabel("Runs of this session (tick to compare)"))
        box.addWidget(self.list, 1)
        buttons = QHBoxLayout()
        buttons.addWidget(self.remove)
        buttons.addWidget(self.clear_button)
        box.addLayout(buttons)
        self.overlay = PlotCanvas("Run flights (F5); each is kept here to compare")
        self.table = QTableWidget()
        self.table.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
        self.table.verticalHeader().setVisible(False)
        self.table.verticalHeader().setDefaultSectionSize(22)
        column = QSplitter(Qt.Orientation.Vertical)
        column.addWidget(left)
        column.addWidget(self.table)
        column.setStretchFactor(0, 1)
        column.setStretchFactor(1, 3)
        split = QSplitter(Qt.Orientation.Horizontal)
        split.addWidget(column)
        split.addWidget(self.overlay)
        split.setStretchFactor(1, 1)
        split.setSizes([330, 760])
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(split)
        self.list.itemChanged.connect(lambda _item: self.refresh())
        self.remove.clicked.connect(self.remove_selected)
        self.clear_button.clicked.connect(self.clear)

    def add(self, result: RunResult) -> str:
        """Keep a single flight; ticked, with the one before it (so the last two are compared)."""
        label = f"#{len(self.runs) + 1}"
        a = result.flight.attrs
        self.runs.append((label, result))
        item = QListWidgetItem(f"{label} {result.scenario.name}: {a['range_at_crossing_m']:.1f} m, "
                               f"{'met' if a['mission_success'] else 'NOT met'}")
        item.setFlags(item.flags() | Qt.ItemFlag.ItemIsUserCheckable)
        item.setData(Qt.ItemDataRole.UserRole, label)
        self.list.blockSignals(True)
        for i in range(self.list.count() - 1):
            self.list.item(i).setCheckState(Qt.CheckState.Unchecked)
        if self.list.count():
            self.list.item(self.list.count() - 1).setCheckState(Qt.CheckState.Checked)
        item.setCheckState(Qt.CheckState.Checked)
        self.list.addItem(item)
        self.list.blockSignals(False)
        self.refresh()
        return label

    def checked(self) -> list[tuple[str, RunResult]]:
        labels = {self.list.item(i).data(Qt.ItemDataRole.UserRole) for i in range(self.list.count())
                  if self.list.item(i).checkState() == Qt.CheckState.Checked}
        return [(label, r) for label, r in self.runs if label in labels]

    def set_checked(self, labels) -> None:
        self.list.blockSignals(True)
        for i in range(self.list.count()):
            item = self.list.item(i)
            on = item.data(Qt.ItemDataRole.UserRole) in set(labels)
            item.setCheckState(Qt.CheckState.Checked if on else Qt.CheckState.Unchecked)
        self.list.blockSignals(False)
        self.refresh()

    def remove_selected(self) -> None:
        for item in self.list.selectedItems():
            label = item.data(Qt.ItemDataRole.UserRole)
            self.runs = [(lab, r) for lab, r in self.runs if lab != label]
            self.list.takeItem(self.list.row(item))
        self.refresh()

    def clear(self) -> None:
        self.runs.clear()
        self.list.clear()
        self.refresh()

    def refresh(self) -> None:
        runs = self.checked()
        if not runs:
            self.overlay.show_message("Tick runs in the list to overlay them")
            self.table.setRowCount(0)
            self.table.setColumnCount(0)
            return
        rows = difference_rows(runs)
        self.overlay.plot(overlay_figure, [r.flight for _, r in runs], legend_labels(runs, rows), title="runs compared")
        self._fill(rows, [label for label, _ in runs])

    def _fill(self, rows: list[dict], labels: list[str]) -> None:
        columns = ["", *labels]
        self.table.clear()
        self.table.setColumnCount(len(columns))
        self.table.setRowCount(len(rows))
        self.table.setHorizontalHeaderLabels(["what differs", *labels])
        bold = QFont()
        bold.setBold(True)
        for i, row in enumerate(rows):
            for j, col in enumerate(columns):
                item = QTableWidgetItem(str(row.get(col, "")))
                if row["differs"] and j > 0:
                    item.setFont(bold)
                if row["kind"] == "parameter" and j == 0:
                    item.setToolTip("a scenario key whose value differs between the runs")
                self.table.setItem(i, j, item)

    def rows_text(self) -> str:
        """The comparison table as tab-separated text (for the clipboard)."""
        lines = ["\t".join(self.table.horizontalHeaderItem(j).text() for j in range(self.table.columnCount()))]
        for i in range(self.table.rowCount()):
            lines.append("\t".join(self.table.item(i, j).text() for j in range(self.table.columnCount())))
        return "\n".join(lines)

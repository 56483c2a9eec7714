"""Result panels: the mission verdict (T_b, range, altitude, constraints met, probability of
success) and a table of sweep cases or campaign statistics."""

from __future__ import annotations

import math

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (
    QAbstractItemView,
    QComboBox,
    QGridLayout,
    QGroupBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

GOOD, BAD, DIM, CAUTION = "#1e8449", "#c0392b", "#7f8c8d", "#b9770e"
#: Verdict rows: key -> label.
ROWS = {
    "crossing_time": "crossing time T_b", "range": "range at T_b", "altitude": "altitude at T_b",
    "min_speed": "minimum airspeed", "above_ground": "above ground", "inside_chord": "inside zone chord",
    "below_release": "not above release height", "success": "constraints met", "probability": "probability of success",
}


def _yes(flag) -> tuple[str, str]:
    return ("yes", GOOD) if bool(flag) else ("NO", BAD)


def alpha_clamped(values: dict) -> str:
    """What was clamped in a flight whose |alpha| left its table ("" if nothing was)."""
    lo, hi = values.get("table_alpha_range_deg", (-math.inf, math.inf))
    alpha = float(values.get("alpha_max_deg", 0.0))
    if not (alpha > max(abs(lo), abs(hi)) or alpha > hi):
        return ""
    return (f"|α| reached {alpha:.1f} deg, outside the table's {lo:g} to {hi:g} deg: CL, CD and Cm were held at "
            "the table's end value there, so this flight (and its verdict) is not backed by aerodynamic data")


def _probability(entry: dict) -> tuple[str, str]:
    p = entry["probability"]
    text = f"{p:.4f}  [{entry['wilson_low']:.4f}, {entry['wilson_high']:.4f}]"
    return text, GOOD if p >= 0.5 else BAD


class VerdictPanel(QGroupBox):
    """The mission verdict of the flight shown, or of a Monte Carlo campaign."""

    def __init__(self, parent=None):
        super().__init__("Mission verdict", parent)
        layout = QVBoxLayout(self)
        top = QHBoxLayout()
        self.study = QComboBox()
        self.study.setToolTip("Which study of the sweep the figures, the table and the verdict show")
        self.study.setVisible(False)
        self.case = QComboBox()
        self.case.setToolTip("Which flight of the sweep the verdict is for")
        self.case.setVisible(False)
        self.heading = QLabel("no run yet")
        self.heading.setStyleSheet(f"color: {DIM};")
        top.addWidget(self.heading, 1)
        top.addWidget(self.study)
        top.addWidget(self.case)
        layout.addLayout(top)
        grid = QGridLayout()
        grid.setHorizontalSpacing(18)
        self.values: dict[str, QLabel] = {}
        for i, (key, label) in enumerate(ROWS.items()):
            row, col = divmod(i, 2)
            name = QLabel(label + ":")
            name.setAlignment(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
            value = QLabel("—")
            value.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
            value.setObjectName(f"verdict_{key}")
            grid.addWidget(name, row, 2 * col)
            grid.addWidget(value, row, 2 * col + 1)
            self.values[key] = value
        grid.setColumnMinimumWidth(1, 300)
        grid.setColumnStretch(4, 1)  # the pairs stay together; the free space goes to the right
        layout.addLayout(grid)
        self.note = QLabel()
        self.note.setWordWrap(True)
        self.note.setStyleSheet(f"color: {BAD};")
        layout.addWidget(self.note)

    def _set(self, key: str, text: str, colour: str | None = None) -> None:
        self.values[key].setText(text)
        self.values[key].setStyleSheet(f"color: {colour}; font-weight: bold;" if colour else "")

    def clear(self, heading: str = "no run yet") -> None:
        self.heading.setText(heading)
        self.case.setVisible(False)
        self.study.setVisible(False)
        self.note.setText("")
        for key in ROWS:
            self._set(key, "—")

    def show_flight(self, values: dict, released_at_m: float, heading: str) -> None:
        """``values``: the per-flight numbers of :func:`tailglide.simulate` (its attributes, or a
        sweep case's variables of the same names)."""
        self.heading.setText(heading)
        self._set("crossing_time", f"{values['crossing_time_s']:.3f} s")
        self._set("range", f"{values['range_at_crossing_m']:.1f} m   (zone chord {values['chord_length_m']:.1f} m)")
        self._set("altitude", f"{values['height_at_crossing_m']:.1f} m   (released at {released_at_m:g} m)")
        self._set("min_speed", f"{values['min_airspeed_m_s']:.2f} m/s")
        self._set("above_ground", *_yes(values["above_ground"]))
        self._set("inside_chord", *_yes(values["inside_chord"]))
        self._set("below_release", *_yes(values["below_release"]))
        self._set("probability", "— (Monte Carlo only)", DIM)
        clamped = alpha_clamped(values)
        if clamped and values["mission_success"]:  # met, but with coefficients the table does not give
            self._set("success", "yes, but α was clamped (see below)", CAUTION)
        else:
            self._set("success", *_yes(values["mission_success"]))
        self.note.setStyleSheet(f"color: {CAUTION if clamped else BAD};")
        self.note.setText(clamped)

    def show_campaign(self, ds, stats: dict, heading: str) -> None:
        """A campaign: means and spreads, and the probabilities with their Wilson intervals."""
        self.heading.setText(heading)
        self.case.setVisible(False)
        self.study.setVisible(False)
        a, q, p = ds.attrs, stats["quantities"], stats["probabilities"]
        self._set("crossing_time", f"{a['crossing_time_s']:.3f} s")
        for key, name, unit in (("range", "range_at_crossing_m", "m"), ("altitude", "height_at_crossing_m", "m")):
            e = q[name]
            self._set(key, f"{e['mean']:.1f} ± {e['std']:.1f} {unit}   (p5 {e['p5']:.1f}, p95 {e['p95']:.1f})")
        self._set("min_speed", "—", DIM)
        for key, name in (("above_ground", "above_ground"), ("inside_chord", "inside_chord"),
                          ("below_release", "below_release"),
                          ("success", "mission_success")):
            self._set(key, f"P = {p[name]['probability']:.4f}", GOOD if p[name]["probability"] >= 0.5 else BAD)
        self._set("probability", *_probability(p["mission_success"]))
        self.note.setText("")


class ResultTable(QWidget):
    """Rows of strings under a title: sweep cases (``summary.csv``) or campaign statistics."""

    selected = Signal(str)

    def __init__(self, parent=None):
        super().__init__(parent)
        layout = QVBoxLayout(self)
        top = QHBoxLayout()
        self.title = QLabel("no run yet")
        self.choice = QComboBox()
        self.choice.setVisible(False)
        self.choice.currentTextChanged.connect(self.selected.emit)
        top.addWidget(self.title, 1)
        top.addWidget(self.choice)
        layout.addLayout(top)
        self.table = QTableWidget()
        self.table.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.table.setAlternatingRowColors(True)
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
        self.table.horizontalHeader().setStretchLastSection(True)
        self.table.verticalHeader().setVisible(False)
        layout.addWidget(self.table, 1)

    def set_choices(self, names) -> None:
        self.choice.blockSignals(True)
        self.choice.clear()
        self.choice.addItems(list(names))
        self.choice.blockSignals(False)
        self.choice.setVisible(self.choice.count() > 1)

    def set_rows(self, title: str, rows: list[dict]) -> None:
        self.title.setText(title)
        columns = list(rows[0]) if rows else []
        self.table.clear()
        self.table.setColumnCount(len(columns))
        self.table.setRowCount(len(rows))
        self.table.setHorizontalHeaderLabels(columns)
        for i, row in enumerate(rows):
            for j, col in enumerate(columns):
                item = QTableWidgetItem(str(row[col]))
                item.setTextAlignment((Qt.AlignmentFlag.AlignLeft if j == 0 else Qt.AlignmentFlag.AlignRight)
                                      | Qt.AlignmentFlag.AlignVCenter)
                self.table.setItem(i, j, item)


#: Headers of ``summary.csv`` in words (the file keeps its names), with their units.
HEADERS = {"speed [m/s]": "release speed [m/s]", "posture [deg]": "posture angle [deg]",
           "range_at_T_b [m]": "range at T_b [m]", "altitude_at_T_b [m]": "altitude at T_b [m]",
           "min_vx [m/s]": "minimum horizontal speed [m/s]", "turned_back": "turned back",
           "turn_back_time [s]": "turn-back time [s]", "above_ground": "above ground",
           "inside_chord": "inside zone chord", "static_margin [c]": "static margin [c]"}


def in_words(rows: list[dict], study: str | None = None) -> list[dict]:
    """Rows of :func:`tailglide.studies.sweep.summary_rows` with worded headers and yes/no flags,
    led by a ``study`` column when given."""
    flags = {"True": "yes", "False": "no"}
    return [{**({"study": study} if study else {}),
             **{HEADERS.get(k, k.replace("_", " ")): flags.get(v, v) for k, v in row.items()}} for row in rows]


def statistics_rows(stats: dict) -> list[dict]:
    """The campaign statistics as table rows (the numbers of ``statistics.json``)."""
    rows, level = [], f"{stats['confidence']:.0%} Wilson interval"
    for e in stats["quantities"].values():
        rows.append({"quantity": f"{e['label']} [{e['units']}]", "mean": f"{e['mean']:.2f}", "std": f"{e['std']:.2f}",
                     "p5": f"{e['p5']:.2f}", "p50": f"{e['p50']:.2f}", "p95": f"{e['p95']:.2f}", level: ""})
    for e in stats["probabilities"].values():
        rows.append({"quantity": f"P({e['label']})", "mean": f"{e['probability']:.4f}", "std": "", "p5": "", "p50": "",
                     "p95": "", level: f"[{e['wilson_low']:.4f}, {e['wilson_high']:.4f}]"})
    return rows

"""One editor widget per kind of scenario field (number, optional number, choice, text, flag,
whole number, file), each with a ``changed`` signal, ``value()``/``set_value()`` and an error mark.
"""

from __future__ import annotations

import math

from PySide6.QtCore import QLocale, QRegularExpression, Signal
from PySide6.QtGui import QColor, QPalette, QRegularExpressionValidator, QValidator
from PySide6.QtWidgets import (
    QAbstractSpinBox,
    QCheckBox,
    QComboBox,
    QDoubleSpinBox,
    QFileDialog,
    QHBoxLayout,
    QLineEdit,
    QPushButton,
    QSizePolicy,
    QWidget,
)

from tailglide.gui.fields import FieldSpec

#: Colours of a field whose value the scenario validation refuses (a palette, not a style sheet,
#: so spin boxes keep their native look).
INVALID_BASE, INVALID_TEXT = QColor("#fbd9d5"), QColor("#922b21")


class NumberSpin(QDoubleSpinBox):
    """A spin box that shows numbers in their shortest form (0.05, 9.80665, 1e-05) and keeps the
    double exactly as typed or loaded, so a value read from a file is flown unchanged."""

    DECIMALS = 40  # Qt rounds every value to this many places: enough for 17 significant digits

    def __init__(self, spec: FieldSpec, parent=None):
        super().__init__(parent)
        self.setLocale(QLocale.c())
        self.setDecimals(self.DECIMALS)
        self.setRange(*spec.spin_range())
        default = spec.default if isinstance(spec.default, (int, float)) and not isinstance(spec.default, bool) else 0.0
        magnitude = abs(default) if default else 1.0
        self.setSingleStep(10.0 ** (math.floor(math.log10(magnitude)) - 1))
        self.setKeyboardTracking(True)
        self.setAccelerated(True)
        if spec.unit:
            self.setSuffix(f" {spec.unit}")
        self.setMinimumWidth(120)
        self.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Fixed)

    def textFromValue(self, value: float) -> str:  # noqa: N802 (Qt override)
        text = repr(float(value))
        return text[:-2] if text.endswith(".0") else text

    def valueFromText(self, text: str) -> float:  # noqa: N802
        try:
            return float(self._number(text))
        except ValueError:
            return self.value()

    def _number(self, text: str) -> str:
        text = text.strip()
        if self.suffix() and text.endswith(self.suffix().strip()):
            text = text[: -len(self.suffix().strip())]
        return text.strip()

    def validate(self, text: str, pos: int):  # noqa: D401 (Qt override)
        number = self._number(text)
        try:
            value = float(number)
        except ValueError:
            partial = number in ("", "-", "+", ".", "-.", "+.") or number.lower().endswith(("e", "e-", "e+"))
            return (QValidator.State.Intermediate if partial else QValidator.State.Invalid), text, pos
        if not math.isfinite(value):
            return QValidator.State.Invalid, text, pos
        ok = self.minimum() <= value <= self.maximum()
        return (QValidator.State.Acceptable if ok else QValidator.State.Intermediate), text, pos

    def fixup(self, text: str) -> str:
        return self.textFromValue(self.value())


class FieldEditor(QWidget):
    """Base of the editors: the error mark and the tooltip with the field's description."""

    changed = Signal()

    def __init__(self, spec: FieldSpec, parent=None):
        super().__init__(parent)
        self.spec = spec
        self._layout = QHBoxLayout(self)
        self._layout.setContentsMargins(0, 0, 0, 0)
        allowed = spec.allowed()
        self.help = spec.doc + (f"\nallowed: {allowed}" if allowed else "")
        self.error: str | None = None
        self.setToolTip(self.help)

    def set_error(self, message: str | None) -> None:
        self.error = message
        self.setProperty("invalid", bool(message))
        self.setToolTip(f"{message}\n\n{self.help}".strip() if message else self.help)
        for w in [self, *self.findChildren(QWidget)]:
            w.setProperty("invalid", bool(message))
            if isinstance(w, (QLineEdit, QAbstractSpinBox, QComboBox)):
                palette = QPalette()  # empty: inherit, i.e. the normal colours
                if message:
                    for role in (QPalette.ColorRole.Base, QPalette.ColorRole.Button):
                        palette.setColor(role, INVALID_BASE)
                    for role in (QPalette.ColorRole.Text, QPalette.ColorRole.ButtonText):
                        palette.setColor(role, INVALID_TEXT)
                w.setPalette(palette)

    # Each editor defines value() -> the field's value and set_value(value).


class FloatEditor(FieldEditor):
    def __init__(self, spec: FieldSpec, parent=None):
        super().__init__(spec, parent)
        self.spin = NumberSpin(spec)
        self._layout.addWidget(self.spin)
        self.spin.valueChanged.connect(lambda _: self.changed.emit())

    def value(self):
        return float(self.spin.value())

    def set_value(self, value) -> None:
        self.spin.setValue(float(value))


class OptionalFloatEditor(FloatEditor):
    """A number that may be left to the model ("auto": the key is absent from the scenario). Once
    the window's check has computed it, "auto" shows the value the flight uses ("auto (0.004 s)").
    Ticking "set" offers the number shown before, else the computed one; with neither, the field
    is :attr:`blank` (the form refuses it) until a number is typed: it never flies an invented 0."""

    AUTO, BLANK = "auto", "type a number"

    def __init__(self, spec: FieldSpec, parent=None):
        super().__init__(spec, parent)
        self.given = QCheckBox("set")
        self.given.setToolTip("unchecked: automatic (the default described below)")
        self._layout.insertWidget(0, self.given)
        self.given.toggled.connect(self._toggled)
        self._kept: float | None = None  # the number shown before "auto", offered again when set
        self._automatic: float | None = None  # what the flight computes for "auto", once known
        self.blank = False
        self.spin.setSpecialValueText(self.AUTO)
        self._show(None)
        self.spin.valueChanged.connect(self._typed)

    def _auto_text(self) -> str:
        if self._automatic is None:
            return self.AUTO
        return f"{self.AUTO} ({self.spin.textFromValue(float(f'{self._automatic:.4g}'))}{self.spin.suffix()})"

    def _show(self, value: float | None) -> None:
        """``value`` in the spin box, or "auto" (the spin box's special text at its minimum)."""
        if value is None:
            if not self.spin.specialValueText() and not self.blank:
                self._kept = float(self.spin.value())
            self.spin.setSpecialValueText(self._auto_text())
            self.spin.setValue(self.spin.minimum())
        else:
            self.spin.setSpecialValueText("")
            self.spin.setValue(float(value))
        self.spin.setEnabled(value is not None)

    def _typed(self, value: float) -> None:
        if self.blank and value != self.spin.minimum():
            self.blank = False
            self.spin.setSpecialValueText("")

    def _toggled(self, on: bool) -> None:
        offer = self._kept if self._kept is not None else self._automatic
        self.blank = on and offer is None
        if self.blank:
            self.spin.setSpecialValueText(self.BLANK)
            self.spin.setValue(self.spin.minimum())
            self.spin.setEnabled(True)
        else:
            self._show(offer if on else None)
        self.changed.emit()

    def set_automatic(self, value: float | None) -> None:
        """The value the flight computes for this key (None: not known)."""
        self._automatic = None if value is None or not math.isfinite(value) else float(value)
        if not self.given.isChecked():
            self.spin.setSpecialValueText(self._auto_text())
            self.spin.update()

    def value(self):
        return float(self.spin.value()) if self.given.isChecked() and not self.blank else None

    def set_value(self, value) -> None:
        self.given.blockSignals(True)
        self.given.setChecked(value is not None)
        self.given.blockSignals(False)
        self.blank = False
        self._show(None if value is None else float(value))


class ChoiceEditor(FieldEditor):
    """One of a ``Literal``'s values, kept as the value itself (a number stays a number); an
    optional choice offers "(not set)" for None."""

    NOT_SET = "(not set)"

    def __init__(self, spec: FieldSpec, parent=None):
        super().__init__(spec, parent)
        self.combo = QComboBox()
        if spec.optional:
            self.combo.addItem(self.NOT_SET, None)
        for choice in spec.choices:
            self.combo.addItem(str(choice), choice)
        self._layout.addWidget(self.combo)
        self.combo.currentIndexChanged.connect(lambda _: self.changed.emit())

    def value(self):
        return self.combo.currentData()

    def set_value(self, value) -> None:
        index = next((i for i in range(self.combo.count()) if self.combo.itemData(i) == value
                      and type(self.combo.itemData(i)) is type(value)), -1)
        if index < 0:  # a value not among the choices (the validation names it): shown as typed
            self.combo.setCurrentText(str(value))
        else:
            self.combo.setCurrentIndex(index)


class TextEditor(FieldEditor):
    def __init__(self, spec: FieldSpec, parent=None):
        super().__init__(spec, parent)
        self.edit = QLineEdit()
        self._layout.addWidget(self.edit)
        self.edit.textChanged.connect(lambda _: self.changed.emit())

    def value(self):
        text = self.edit.text()
        return None if (self.spec.optional and not text.strip()) else text

    def set_value(self, value) -> None:
        self.edit.setText("" if value is None else str(value))


class IntEditor(TextEditor):
    """A whole number of any size (the seed is 64-bit; Qt's spin boxes are 32-bit)."""

    def __init__(self, spec: FieldSpec, parent=None):
        super().__init__(spec, parent)
        self.edit.setValidator(QRegularExpressionValidator(QRegularExpression(r"-?[0-9]{0,20}")))

    def value(self):
        text = self.edit.text().strip()
        try:
            return int(text)
        except ValueError:
            return text  # the validation names it: "input should be a valid integer"


class ListEditor(TextEditor):
    """A list of numbers typed as "1, 2.5, 4" (a list or tuple key); text that is not numbers is
    passed on as typed, so the validation names it."""

    def __init__(self, spec: FieldSpec, parent=None):
        super().__init__(spec, parent)
        self.edit.setPlaceholderText("numbers separated by commas")

    def value(self):
        text = self.edit.text().strip()
        if not text:
            return None if self.spec.optional else []
        try:
            return [_number(part) for part in text.strip("[]()").split(",") if part.strip()]
        except ValueError:
            return text

    def set_value(self, value) -> None:
        self.edit.setText("" if value is None else ", ".join(repr(v) if isinstance(v, float) else str(v)
                                                             for v in value))


def _number(text: str) -> int | float:
    text = text.strip()
    try:
        return int(text)
    except ValueError:
        return float(text)


class BoolEditor(FieldEditor):
    def __init__(self, spec: FieldSpec, parent=None):
        super().__init__(spec, parent)
        self.check = QCheckBox()
        self._layout.addWidget(self.check)
        self.check.toggled.connect(lambda _: self.changed.emit())

    def value(self):
        return self.check.isChecked()

    def set_value(self, value) -> None:
        self.check.setChecked(bool(value))


class PathEditor(TextEditor):
    """A file name with a Browse button (the aerodynamic table)."""

    FILTER = "Aerodynamic tables (*.csv *.nc *.nc4 *.h5);;All files (*)"
    TITLE = "Aerodynamic table"
    PLACEHOLDER = "CSV or NetCDF file"

    def __init__(self, spec: FieldSpec, parent=None):
        super().__init__(spec, parent)
        self.edit.setPlaceholderText(self.PLACEHOLDER)
        self.browse = QPushButton("Browse…")
        self._layout.addWidget(self.browse)
        self.browse.clicked.connect(self.choose)
        self.start_dir = "."

    def choose(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, self.TITLE, self.start_dir, self.FILTER)
        if path:
            self.set_value(path)


class SurrogatePathEditor(PathEditor):
    """A Kriging surrogate file (``KrigingSurrogate.save``, ``tailglide surrogate``) with a Browse button."""

    FILTER = "Kriging surrogates (*.nc);;All files (*)"
    TITLE = "Kriging surrogate"
    PLACEHOLDER = "NetCDF file of a saved surrogate"


EDITORS = {"float": FloatEditor, "choice": ChoiceEditor, "str": TextEditor, "int": IntEditor, "bool": BoolEditor,
           "list": ListEditor}


def editor_for(spec: FieldSpec) -> FieldEditor:
    if spec.kind == "float" and spec.optional:
        return OptionalFloatEditor(spec)
    return EDITORS[spec.kind](spec)

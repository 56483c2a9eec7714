"""A scenario section as a form, built from its pydantic model alone: one editor per key, a
sub-form per nested section (``[environment.wind]`` inside ``[environment]``, at any depth), and
an optional section (``X | None``) as a group with a tick box, unticked for None. A key or a
section added to the models shows up here without a change to the window."""

from __future__ import annotations

from pydantic import BaseModel, ValidationError
from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import QFormLayout, QGroupBox, QLabel

from tailglide.config.bounds import field_type
from tailglide.gui.fields import field_specs
from tailglide.gui.widgets import FieldEditor, editor_for

ERROR_COLOUR = "#c0392b"


def section_models(model: type[BaseModel]) -> dict[str, tuple[type[BaseModel], bool]]:
    """The top-level sections of a scenario model in declaration order: key -> (section model,
    optional). Keys that are not sections (the name) are left out."""
    out = {}
    for name, info in model.model_fields.items():
        base, optional, _ = field_type(info)
        if isinstance(base, type) and issubclass(base, BaseModel):
            out[name] = (base, optional)
    return out


def section_title(key: str, model: type[BaseModel]) -> str:
    """A group title for a section the window has no title for: ``[key]`` and the first line of
    the model's docstring."""
    doc = (model.__doc__ or "").strip().splitlines()
    first = doc[0].strip() if doc else ""
    return f"[{key}] {first}".strip()


def _defaults(model: type[BaseModel]) -> dict | None:
    """The section's default keys (None when it has keys without a default)."""
    try:
        return model().model_dump()
    except ValidationError:
        return None


class SectionForm(QGroupBox):
    """One section (or sub-section) of the scenario: a label and an editor per field.

    ``optional``: the section may be absent (None); the group gets a tick box, and
    :meth:`data` is None while it is unticked; ``included`` is emitted when the box is ticked or
    unticked by the user.
    """

    included = Signal()

    def __init__(self, title: str, model: type, path: str, custom: dict | None = None, optional: bool = False,
                 parent=None):
        super().__init__(title, parent)
        self.path, self.model, self.optional = path, model, optional
        self.editors: dict[str, FieldEditor] = {}  # dotted key -> editor, sub-sections included
        self.subforms: list[SectionForm] = []  # every sub-section, at any depth
        self._own: dict[str, FieldEditor | SectionForm] = {}
        layout = QFormLayout(self)
        layout.setFieldGrowthPolicy(QFormLayout.FieldGrowthPolicy.AllNonFixedFieldsGrow)
        layout.setLabelAlignment(Qt.AlignmentFlag.AlignRight)
        for spec in field_specs(model):
            key = f"{path}.{spec.name}"
            if spec.kind == "model":
                sub = SectionForm(spec.label, spec.model, key, optional=spec.optional)
                layout.addRow(sub)
                self.editors.update(sub.editors)
                self.subforms += [sub, *sub.subforms]
                self._own[spec.name] = sub
                continue
            editor = (custom or {}).get(spec.name, editor_for)(spec)
            editor.setObjectName(key)
            label = QLabel(spec.label)
            label.setToolTip(editor.help)
            layout.addRow(label, editor)
            self.editors[key] = editor
            self._own[spec.name] = editor
        if optional:
            self.setCheckable(True)
            self.setChecked(False)
            self.setToolTip(f"[{path}] is optional: tick to give it (unticked, the scenario leaves it out)")
            if (defaults := _defaults(model)) is not None:
                self._fill(defaults)
            self.toggled.connect(lambda _on: self.included.emit())

    def data(self) -> dict | None:
        if self.optional and not self.isChecked():
            return None
        return {name: (w.data() if isinstance(w, SectionForm) else w.value()) for name, w in self._own.items()}

    def set_data(self, data: dict | None) -> None:
        if self.optional:
            self.blockSignals(True)
            self.setChecked(data is not None)
            self.blockSignals(False)
        if data is not None:
            self._fill(data)

    def _fill(self, data: dict) -> None:
        for name, w in self._own.items():
            if name in data:
                (w.set_data if isinstance(w, SectionForm) else w.set_value)(data[name])

    def set_invalid(self, invalid: bool) -> None:
        self.setStyleSheet(f"QGroupBox::title {{ color: {ERROR_COLOUR}; }}" if invalid else "")


__all__ = ["SectionForm", "section_models", "section_title"]

"""Scenario forms generated from the pydantic models, validated as you type by the same function
as the command line (:func:`tailglide.config.scenario_from_dict`); its messages mark the fields.
Validation is debounced: a burst of keystrokes is validated once, :data:`VALIDATE_DELAY_MS` after
the last one.
"""

from __future__ import annotations

import re

from PySide6.QtCore import Qt, QTimer, Signal
from PySide6.QtGui import QColor
from PySide6.QtWidgets import QFormLayout, QFrame, QLabel, QScrollArea, QTabWidget, QVBoxLayout, QWidget

from tailglide.config import Scenario, scenario_from_dict
from tailglide.config.optimization import Optimization
from tailglide.config.scenario import Aero, Deployment, Deviations, Environment, Mass, Mission, Shape, Solver
from tailglide.errors import ScenarioError
from tailglide.gui.fields import field_specs
from tailglide.gui.sections import ERROR_COLOUR, SectionForm, section_models, section_title
from tailglide.gui.widgets import FieldEditor, PathEditor, SurrogatePathEditor, editor_for

#: Form pages: (tab title, ((section key, group title, model), ...)). The model shown is the
#: scenario model's own (a section model extended elsewhere shows its new keys); sections of the
#: scenario model not listed here get a group each on the page :data:`MORE_PAGE`.
PAGES = (
    ("Tail", (("shape", "Shape (two NACA sections)", Shape), ("mass", "Mass properties", Mass))),
    ("Aerodynamics", (("aero", "Aerodynamic source", Aero),)),
    ("Flight", (("deployment", "Deployment (release)", Deployment), ("mission", "Mission (defended zone)", Mission))),
    ("Solver", (("solver", "Solver", Solver), ("environment", "Environment", Environment))),
    ("Deviations", (("deviations", "Deviations (Monte Carlo draws)", Deviations),)),
    ("Optimise", (("optimize", "Shape optimisation [optimize] (Run: Shape optimisation)", Optimization),)),
)
#: Words of a message that name a field without its key.
ALIASES = {"L1": "l1_c", "L2": "l2_c"}
#: The page of the sections :data:`PAGES` does not list (new ones: they show up without a change here).
MORE_PAGE = "More"
#: [aero] keys naming a file, each used by the source of the same name only.
AERO_FILES = ("table", "surrogate")
#: Quiet time after the last edit before the scenario is validated [ms].
VALIDATE_DELAY_MS = 250
#: How messages name the scenario: the form, not the file it was read from (the error is in the form).
SOURCE = "scenario"


def form_pages(model: type[Scenario] = Scenario) -> list[tuple[str, list[tuple[str, str, type, bool]]]]:
    """The pages of a form of ``model``: (tab title, [(section key, group title, section model,
    optional), ...]), as :data:`PAGES` lays them out, each section's model taken from ``model``
    (so keys added to a section appear), and every section :data:`PAGES` does not list on the
    page :data:`MORE_PAGE`."""
    sections = section_models(model)
    pages, listed = [], set()
    for title, groups in PAGES:
        shown = [(key, group_title, *sections[key]) for key, group_title, _ in groups if key in sections]
        listed.update(key for key, *_ in groups)
        if shown:
            pages.append((title, shown))
    more = [(key, section_title(key, m), m, optional) for key, (m, optional) in sections.items() if key not in listed]
    if more:
        pages.append((MORE_PAGE, more))
    return pages


class ScenarioForm(QWidget):
    """Every section of a scenario on tabbed pages, with the validation status below."""

    #: The valid Scenario, or None, after each change.
    validated = Signal(object)

    def __init__(self, parent=None, *, model: type[Scenario] = Scenario):
        super().__init__(parent)
        self.model = model  # the scenario model the form is built from and validates against
        self.source = SOURCE
        self.base_dir = "."
        self.scenario: Scenario | None = None
        self._not_shown: dict = {}
        self.errors: list[str] = []
        self._last_edited: dict[str, str] = {}
        self._external: dict[str, str] = {}  # messages from elsewhere (the table loader), by key
        self._loading = False
        self.checking = False  # the window's background check of the valid scenario is running
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(VALIDATE_DELAY_MS)
        self._timer.timeout.connect(self.validate)
        self._clean: dict | None = None  # the form's data when last opened or saved (None: the defaults)
        self._history: list[dict] = []  # the form's data after each validated change (undo)
        self._future: list[dict] = []  # changes undone (redo)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        name_spec = next(s for s in field_specs(model) if s.name == "name")
        self.name = editor_for(name_spec)
        self.name.setObjectName("name")
        top = QFormLayout()
        top.addRow("Scenario name", self.name)
        layout.addLayout(top)
        self.tabs = QTabWidget()
        layout.addWidget(self.tabs, 1)
        self.sections: dict[str, SectionForm] = {}
        self._page_of: dict[str, int] = {}
        for title, groups in form_pages(model):
            page = QWidget()
            box = QVBoxLayout(page)
            for key, group_title, section_model, optional in groups:
                custom = {"table": PathEditor, "surrogate": SurrogatePathEditor} if key == "aero" else None
                self.sections[key] = SectionForm(group_title, section_model, key, custom, optional=optional)
                box.addWidget(self.sections[key])
                self._page_of[key] = self.tabs.count()
            if title == "Aerodynamics":
                self.aero_status = QLabel()
                self.aero_status.setWordWrap(True)
                self.aero_status.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
                box.addWidget(self.aero_status)
            box.addStretch(1)
            scroll = QScrollArea()
            scroll.setWidget(page)
            scroll.setWidgetResizable(True)
            scroll.setFrameShape(QFrame.Shape.NoFrame)
            self.tabs.addTab(scroll, title)
        self.status = QLabel()
        self.status.setWordWrap(True)
        self.status.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        self.status.setMinimumHeight(36)
        layout.addWidget(self.status)
        self.editor("aero.source").changed.connect(self._source_changed)
        self.editor("aero.cmq_per_rad").given.toggled.connect(self._aero_enabled)
        for key, editor in self.editors().items():
            editor.changed.connect(lambda key=key: self._edited(key))
        for form in self.sections.values():
            for sub in (form, *form.subforms):
                if sub.optional:
                    sub.included.connect(lambda key=sub.path: self._edited(key))
        self.set_scenario(model(name="paper_baseline"))

    # -- fields ----------------------------------------------------------------------------------
    def editors(self) -> dict[str, FieldEditor]:
        out = {"name": self.name}
        for form in self.sections.values():
            out.update(form.editors)
        return out

    def editor(self, key: str) -> FieldEditor:
        """The editor of a dotted key, e.g. ``"shape.l1_c"``."""
        return self.editors()[key]

    def _source_changed(self) -> None:
        """The built-in model computes its own pitch damping: a Cm_q given for a table is dropped
        when the user goes back to it (a file that gives one with the built-in model keeps it)."""
        if not self._loading and self.editor("aero.source").value() == "builtin":
            self.editor("aero.cmq_per_rad").set_value(None)
        self._aero_enabled()

    def _aero_enabled(self) -> None:
        source = self.editor("aero.source").value()
        cmq = self.editor("aero.cmq_per_rad")
        cmq.setEnabled(source != "builtin" or cmq.given.isChecked())
        self.editor("aero.span_model").setEnabled(source == "builtin")
        self.editor("aero.transition").setEnabled(source == "builtin")
        self.editor("aero.coupling").setEnabled(source == "builtin")
        self.editor("aero.section_data").setEnabled(source == "builtin")
        self.editor("aero.surrogate").setEnabled(source == "surrogate")
        for key in ("aero.table", "aero.moment_reference_x_m", "aero.moment_reference_z_m"):
            self.editor(key).setEnabled(source == "table")

    # -- the scenario ----------------------------------------------------------------------------
    def data(self) -> dict:
        """The scenario's keys; the file of a source not chosen (its field disabled) is left out,
        so switching the source does not leave a file the scenario refuses."""
        data = {"name": self.name.value(), **self._not_shown,
                **{key: form.data() for key, form in self.sections.items()}}
        for key in AERO_FILES:
            if data["aero"]["source"] != key:
                data["aero"][key] = None
        return data

    def set_scenario(self, scenario: Scenario) -> None:
        """Show ``scenario`` (its ``base_dir`` becomes the form's). Messages name it "scenario", not
        the file it came from: what they refuse is in the form."""
        self._loading = True
        try:
            self.name.set_value(scenario.name)
            data = scenario.model_dump()
            for key, form in self.sections.items():
                form.set_data(data[key])
            # sections without a page (e.g. [optimize]) are kept as they were read
            self._not_shown = {k: v for k, v in data.items() if k not in self.sections and k != "name"}
        finally:
            self._loading = False
        self.base_dir = scenario.base_dir
        for key in AERO_FILES:
            self.editor(f"aero.{key}").start_dir = scenario.base_dir
        self._last_edited.clear()
        self._aero_enabled()
        self._clean = self.data()
        self._history, self._future = [self._clean], []
        self.validate()

    def is_modified(self) -> bool:
        """Whether the form differs from the scenario last opened or saved (or the defaults)."""
        if self._clean is None:
            self._clean = self.data()
        return self.data() != self._clean

    def _edited(self, key: str) -> None:
        if self._loading:
            return
        self._last_edited[key.split(".")[0]] = key
        self._timer.start()  # validated once the typing pauses

    def _apply(self, data: dict) -> None:
        self._loading = True
        try:
            self.name.set_value(data["name"])
            for key, form in self.sections.items():
                form.set_data(data[key])
        finally:
            self._loading = False
        self._aero_enabled()

    def undo(self) -> bool:
        """Back to the form before its last validated change (a pending edit counts as one)."""
        if self.pending():
            self.validate()
        if len(self._history) < 2:
            return False
        self._future.append(self._history.pop())
        self._apply(self._history[-1])
        self.validate()
        return True

    def redo(self) -> bool:
        if not self._future:
            return False
        data = self._future.pop()
        self._history.append(data)
        self._apply(data)
        self.validate()
        return True

    def pending(self) -> bool:
        """An edit is waiting for its (debounced) validation."""
        return self._timer.isActive()

    def set_external_error(self, key: str, message: str | None) -> None:
        """Mark ``key`` with a message that is not the scenario validation's (e.g. the table loader's)."""
        self.set_external_errors({key: message} if message else {}, [key])

    def set_external_errors(self, messages: dict[str, str], keys=None) -> None:
        """Replace the outside messages of ``keys`` (None: all) by ``messages`` (key -> message; key
        "" for a message shown in the status only), marked at once and shown in the status."""
        for key in (list(self._external) if keys is None else keys):
            self._external.pop(key, None)
        self._external.update({key: message for key, message in messages.items() if message})
        self._mark(self.errors)

    def set_automatic(self, values: dict[str, float]) -> None:
        """Show the values the flight computes for the keys left "auto" (``{}``: not known)."""
        for key, editor in self.editors().items():
            if hasattr(editor, "set_automatic"):
                editor.set_automatic(values.get(key))

    def validate(self) -> Scenario | None:
        """Validate the form as the command line validates a file; mark what it refuses. A number
        ticked "set" but not typed is refused (it used to fly as 0)."""
        self._timer.stop()
        blank = [f"{self.source}: {key} = (no number): \"set\" is ticked but no number is typed; allowed: "
                 f"{editor.spec.allowed() or 'a number'}, or untick \"set\" for the automatic value"
                 for key, editor in self.editors().items() if getattr(editor, "blank", False)]
        try:
            self.scenario = self._scenario_from(self.data())
            self.errors = []
        except ScenarioError as exc:
            self.scenario, self.errors = None, str(exc).splitlines()
        if blank:
            self.scenario, self.errors = None, blank + self.errors
        data = self.data()
        if not self._loading and self._history and data != self._history[-1]:
            self._history.append(data)
            self._future.clear()
        self._mark(self.errors)
        self.validated.emit(self.scenario)
        return self.scenario

    def _scenario_from(self, data: dict) -> Scenario:
        """The form's keys validated as the command line validates a file (for a scenario model
        other than :class:`Scenario`, by that model with the same messages)."""
        if self.model is Scenario:
            return scenario_from_dict(data, source=self.source, base_dir=self.base_dir)
        from pydantic import ValidationError

        from tailglide.config.messages import format_validation_error

        try:
            return self.model.model_validate({**data, "base_dir": str(self.base_dir)})
        except ValidationError as exc:
            raise ScenarioError(format_validation_error(exc, self.source, self.model)) from None
        except ValueError as exc:
            raise ScenarioError(f"{self.source}: {exc}") from None

    def _mark(self, lines: list[str]) -> None:
        editors = self.editors()
        found: dict[str, list[str]] = {}
        sections: set[str] = set()
        for line in lines:
            for key in self._keys_of(line, editors):
                found.setdefault(key, []).append(line)
                sections.add(key.split(".")[0])
            section = re.match(rf"{re.escape(self.source)}: \[(\w+)", line)
            if section:
                sections.add(section[1])
        for key, message in self._external.items():
            if key:
                found.setdefault(key, []).append(message)
                sections.add(key.split(".")[0])
        lines = list(lines) + [m for m in dict.fromkeys(self._external.values()) if m not in lines]
        for key, editor in editors.items():
            editor.set_error("\n".join(found[key]) if key in found else None)
        bar = self.tabs.tabBar()
        bad_pages = {self._page_of[s] for s in sections if s in self._page_of}
        for i in range(self.tabs.count()):
            bar.setTabTextColor(i, QColor(ERROR_COLOUR) if i in bad_pages else self.palette().windowText().color())
        for key, form in self.sections.items():
            form.set_invalid(key in sections)
        if lines:
            self.status.setStyleSheet(f"color: {ERROR_COLOUR};")
            self.status.setText("\n".join(lines))
        elif self.checking:
            self.status.setStyleSheet("color: #555;")
            self.status.setText("scenario valid; checking what the run checks (aerodynamic data, step)…")
        else:
            self.status.setStyleSheet("color: #1e8449;")
            self.status.setText("scenario valid")

    def set_checking(self, checking: bool) -> None:
        self.checking = checking
        self._mark(self.errors)

    def _keys_of(self, line: str, editors: dict) -> list[str]:
        """Fields a message is about: its key, or for a section's message the fields it names
        (else the one last edited in that section)."""
        rest = line.removeprefix(f"{self.source}: ")
        if m := re.match(r"\[([\w.]+)\] (.*)", rest):
            section, text = m[1], m[2]
            named = [k for k in editors
                     if k.startswith(section + ".") and re.search(rf"\b{k.rsplit('.', 1)[1]}\b", text)]
            named += [f"{section}.{key}" for alias, key in ALIASES.items()
                      if re.search(rf"\b{alias}\b", text) and f"{section}.{key}" in editors]
            last = self._last_edited.get(section.split(".")[0])
            return named or ([last] if last and last.startswith(section) else [])
        if m := re.match(r"([\w.]+) = ", rest):
            key = m[1]
            while key and key not in editors:
                key = key.rpartition(".")[0]
            return [key] if key else []
        return []

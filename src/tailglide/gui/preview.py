"""The aerodynamic data a scenario would fly, read or built in the background while the user
edits: the built-in model's table, the table file through the same loader as a flight, or the
table a saved Kriging surrogate gives for the scenario's shape; and the rest of what a run checks
before it flies (:func:`tailglide.gui.checks.check_flight`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from PySide6.QtCore import QObject, QTimer, Signal

from tailglide.config.scenario import Scenario
from tailglide.errors import TableError
from tailglide.gui.fields import unit_of
from tailglide.gui.worker import RunThread

#: The form field of each source's file: where its reader's messages are shown.
FILE_KEYS = {"table": "aero.table", "surrogate": "aero.surrogate"}
#: Short names of a surrogate's design variables (bounds in the summary).
BOUND_NAMES = {"l1_c": "L1", "l2_c": "L2", "alpha_deg": "alpha", "speed_m_s": "V", "altitude_m": "H"}


@dataclass(frozen=True)
class AeroPreview:
    table: object  # AeroTable
    reynolds: float  # release Reynolds number (the curve plotted for a Reynolds grid)
    label: str
    summary: str
    warning: str = ""  # a note that does not stop a run
    key: str = ""  # the form field of the file ("" for the built-in model)
    problem: str = ""  # why a run would fail (in the user's words), "" if it would fly
    problem_keys: tuple = ()  # the fields the problem concerns
    auto: dict = field(default_factory=dict)  # dotted key -> value the flight computes for an "auto" key


def file_key(scenario: Scenario) -> str:
    """The field of the scenario's aerodynamic file ("" for the built-in model)."""
    return FILE_KEYS.get(scenario.aero.source, "")


def aero_key(scenario: Scenario) -> tuple:
    """What the preview and the check depend on (all but the name): new ones only when this changes."""
    return (scenario.model_copy(update={"name": ""}),
            str(scenario.table_path()) if scenario.table_path() else None,
            str(scenario.surrogate_path()) if scenario.surrogate_path() else None)


def aero_preview(scenario: Scenario, progress=None, cancelled=None) -> AeroPreview:
    """:func:`table_preview` with the run's own check of the scenario (:func:`~tailglide.gui.checks.check_flight`):
    its message, the fields it concerns and the automatic values."""
    from dataclasses import replace

    from tailglide.gui.checks import check_flight

    preview = table_preview(scenario)
    problem, keys, auto = check_flight(scenario)
    if problem and not keys:
        keys = [preview.key] if preview.key else []
    return replace(preview, problem=problem, problem_keys=tuple(keys), auto=auto)


def table_preview(scenario: Scenario) -> AeroPreview:
    """The table :func:`tailglide.flight.resolve_aero` would use, for plotting.

    A table file is read by :func:`tailglide.aero.loader.load_table` with the scenario's reference
    values; when only Cm_q is missing (a CSV file carries none), the file is read again with a
    Cm_q of 0 (display only) so its coefficients can be shown; the check says what is missing.
    A surrogate gives the table of the scenario's shape as in a flight (:func:`surrogate_preview`).
    """
    from tailglide.flight.setup import release_reynolds

    tail, aero = scenario.shape.tail(), scenario.aero
    reynolds = release_reynolds(scenario)
    if aero.source == "builtin":
        from tailglide.aero.builtin import builtin_aero
        from tailglide.aero.settings import describe_options

        table = builtin_aero(tail, **aero.builtin_options()).table
        return AeroPreview(table, reynolds, f"built-in {aero.span_model}",
                           f"built-in model ({describe_options(**aero.builtin_options())}"
                           f"{', free transition' if aero.transition == 'free' else ''}), "
                           f"alpha {_range(table)}; plotted at the release Re = {reynolds:.3g}")
    if aero.source == "surrogate":
        return surrogate_preview(scenario, reynolds)
    from tailglide.aero.loader import load_table

    path = scenario.table_path()
    refs = dict(reference_area_m2=tail.reference_area_m2, reference_chord_m=tail.chord_m,
                moment_reference_m=(aero.moment_reference_x_m, aero.moment_reference_z_m))
    try:
        table = load_table(path, cmq_per_rad=aero.cmq_per_rad, **refs)
    except TableError:
        if aero.cmq_per_rad is not None:
            raise
        table = load_table(path, cmq_per_rad=0.0, **refs)  # raises the loader's message if the file itself is bad
    grid = "one Reynolds number" if table.log10_reynolds.size == 1 else f"{table.log10_reynolds.size} Reynolds numbers"
    return AeroPreview(table, reynolds, path.name, f"read {path}: alpha {_range(table)}, {grid}",
                       key=FILE_KEYS["table"])


def surrogate_preview(scenario: Scenario, reynolds: float) -> AeroPreview:
    """The table of the scenario's shape from its surrogate file, read by
    :func:`tailglide.surrogate.kriging.load_surrogate` and built by ``KrigingSurrogate.table`` as
    :func:`tailglide.flight.resolve_aero` builds it; the summary is the surrogate's report
    (samples, cross-validated errors) and its design bounds. A file that is not a surrogate, or a
    shape outside the bounds, raises the module's :class:`~tailglide.errors.AeroDataError`."""
    from tailglide.surrogate.kriging import load_surrogate

    shape, path = scenario.shape, scenario.surrogate_path()
    model = load_surrogate(path)
    table = model.table(shape.l1_c, shape.l2_c, chord_m=shape.chord_m, span_m=shape.span_m, airfoil=shape.airfoil)
    re_lo, re_hi = 10.0 ** table.log10_reynolds[0], 10.0 ** table.log10_reynolds[-1]
    outside = "" if re_lo * (1 - 1e-9) <= reynolds <= re_hi * (1 + 1e-9) else \
        " (outside the surrogate's range: a flight takes the nearest end)"
    summary = (f"read {path}: table of L1 = {shape.l1_c:g} c, L2 = {shape.l2_c:g} c, alpha {_range(table)}, "
               f"Re {re_lo:.3g} to {re_hi:.3g}; plotted at the release Re = {reynolds:.3g}{outside}\n"
               f"{model.report()}\n"
               f"bounds: {bounds_text(model.bounds)}; trained for NACA {model.airfoil}, b / c = "
               f"{model.span_m / model.chord_m:g}")
    return AeroPreview(table, reynolds, f"surrogate {path.name}", summary, key=FILE_KEYS["surrogate"])


def bounds_text(bounds) -> str:
    """A surrogate's design bounds in words, e.g. "L1 0.8 to 1.2 c, ..., H 0 to 600 m"."""
    parts = []
    for name, short in BOUND_NAMES.items():
        lo, hi = getattr(bounds, name)
        values = f"= {lo:g}" if lo == hi else f"{lo:g} to {hi:g}"
        parts.append(f"{short} {values} {unit_of(name)}".rstrip())
    return ", ".join(parts)


def _range(table) -> str:
    from tailglide.aero.loader import alpha_range_deg

    lo, hi = alpha_range_deg(table)
    return f"{lo:g} to {hi:g} deg"


class AeroPreviewer(QObject):
    """Debounced background previews: ``ready(AeroPreview)`` or ``failed(message, key)`` (``key``:
    the form field of the file that could not be used, "" for the built-in model)."""

    ready = Signal(object)
    failed = Signal(str, str)
    DELAY_MS = 30  # the form's validation is debounced already; this only coalesces requests

    def __init__(self, parent=None):
        super().__init__(parent)
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(self.DELAY_MS)
        self._timer.timeout.connect(self._start)
        self._pending: Scenario | None = None
        self._key = None
        self.thread: RunThread | None = None

    def request(self, scenario: Scenario) -> None:
        if aero_key(scenario) == self._key:
            return
        self._key = aero_key(scenario)
        self._pending = scenario
        self._timer.start()

    def waiting(self) -> bool:
        """A newer request waits to start (the result just delivered is not the last one)."""
        return self._timer.isActive()

    def busy(self) -> bool:
        """A preview is pending, running, or its result not yet delivered."""
        return self._timer.isActive() or self.thread is not None

    def _start(self) -> None:
        if self.thread is not None and self.thread.isRunning():
            self._timer.start()  # one preview at a time: try again shortly
            return
        scenario, self._pending = self._pending, None
        if scenario is None:
            return
        thread = RunThread(lambda progress, cancelled: aero_preview(scenario), self)
        thread.succeeded.connect(self.ready.emit)
        key = file_key(scenario)
        thread.failed.connect(lambda message, details: self.failed.emit(message, key))
        thread.finished.connect(lambda: self._release(thread))
        self.thread = thread
        thread.start()

    def _release(self, thread: RunThread) -> None:
        if self.thread is thread:
            self.thread = None
        thread.deleteLater()

    def wait(self) -> None:
        self._timer.stop()
        if self.thread is not None:
            self.thread.wait()

"""The window's scenario files: New, Open (and the recent files), Save, Save as, with the question
before unsaved edits are discarded; the window's layout remembered between sessions (QSettings)."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QSettings
from PySide6.QtWidgets import QFileDialog, QMessageBox

from tailglide.config import Scenario, load_scenario
from tailglide.errors import TailglideError

SCENARIO_FILTER = "Scenario (*.toml);;All files (*)"
#: Recent scenario files kept in the File menu.
MAX_RECENT = 8


def settings() -> QSettings:
    """The application's settings (an INI file in the user's configuration folder; tests move it
    with ``QSettings.setPath``)."""
    return QSettings(QSettings.Format.IniFormat, QSettings.Scope.UserScope, "tailglide", "gui")


class FilesMixin:
    """Scenario files and layout of :class:`tailglide.gui.window.MainWindow`."""

    def may_discard_edits(self, doing: str) -> bool:
        """True if there are no unsaved edits, or the user saves or discards them (asked, with
        Save / Discard / Cancel) before ``doing`` ("opening another scenario", "quitting")."""
        if not self.form.is_modified():
            return True
        buttons = QMessageBox.StandardButton
        answer = QMessageBox.question(self, "Unsaved changes",
                                      f"The scenario has changes that are not saved. Save them before {doing}?",
                                      buttons.Save | buttons.Discard | buttons.Cancel, buttons.Save)
        if answer == buttons.Save:
            return self.save_scenario()
        return answer == buttons.Discard

    # -- scenario files --------------------------------------------------------------------------
    def open_scenario(self, path: str | Path | None = None) -> bool:
        if not self.may_discard_edits("opening another scenario"):
            return False
        if path is None:
            path, _ = QFileDialog.getOpenFileName(self, "Open scenario", str(self.path.parent if self.path else "."),
                                                  SCENARIO_FILTER)
            if not path:
                return False
        try:
            scenario = load_scenario(path)
        except TailglideError as exc:
            self._message(QMessageBox.Icon.Critical, "Cannot open scenario", str(exc))
            return False
        self.path = Path(path)
        self.form.set_scenario(scenario)
        self._update_title()
        self.add_recent(self.path)
        self.statusBar().showMessage(f"opened {path}")
        return True

    def new_scenario(self) -> bool:
        """The defaults (the paper's baseline), after the question about unsaved edits."""
        if not self.may_discard_edits("starting a new scenario"):
            return False
        self.path = None
        self.form.set_scenario(Scenario(name="paper_baseline"))
        self._update_title()
        self.statusBar().showMessage("new scenario (the defaults)")
        return True

    # -- recent files ----------------------------------------------------------------------------
    def recent_files(self) -> list[str]:
        value = settings().value("recent", [])
        return [value] if isinstance(value, str) else list(value or [])

    def add_recent(self, path: Path) -> None:
        path = str(Path(path).resolve())
        recent = [path, *(p for p in self.recent_files() if p != path)][:MAX_RECENT]
        settings().setValue("recent", recent)
        self._fill_recent_menu()

    def _fill_recent_menu(self) -> None:
        menu = self.recent_menu
        menu.clear()
        recent = self.recent_files()
        for i, path in enumerate(recent):
            act = menu.addAction(f"&{i + 1} {path}")
            act.triggered.connect(lambda checked=False, p=path: self.open_scenario(p))
        menu.setEnabled(bool(recent))

    # -- layout ----------------------------------------------------------------------------------
    def save_layout(self) -> None:
        """Window size and place, splitters, pages shown: restored by :meth:`restore_layout`."""
        s = settings()
        s.setValue("size", self.size())
        s.setValue("position", self.pos())
        s.setValue("maximized", self.isMaximized())
        s.setValue("splitter", self.splitter.saveState())
        s.setValue("view_splitter", self.view.saveState())
        s.setValue("form_page", self.form.tabs.currentIndex())
        s.setValue("figure_page", self.plots.currentIndex())

    def restore_layout(self) -> bool:
        s = settings()
        if s.value("size") is None:
            return False
        self.resize(s.value("size"))
        self.move(s.value("position"))
        if s.value("maximized") in (True, "true"):
            self.showMaximized()
        for widget, key in ((self.splitter, "splitter"), (self.view, "view_splitter")):
            if s.value(key) is not None:
                widget.restoreState(s.value(key))
        self.form.tabs.setCurrentIndex(int(s.value("form_page", 0)))
        self.plots.setCurrentIndex(int(s.value("figure_page", 0)))
        return True

    def save_scenario(self, path: str | Path | None = None, *, ask: bool = False) -> bool:
        from tailglide.config.dump import save_scenario

        scenario = self._valid_scenario()
        if scenario is None:
            return False
        if path is None and (ask or self.path is None):
            path, _ = QFileDialog.getSaveFileName(self, "Save scenario", str(self.path or f"{scenario.name}.toml"),
                                                  SCENARIO_FILTER)
            if not path:
                return False
        path = Path(path) if path is not None else self.path
        try:
            save_scenario(scenario, path)
        except (OSError, ValueError) as exc:
            self._message(QMessageBox.Icon.Critical, "Cannot save scenario", f"{path}: {exc}")
            return False
        self.path = path
        self.form.set_scenario(load_scenario(path))  # relative table path now from the new file
        self._update_title()
        self.add_recent(path)
        self.statusBar().showMessage(f"saved {path}")
        return True

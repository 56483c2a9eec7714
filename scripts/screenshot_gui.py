"""Screenshots of the desktop application: ``docs/gui.png`` (after a baseline run) and, with
options, the comparison of two runs or the optimiser page.

Runs offscreen (no display needed): opens the main window on a scenario, sets form fields, runs
(twice with ``--then``, to compare), waits for the result and saves the window with ``QWidget.grab``.
The window's remembered layout is not used (settings go to a temporary folder).

    python scripts/screenshot_gui.py [--out docs/gui.png] [--tab Trajectory]
    python scripts/screenshot_gui.py --out docs/gui_compare.png --then deployment.posture_deg=4 --tab Compare
    python scripts/screenshot_gui.py --out docs/gui_optimize.png --mode "Shape optimisation" --form-tab Optimise \\
        --set optimize.method=grid --set optimize.grid_parts=6 --set optimize.surrogate_shapes=0 --tab Studies
    python scripts/screenshot_gui.py --out docs/gui_stability.png --set mass.cg_z_m=-0.1 \\
        --set mass.static_margin_c=0.03 --tab Stability --lateral
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _assignments(items):
    out = []
    for item in items:
        key, _, value = item.partition("=")
        try:
            out.append((key, int(value)))
        except ValueError:
            try:
                out.append((key, float(value)))
            except ValueError:
                out.append((key, value))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "gui.png")
    parser.add_argument("--scenario", type=Path, default=ROOT / "examples" / "paper_baseline.toml")
    parser.add_argument("--tab", default="Trajectory", help="Figure tab to show (Trajectory, Compare, Studies, ...)")
    parser.add_argument("--form-tab", default="Tail", help="Form page to show (Tail, Aerodynamics, Optimise, ...)")
    parser.add_argument("--size", default="1440x900", help="Window size WIDTHxHEIGHT")
    parser.add_argument("--mode", default="Single flight", help="What to run (the Run box's choice)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="Form field before the run")
    parser.add_argument("--then", action="append", default=[], metavar="KEY=VALUE",
                        help="Form field changed for a second run (both kept in Compare)")
    parser.add_argument("--lateral", action="store_true", help="Tick the Stability tab's lateral derivatives")
    args = parser.parse_args()
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    from PySide6.QtCore import QSettings
    from PySide6.QtWidgets import QApplication

    from tailglide.gui.app import create_window

    QSettings.setPath(QSettings.Format.IniFormat, QSettings.Scope.UserScope, tempfile.mkdtemp())
    app = QApplication.instance() or QApplication(sys.argv[:1])
    app.setStyle("Fusion")
    window = create_window(args.scenario)
    width, height = (int(v) for v in args.size.split("x"))
    window.resize(width, height)
    window.show()

    def wait(condition, timeout_s=600.0):
        end = time.monotonic() + timeout_s
        while not condition():
            if time.monotonic() > end:
                raise TimeoutError("the window did not finish in time")
            app.processEvents()
            time.sleep(0.01)

    def fly(assignments):
        for key, value in assignments:
            window.form.editor(key).set_value(value)
        window.form.validate()
        wait(lambda: not window.checking())
        before = window.result
        if not window.run():
            print(f"cannot run: {window.problem or window.form.errors}", file=sys.stderr)
            raise SystemExit(1)
        wait(lambda: window.result is not before and not window.running())

    window.run_panel.mode.setCurrentText(args.mode)
    window.run_panel.optimize_out.setText(tempfile.mkdtemp())  # an optimisation's files, not kept
    fly(_assignments(args.set))
    if args.then:
        fly(_assignments(args.then))
    wait(lambda: not window.previewer.busy())
    for tabs, title in ((window.plots, args.tab), (window.form.tabs, args.form_tab)):
        index = next((i for i in range(tabs.count()) if tabs.tabText(i) == title), 0)
        tabs.setCurrentIndex(index)
    window.view.stability.lateral.setChecked(args.lateral)
    wait(lambda: not window.view.stability.busy())  # the Stability tab's report, when it is shown
    window.run_panel.run_button.setFocus()  # no text cursor in the picture
    for _ in range(10):
        app.processEvents()
        time.sleep(0.05)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    if not window.grab().save(str(args.out)):
        print(f"could not write {args.out}", file=sys.stderr)
        return 1
    print(f"wrote {args.out}")
    window.form._clean = window.form.data()  # no question about unsaved edits on closing
    window.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())

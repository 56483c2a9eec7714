"""Desktop application (PySide6): scenario forms, aerodynamic data, runs in a worker thread,
the command line's figures, file export. Start it with ``tailglide gui [SCENARIO]`` or
:func:`tailglide.gui.app.main`; needs the ``gui`` extra (``pip install "tailglide[gui]"``).

Modules: ``fields`` (what the pydantic models say about each key), ``widgets`` (one editor per
kind of field), ``forms`` (the scenario forms, their debounced validation and undo), ``checks``
(what a run checks, done while editing; no Qt), ``runs`` (the jobs, no Qt), ``worker`` (the
thread), ``preview`` (aerodynamic data and the run's checks while editing), ``canvas`` (matplotlib
in Qt, hidden figures drawn when shown), ``results`` (verdict and tables), ``figures`` (overlays,
campaign summary, optimisation rows; no Qt), ``compare`` (runs compared), ``trajviews`` (the Views
tab), ``view`` (figure tabs and verdict), ``runpanel``, ``export``, ``exporting``, ``filing``
(scenario files, recent files, layout), ``reporting`` (clipboard, stamps, PDF report), ``window``,
``app``.
"""

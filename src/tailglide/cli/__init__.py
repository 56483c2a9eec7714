"""Command line: ``tailglide simulate | aero | stability | sweep | montecarlo | optimize | surrogate | cfd | gui``.

One module per command group, each calling the studies' public API; :mod:`~tailglide.cli.app`
holds the Typer application and the user-error wrapper (one line, exit code 2, no traceback).
"""

from tailglide.cli import cfd_campaign, flight, gui, montecarlo, stability, sweep  # noqa: F401  (register their commands)
from tailglide.cli.app import app, user_errors
from tailglide.cli.cfd import cfd_app
from tailglide.cli.optimize import optimize_command, surrogate_command

app.add_typer(cfd_app, name="cfd",
              help="2-D RANS polars with OpenFOAM (gmsh meshes): run, mesh, mesh-study, fields, campaign, mfk.")
app.command("optimize")(user_errors(optimize_command))
app.command("surrogate")(user_errors(surrogate_command))


def main() -> None:  # pragma: no cover - console entry point
    app()


__all__ = ["app", "main"]

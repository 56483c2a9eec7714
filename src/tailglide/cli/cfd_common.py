"""Helpers of the CFD commands shared by the 2-D (:mod:`tailglide.cli.cfd`) and 3-D
(:mod:`tailglide.cli.cfd3d`) branches: the scenario's shape, the tool check, the points table."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer


def _shape(scenario: Optional[Path]):
    from tailglide.cli.app import scenario_or_default

    sc = scenario_or_default(scenario)
    return sc, sc.shape.tail()


def _require_tools(openfoam: bool = True) -> None:
    from tailglide.cfd.foam import have_gmsh, have_openfoam

    if not have_gmsh():
        raise ImportError('meshing needs gmsh: pip install "tailglide[cfd]"')
    if openfoam and not have_openfoam():
        raise ImportError("simpleFoam/checkMesh not on PATH: install OpenFOAM (bash .ci/cfd-setup)")


def _print_points(results, title: str = "2-D RANS, per unit span on c (total = sum of elements)") -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    for col in ("alpha [deg]", "status", "iter", "CL", "CD", "Cm", "CL per element", "y+ max", "k bounded", "time [s]"):
        table.add_column(col, justify="right")
    for r in sorted(results, key=lambda r: r.alpha_deg):
        els = " / ".join(f"{v['CL']:.4f}" for v in r.elements.values())
        yp = max((v["max"] for v in r.y_plus.values()), default=float("nan"))
        table.add_row(f"{r.alpha_deg:g}", r.status, str(r.iterations), f"{r.CL:.4f}", f"{r.CD:.5f}", f"{r.Cm:.4f}",
                      els, f"{yp:.2f}", str(r.bounded.get("k", 0)), f"{r.wall_time_s:.0f}")
    Console(width=max(120, Console().width)).print(table)
    for line in bounding_notes(results):
        typer.echo(line, err=True)
    for r in results:
        if not r.ok:
            typer.echo(f"alpha = {r.alpha_deg:g} deg: {r.status}: {r.message}", err=True)


def bounding_notes(results) -> list[str]:
    """One line per point whose solver had to bound (clip negative) k or omega: in how many iterations."""
    lines = []
    for r in sorted(results, key=lambda r: r.alpha_deg):
        if r.bounded:
            fields = ", ".join(f"{name} in {n} of {r.iterations}" for name, n in r.bounded.items())
            lines.append(f"note: alpha = {r.alpha_deg:g} deg: the solver bounded negative turbulence values "
                         f"({fields} iterations); see {r.case_dir}/log.simpleFoam")
    return lines

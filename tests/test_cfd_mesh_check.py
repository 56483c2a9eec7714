"""The reference of the built-in model's error table, on finer meshes (docs/data/cfd_mesh_check.csv,
``python scripts/cfd_mesh_check.py``): where the model misses the Cm target at 10 deg, the coarse
RANS it is scored against is mesh-converged to well inside the target, so the misses are the
model's (README, "What limits Cm now").

Reference: the same 2-D RANS (OpenFOAM k-omega SST) on the medium and fine levels of its mesh
study (1.7x and 3x the cells, same first cell). The values are regression values of shipped data;
they change only if the file is made again."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from tailglide.aero.builtin import builtin_aero
from tailglide.aero.sections import section_polar
from tailglide.geometry import DuctedTail

DATA = Path(__file__).resolve().parents[1] / "docs" / "data" / "cfd_mesh_check.csv"
RE = 789739.9446515657


def _rows() -> dict:
    lines = [line for line in DATA.open() if not line.startswith("#")]
    return {(r["case"], float(r["alpha_deg"]), r["level"]): r for r in csv.DictReader(lines)}


ROWS = _rows()
PAIRS = sorted({(k[0], float(ROWS[k]["l1_c"]), float(ROWS[k]["l2_c"])) for k in ROWS if k[0] != "naca0012"})


def test_every_case_converged_on_every_level():
    assert len(ROWS) == 15 and all(r["status"] == "converged" for r in ROWS.values())


@pytest.mark.parametrize("case", [p[0] for p in PAIRS])
def test_the_pairs_moment_and_lift_are_mesh_converged(case):
    """Coarse to fine: Cm within 0.0017 (the target is 0.01), CL within 0.5 %, CD within 4 % (falling)."""
    coarse, fine = ROWS[(case, 10.0, "coarse")], ROWS[(case, 10.0, "fine")]
    assert abs(float(fine["Cm"]) - float(coarse["Cm"])) <= 0.0017
    assert float(fine["CL"]) == pytest.approx(float(coarse["CL"]), rel=0.005)
    assert float(fine["CD"]) == pytest.approx(float(coarse["CD"]), rel=0.04)


@pytest.mark.parametrize("case, l1, l2", PAIRS)
def test_the_coupled_model_misses_the_fine_mesh_as_it_misses_the_coarse(case, l1, l2):
    """The misses stay misses: the coupled model with turbulent sections is off by more than 0.01
    in Cm against the fine level too, with the sign it has against the coarse one."""
    tail = DuctedTail(chord_m=0.2, gap_m=l1 * 0.2, stagger_m=l2 * 0.2)
    table = builtin_aero(tail, span_model="2d", transition="turbulent", coupling="circulation").table
    cm = float(table.coefficients([math.radians(10.0)], [RE])[2][0])
    against = {level: cm - float(ROWS[(case, 10.0, level)]["Cm"]) for level in ("coarse", "fine")}
    assert abs(against["fine"]) > 0.01 and math.copysign(1, against["fine"]) == math.copysign(1, against["coarse"])


def test_the_sections_viscous_moment_is_sst_not_the_mesh():
    """The isolated NACA 0012: SST's cm moves by < 0.0004 from coarse to fine, while the turbulent
    section table (NeuralFoil, forced transition) is 0.005 and 0.010 above it at 8 and 10 deg."""
    polar = section_polar("0012", "turbulent")
    for alpha, gap in ((8.0, 0.005), (10.0, 0.0098)):
        coarse, fine = (float(ROWS[("naca0012", alpha, level)]["Cm"]) for level in ("coarse", "fine"))
        assert abs(fine - coarse) < 0.0004
        cm_table = float(polar.coefficients([math.radians(alpha)], [RE])[2][0])
        assert cm_table - fine == pytest.approx(gap, abs=0.0005)

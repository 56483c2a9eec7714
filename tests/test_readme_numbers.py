"""The numbers the README prints about the built-in model and the baseline flight, pinned at the
precision the README gives them.

These are regression values, not independent references: they change when the built-in model's
physics, the shipped section tables or the default time step change, and then the README must be
updated with them in the same commit. Where an independent reference exists it is named (the sign
of the lift at alpha = 0 of a staggered pair is checked against the shipped 2-D RANS polar).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

import tailglide
from tailglide.aero.builtin import builtin_aero
from tailglide.flight.setup import release_reynolds
from tailglide.geometry import DuctedTail

ROOT = Path(__file__).resolve().parents[1]
C = 0.2
RE = release_reynolds(tailglide.Scenario())  # 60 m/s at 500 m on the 0.2 m chord: 7.9e5


def _at(tail: DuctedTail, mode: str, alpha_deg: float) -> tuple[float, float, float]:
    table = builtin_aero(tail, span_model=mode).table
    return tuple(float(c[0]) for c in table.coefficients([math.radians(alpha_deg)], [RE]))


@pytest.mark.parametrize(("mode", "cl", "cd"), [("3d", 0.4809, 0.0588), ("2d", 1.5796, 0.0229)])
def test_check_point_coefficients(mode, cl, cd):
    """README, "Built-in aerodynamics": the table at the paper's CFD check point (8 deg, 60 m/s,
    500 m, L1 = c, L2 = 0), four decimals."""
    got = _at(DuctedTail(), mode, 8.0)
    assert got[0] == pytest.approx(cl, abs=5e-5)
    assert got[1] == pytest.approx(cd, abs=5e-5)


def test_span_factor_of_the_baseline_box():
    """README: "0.362 for the baseline" (each wing of aspect ratio 1)."""
    aero = builtin_aero(DuctedTail(), span_model="3d")
    assert aero.span_factor == pytest.approx([0.362, 0.362], abs=5e-4)


def _rans_cl_at_zero(path: Path) -> float:
    with open(path) as fh:
        rows = [r for r in csv.DictReader(fh) if float(r["alpha_deg"]) == 0.0]
    return float(rows[0]["CL"])


def test_stagger_sign_of_lift_at_zero_alpha():
    """The paper's optimised shape (L1 = 0.389 c, L2 = -0.848 c: upper trailing edge behind)
    carries negative lift at alpha = 0, with the sign of the shipped OpenFOAM 2-D RANS polar of the
    same shape (docs/data/cfd_polar_optimum.csv, CL(0) = -0.175; an independent method); the
    mirrored stagger gives the opposite sign. README: panel model -0.14 in 2-D, -0.041 in 3-D."""
    rans = _rans_cl_at_zero(ROOT / "docs" / "data" / "cfd_polar_optimum.csv")
    behind = DuctedTail(gap_m=0.389 * C, stagger_m=-0.848 * C)
    ahead = DuctedTail(gap_m=0.389 * C, stagger_m=0.848 * C)
    cl2, cl3 = _at(behind, "2d", 0.0)[0], _at(behind, "3d", 0.0)[0]
    assert rans < -0.1
    assert math.copysign(1.0, cl2) == math.copysign(1.0, rans)
    assert cl2 == pytest.approx(-0.14, abs=5e-3)
    assert cl3 == pytest.approx(-0.041, abs=5e-4)
    assert _at(ahead, "2d", 0.0)[0] == pytest.approx(-cl2, rel=1e-9)


@pytest.mark.parametrize(("mode", "range_m", "height_m"), [("3d", 486.2, 88.7), ("2d", 561.4, 65.1)])
def test_baseline_flight_at_crossing_time(mode, range_m, height_m):
    """README: "Flown, the baseline gives 486.2 m / 88.7 m at T_b in 3-D and 561.4 m / 65.1 m in
    2-D" (and the summary block of the set-up section: T_b 9.997 s, minimum speed 57.79 m/s in 3-D).
    Moved from 485.9 / 88.1 and 560.8 / 63.5 (57.80 m/s) when the interference moment began to be
    taken relative to the isolated section's inviscid moment at the element's own angle (branch
    aero12): the neutral point, hence the default cg, moved."""
    sc = tailglide.load_scenario(ROOT / "examples" / "paper_baseline.toml")
    ds = tailglide.simulate(sc.replace(aero={"span_model": mode}))
    a = ds.attrs
    assert a["range_at_crossing_m"] == pytest.approx(range_m, abs=0.05)
    assert a["height_at_crossing_m"] == pytest.approx(height_m, abs=0.05)
    assert a["crossing_time_s"] == pytest.approx(9.997, abs=5e-4)
    if mode == "3d":
        assert a["min_airspeed_m_s"] == pytest.approx(57.79, abs=5e-3)

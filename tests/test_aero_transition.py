"""Transition as a model input: the turbulent section tables against XFOIL tripped at the leading
edge, the scenario key reaching the model, the isolated limit of the pair's moment, the lift-curve
shape of the baseline against the shipped 2-D RANS polar.

References: ``tests/data/xfoil_naca0012_re8e5.csv`` (XFOIL 6.99, case ``forced``: trips at
x/c = 0.01 and Ncrit 0.1, an independent boundary-layer method), the isolated section polar (for
the far-apart pair) and ``docs/data/cfd_polar_baseline.csv`` (OpenFOAM k-omega SST, fully
turbulent).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

import tailglide
from tailglide.aero import sections
from tailglide.aero.builtin import builtin_aero
from tailglide.aero.sections import section_polar
from tailglide.errors import ScenarioError
from tailglide.geometry import DuctedTail

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).parent / "data"
C = 0.2


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("TAILGLIDE_CACHE_DIR", str(tmp_path))


def _xfoil(case: str) -> dict[str, np.ndarray]:
    with open(DATA / "xfoil_naca0012_re8e5.csv") as f:
        rows = [r for r in csv.DictReader(line for line in f if not line.startswith("#")) if r["case"] == case]
    return {k: np.array([float(r[k]) for r in rows]) for k in ("alpha_deg", "cl", "cd", "cm")}


def test_turbulent_table_matches_tripped_xfoil():
    """NACA 0012 at Re 8e5, 0-10 deg: the turbulent table (NeuralFoil, trips at x/c 0.05) against
    XFOIL turbulent from the leading edge. README: "cl within 1.9 %, cd within 7.5 %, cm within
    0.003" (measured 1.87 %, 7.55 %, 0.0030)."""
    xf = _xfoil("forced")
    keep = xf["alpha_deg"] <= 10.0
    alpha, cl_x, cd_x, cm_x = (xf[k][keep] for k in ("alpha_deg", "cl", "cd", "cm"))
    cl, cd, cm = section_polar("0012", "turbulent").coefficients(np.radians(alpha), np.full(alpha.size, 8e5))
    lifting = alpha >= 1.0
    np.testing.assert_allclose(cl[lifting], cl_x[lifting], rtol=0.019)
    np.testing.assert_allclose(cd, cd_x, rtol=0.076)
    np.testing.assert_allclose(cm, cm_x, atol=0.0031)


def test_turbulent_table_is_a_different_boundary_layer():
    """Tripped near the leading edge the section has about twice the free-transition drag at
    alpha = 0 (XFOIL: 0.01161 against 0.00549) and no laminar kink in the lift curve: the free
    table's slope between 4 and 7 deg is 30 % above its slope at 0-1 deg (transition moving
    forward, XFOIL's x_tr 0.72 -> 0.05), the turbulent one's within 5 % of it."""
    re = np.full(3, 8e5)
    free, turb = section_polar("0012", "free"), section_polar("0012", "turbulent")
    cd0 = [p.coefficients(np.zeros(1), re[:1])[1][0] for p in (free, turb)]
    assert cd0[1] / cd0[0] == pytest.approx(0.01161 / 0.00549, rel=0.1)

    def slopes(polar):
        cl = polar.coefficients(np.radians([0.0, 1.0, 4.0]), re)[0]
        cl7 = polar.coefficients(np.radians([7.0]), re[:1])[0][0]
        return cl[1] - cl[0], (cl7 - cl[2]) / 3.0

    low, mid = slopes(free)
    assert mid / low > 1.3
    low, mid = slopes(turb)
    assert mid / low == pytest.approx(1.0, abs=0.05)


def test_unknown_transition_is_refused():
    with pytest.raises(ValueError, match="transition"):
        section_polar("0012", "laminar")
    with pytest.raises(ValueError, match="transition"):
        builtin_aero(DuctedTail(), transition="laminar")
    with pytest.raises(ScenarioError, match="transition"):
        tailglide.scenario_from_dict({"aero": {"transition": "laminar"}})


def test_shipped_turbulent_file_records_its_trip():
    ds = sections._shipped("turbulent")
    assert ds.attrs["xtr_upper"] == ds.attrs["xtr_lower"] == sections.TURBULENT_XTR
    assert ds.attrs["transition"] == "turbulent"
    assert set(ds["airfoil"].values) == set(sections._shipped("free")["airfoil"].values)


def test_scenario_transition_reaches_the_model():
    """[aero] transition = "turbulent" flies the turbulent table: more drag, a shorter glide."""
    sc = tailglide.load_scenario(ROOT / "examples" / "paper_baseline.toml").replace(
        solver={"output_interval_s": 0.5})
    free = tailglide.simulate(sc)
    turb = tailglide.simulate(sc.replace(aero={"transition": "turbulent"}))
    assert "turbulent transition" in turb.attrs["aero_source"]
    assert turb.attrs["range_at_crossing_m"] < free.attrs["range_at_crossing_m"]


def test_far_apart_pair_moment_tends_to_the_section_moment():
    """2-D mode, L1 = 20 c: each element's own moment about its quarter chord tends to the
    isolated section's viscous moment at the same angle (within 5e-4). Subtracting the isolated
    section's inviscid moment at alpha = 0 instead of at the element's angle would leave its
    inviscid thickness moment (-0.011 cl for NACA 0012, -0.009 at 8 deg) in twice."""
    tail = DuctedTail(gap_m=20 * C)
    for transition in ("free", "turbulent"):
        aero = builtin_aero(tail, span_model="2d", transition=transition, use_cache=False)
        t = aero.table
        j = int(np.argmin(np.abs(t.log10_reynolds - np.log10(8e5))))
        re = 10 ** t.log10_reynolds[j]
        for alpha_deg in (4.0, 8.0):
            i = int(np.argmin(np.abs(t.alpha_rad - math.radians(alpha_deg))))
            a = t.alpha_rad[i]
            cl, cd = aero.element_cl[j, i], aero.element_cd[j, i]
            fx, fz = -math.sin(a) * cl + math.cos(a) * cd, math.cos(a) * cl + math.sin(a) * cd
            r = tail.quarter_chord_points_m() / C
            own = t.cm[j, i] - np.sum(r[:, 1] * fx - r[:, 0] * fz)
            _, _, cm_sec = section_polar("0012", transition).coefficients(aero.element_alpha_eff_rad[j, i],
                                                                            np.full(2, re))
            assert own == pytest.approx(cm_sec.sum(), abs=5e-4), (transition, alpha_deg)


def test_baseline_lift_curve_shape_turbulent():
    """The issue's symptom: RANS CL 0.724 -> 1.424 -> 2.050 at 4 / 8 / 12 deg (nearly constant
    slope). The turbulent built-in model follows it within 3 % at each angle (measured -1.7, -1.6,
    -2.7 %) and its slopes 4-8 and 8-12 deg within 6 % of the RANS slopes (measured -1.6 and
    -5.3 %; the free model's: +26 % and -14 %)."""
    with open(ROOT / "docs" / "data" / "cfd_polar_baseline.csv") as fh:
        rans = {float(r["alpha_deg"]): float(r["CL"]) for r in csv.DictReader(fh)}
    table = builtin_aero(DuctedTail(), span_model="2d", transition="turbulent").table
    re = float(next(iter(csv.DictReader(open(ROOT / "docs" / "data" / "cfd_polar_baseline.csv"))))["reynolds"])
    cl = {a: float(table.coefficients([math.radians(a)], [re])[0][0]) for a in (4.0, 8.0, 12.0)}
    for a in cl:
        assert cl[a] == pytest.approx(rans[a], rel=0.03)
    for lo, hi in ((4.0, 8.0), (8.0, 12.0)):
        assert (cl[hi] - cl[lo]) / (rans[hi] - rans[lo]) == pytest.approx(1.0, abs=0.06)

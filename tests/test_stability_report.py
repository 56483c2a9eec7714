"""The stability report (tailglide.studies.stability) and the README's table of it, number by number
at the README's precision; the physics behind the numbers is tested in test_stability_modes.py and
test_lateral.py."""

from __future__ import annotations

import json

import pytest

from tailglide.config import Scenario
from tailglide.studies.simulate import simulate
from tailglide.studies.stability import stability_report

GLIDER = {"mass": {"cg_z_m": -0.1, "static_margin_c": 0.03}}
OPTIMUM = {"shape": {"l1_c": 0.389, "l2_c": -0.848}}
CAMBERED = {"shape": {"airfoil": "4412"}}


def _r(x, n):
    return round(x, n) + 0.0


def test_readme_baseline_row_and_lateral_derivatives():
    r = stability_report(Scenario(), lateral=True)
    t, sp, ph = r.trim, r.short_period, r.phugoid
    assert (_r(t.alpha_deg, 3), _r(t.speed_m_s, 2), _r(t.flight_path_deg, 2), _r(t.cl, 4)) == (0.0, 124.38, -90.0, 0.0)
    assert _r(t.static_margin_c, 4) == 0.1118
    assert (_r(sp.natural_frequency_rad_s, 2), _r(sp.damping_ratio, 4)) == (37.78, 0.1769)
    assert not ph.oscillatory
    assert sorted(_r(e.real, 5 if abs(e.real) < 0.1 else 4) for e in ph.eigenvalues) == [-0.1471, -0.07704]
    lat = r.lateral
    assert [_r(lat[k], 3) for k in ("CY_beta", "Cl_beta", "Cn_beta", "Cl_p", "Cn_r", "CY_r")] == \
        [-3.928, 0.0, 0.403, -0.286, -1.964, 5.696]
    for k in ("Cn_p", "Cl_r", "CY_p"):
        assert abs(lat[k]) < 1e-9


def test_readme_gliding_variant_row():
    r = stability_report(Scenario().replace(**GLIDER), lateral=True)
    t, sp, ph = r.trim, r.short_period, r.phugoid
    assert (_r(t.alpha_deg, 3), _r(t.speed_m_s, 2), _r(t.flight_path_deg, 2)) == (4.469, 38.83, -8.92)
    assert (_r(t.cl, 4), _r(t.lift_to_drag, 3), _r(t.static_margin_c, 4)) == (0.2752, 6.370, 0.0946)
    assert (_r(sp.natural_frequency_rad_s, 3), _r(sp.damping_ratio, 4)) == (9.337, 0.2040)
    assert (_r(ph.natural_frequency_rad_s, 4), _r(ph.damping_ratio, 4), _r(ph.period_s, 2)) == (0.3764, 0.1413, 16.86)
    lat = r.lateral
    assert (_r(lat["Cl_beta"], 2), _r(lat["Cl_p"], 2), _r(lat["Cn_beta"], 3)) == (-1.96, -2.25, 0.128)
    assert lat["CL"] == pytest.approx(t.cl, rel=0.01)  # the lattice carries the trim's lift


def test_readme_gliding_variant_flights():
    """README: released at its trim the variant covers 377 m and loses 54 m in 10 s; released at
    60 m/s and 8 deg it is at 575 m at T_b."""
    glide = simulate(Scenario().replace(deployment={"speed_m_s": 38.7, "posture_deg": -4.4, "flight_path_deg": -8.9},
                                        **GLIDER))
    assert round(glide.attrs["range_at_crossing_m"]) == 377
    assert round(500.0 - glide.attrs["height_at_crossing_m"]) == 54
    zoom = simulate(Scenario().replace(**GLIDER))
    assert round(zoom.attrs["height_at_crossing_m"]) == 575


def test_readme_optimum_and_cambered_rows():
    r = stability_report(Scenario().replace(**OPTIMUM))
    t, sp, ph = r.trim, r.short_period, r.phugoid
    assert (_r(t.alpha_deg, 3), _r(t.speed_m_s, 2), _r(t.flight_path_deg, 2)) == (-0.899, 72.48, -166.12)
    assert (_r(t.cl, 4), _r(t.lift_to_drag, 3), _r(t.static_margin_c, 4)) == (-0.0776, -4.047, 0.1025)
    assert (_r(sp.natural_frequency_rad_s, 2), _r(sp.damping_ratio, 4)) == (14.64, 0.1865)
    assert (_r(ph.natural_frequency_rad_s, 4), _r(ph.damping_ratio, 4), _r(ph.period_s, 2)) == (0.1827, 0.2488, 35.51)
    c = stability_report(Scenario().replace(**CAMBERED))
    assert c.trim is None and c.short_period is None and c.all_trims_deg == ()
    assert "no trim in the table's angle range -20...30 deg" in c.reason
    assert "-0.0855 to -0.4882" in c.reason


def test_report_json_is_plain_data():
    d = json.loads(json.dumps(stability_report(Scenario()).to_dict()))
    assert d["trim"]["speed_m_s"] == pytest.approx(124.38, abs=0.005)
    assert d["phugoid"]["period_s"] is None  # not oscillatory: inf is written as null
    assert len(d["jacobian"]) == 4 and len(d["short_period"]["eigenvalues"][0]) == 2


def test_readme_aft_cg_shows_the_unstable_equilibrium():
    """README: with the cg 0.1 c behind the neutral point the report shows the unstable equilibrium
    at alpha = 0 and its short-period divergence, doubling in 0.021 s."""
    r = stability_report(Scenario().replace(mass={"static_margin_c": -0.1}))
    assert r.all_trims_deg == ((r.trim.alpha_deg, False),) and "no statically stable trim" in r.reason
    assert r.trim.cm_alpha_per_rad > 0 and not r.short_period.stable
    assert round(r.short_period.time_to_double_s, 3) == 0.021


def test_user_table_without_a_zero_of_cm_has_no_trim(tmp_path):
    """A user's table over -5...5 deg whose Cm stays negative: the report says there is no trim in
    that range (and does not extrapolate beyond it)."""
    rows = ["alpha_deg,CL,CD,Cm"] + [f"{a},{0.07 * a:.4f},0.02,{-0.1 - 0.005 * a:.4f}" for a in range(-5, 6)]
    table = tmp_path / "t.csv"
    table.write_text("\n".join(rows) + "\n")
    sc = Scenario().replace(aero={"source": "table", "table": str(table), "cmq_per_rad": -1.0})
    r = stability_report(sc)
    assert r.trim is None and r.table_alpha_range_deg == pytest.approx((-5.0, 5.0))
    assert "no trim in the table's angle range -5...5 deg" in r.reason


def test_the_note_names_the_kind_of_steady_state():
    assert "vertical dive" in stability_report(Scenario()).reason
    assert "inverted" in stability_report(Scenario().replace(**OPTIMUM)).reason
    assert stability_report(Scenario().replace(**GLIDER)).reason == "stable steady glide found"

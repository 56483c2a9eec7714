"""JSBSim (PyPI ``jsbsim``, an independent 6-DOF flight-dynamics code) flying the tail that
:mod:`tailglide.flight.jsbsim_model` writes, against tailglide's 3-DOF integrator over 10 s.

Both fly the same table (JSBSim's 2-D tables are bilinear and clamped like ours), the same air
(our atmosphere table written into the file; JSBSim's own is not used), the same mass properties
and cg; JSBSim adds the moment arm of the aerodynamic force from the table's reference point to
the cg itself and turns lift and drag from its own wind axes. The planet is a non-rotating sphere
of radius 1e10 m (JSBSim has no flat Earth). JSBSim integrates with Adams-Bashforth 4 in all four
integrators; tailglide with RK4, both at 1 ms. What is left is JSBSim's: its multistep start (the
derivative history starts filled with the first derivative, so the first steps are Euler-like), a
difference that falls as dt^2 down to a floor of a few 1e-5 m in position, the rounding of a
position integrated 1e10 m from the planet's centre; and the planet's curvature and gravity
variation, below 1e-5 m (all checked below).
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from tailglide.aero.table import AeroTable
from tailglide.atmosphere import AtmosphereTable, standard_atmosphere
from tailglide.config.scenario import Scenario
from tailglide.flight import jsbsim_model as jm
from tailglide.flight.dynamics import FlightModel
from tailglide.flight.integrate import integrate_batch
from tailglide.flight.setup import prepare, release_reynolds

jsbsim = pytest.importorskip("jsbsim", minversion="1.3.3")

T_END_S = 10.0
OUTPUT_S = 0.05
DT_S = 1e-3
#: The tolerances of the comparison over 10 s: position [m], angles [rad], speed [m/s].
POSITION_TOL_M, ANGLE_TOL_RAD, SPEED_TOL_M_S = 1e-2, 2e-5, 1e-4

CASES = {
    "baseline": {},
    "gliding": {"mass": {"cg_z_m": -0.1, "static_margin_c": 0.03}},
    "pitch-rate": {"deployment": {"pitch_rate_deg_s": 120.0}},
}
#: The README's numbers (validation section): largest position difference over 10 s [mm].
README_POSITION_MM = {"baseline": "0.1", "gliding": "0.1", "pitch-rate": "0.2"}
README_FLOOR_MM = "0.04"      # baseline, AB4 at 0.5 ms [mm]
README_DEFAULT_CM = "16"      # baseline, JSBSim's default integrators at 1 ms [cm]
README_CURVATURE_MM = "0.008"  # baseline, the 1e10 m planet's curvature and gravity variation [mm]
README_DENSITY_OFFSET = "8e-06"  # JSBSim's own atmosphere against ICAO 1993 (not flown)


_NAMES = itertools.count()


def _scenario(case: str) -> Scenario:
    return Scenario().replace(solver={"dt_s": DT_S, "t_end_s": T_END_S}, **CASES[case])


@pytest.fixture(scope="module")
def setups():
    return {case: prepare(_scenario(case)) for case in CASES}


def fly_tailglide(setup) -> dict[str, np.ndarray]:
    res = integrate_batch(setup.model, setup.initial_state[None], t_end_s=T_END_S, dt_s=setup.dt_s,
                          output_interval_s=OUTPUT_S)
    u, w, q, theta, x, h = res.states[0].T
    return {"t": res.time_s, "x": x, "h": h, "theta": theta, "alpha": np.arctan2(w, u), "speed": np.hypot(u, w), "q": q}


def fly_jsbsim(setup, tmp_path, *, dt_s: float = DT_S, integrator: int | None = jm.ADAMS_BASHFORTH_4,
               cmq_per_rad: float | None = None, radius_m: float = jm.DEFAULT_PLANET_RADIUS_M,
               wind_m_s: float = 0.0) -> dict:
    """The same flight in JSBSim: the file written, the initial state set, ``T_END_S`` flown at
    ``dt_s`` with ``integrator`` in all four integrators (None: JSBSim's defaults)."""
    sc = setup.scenario
    table = setup.table if cmq_per_rad is None else setup.table.with_pitch_damping(cmq_per_rad)
    h0 = sc.deployment.altitude_m
    xml = jm.fdm_xml(table, AtmosphereTable.standard(), mass_kg=sc.mass.mass_kg, iy_kg_m2=setup.iy_kg_m2,
                     cg_m=setup.cg_m, gravity_m_s2=sc.environment.gravity_m_s2, span_m=sc.shape.span_m,
                     planet_radius_m=radius_m, gravity_height_m=h0, heights_m=(0.0, h0 + 1000.0))
    name = f"tail{next(_NAMES)}"
    jm.write_aircraft(tmp_path, xml, name)
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.set_aircraft_path(str(tmp_path))
    assert fdm.load_model(name)
    for key, value in jm.initial_conditions(setup.initial_state, wind_m_s=wind_m_s).items():
        fdm[key] = value
    fdm.set_dt(dt_s)
    if integrator is not None:
        for prop in jm.INTEGRATOR_PROPERTIES:
            fdm[prop] = integrator
    assert fdm.run_ic()
    assert fdm["atmosphere/wind-north-fps"] * jm.FT_M == pytest.approx(wind_m_s, abs=1e-12)
    every = int(round(OUTPUT_S / dt_s))
    rows = []
    for step in range(int(round(T_END_S / dt_s)) + 1):
        if step % every == 0:
            rows.append([fdm["simulation/sim-time-sec"], fdm["position/ecef-z-ft"] * jm.FT_M,
                         fdm["position/h-sl-meters"], fdm["attitude/theta-rad"], fdm["aero/alpha-rad"],
                         fdm["velocities/vt-fps"] * jm.FT_M, fdm["velocities/q-rad_sec"],
                         fdm[jm.AERO_PREFIX + "density-kg_m3"],
                         fdm["atmosphere/rho-slugs_ft3"] * jm.SLUG_KG / jm.FT_M**3])
        if step < T_END_S / dt_s - 0.5:
            fdm.run()
    a = np.array(rows)
    return dict(zip(("t", "x", "h", "theta", "alpha", "speed", "q", "rho", "rho_jsbsim"), a.T))


def differences(a: dict, b: dict) -> dict[str, float]:
    """Largest absolute differences over the flight: position (x and h) [m], theta and alpha [rad],
    speed [m/s]."""
    assert np.allclose(a["t"], b["t"], rtol=0, atol=1e-9)
    pos = max(np.max(np.abs(a["x"] - b["x"])), np.max(np.abs(a["h"] - b["h"])))
    return {"position": float(pos), "theta": float(np.max(np.abs(a["theta"] - b["theta"]))),
            "alpha": float(np.max(np.abs(a["alpha"] - b["alpha"]))),
            "speed": float(np.max(np.abs(a["speed"] - b["speed"])))}


@pytest.mark.parametrize("case", list(CASES))
def test_jsbsim_flies_the_same_trajectory(case, setups, tmp_path):
    """Reference: JSBSim 1.3 (Adams-Bashforth 4, 1 ms) against tailglide's RK4 (1 ms) over 10 s:
    within 1 cm in x and h, 2e-5 rad in theta and alpha, 1e-4 m/s in speed."""
    setup = setups[case]
    d = differences(fly_tailglide(setup), fly_jsbsim(setup, tmp_path))
    assert d["position"] < POSITION_TOL_M, d
    assert d["theta"] < ANGLE_TOL_RAD and d["alpha"] < ANGLE_TOL_RAD, d
    assert d["speed"] < SPEED_TOL_M_S, d
    assert f"{d['position'] * 1e3:.1f}" == README_POSITION_MM[case], d


def test_a_single_reynolds_table(setups, tmp_path):
    """A table of one Reynolds number (a 1-D JSBSim table on alpha): the baseline's row nearest the
    release Reynolds number, flown by both, within the same tolerances."""
    setup = setups["baseline"]
    t = setup.table
    j = int(np.argmin(np.abs(t.log10_reynolds - math.log10(release_reynolds(setup.scenario)))))
    table = AeroTable(t.alpha_rad, t.log10_reynolds[j:j + 1], t.cl[j], t.cd[j], t.cm[j], t.cmq_per_rad,
                      t.reference_area_m2, t.reference_chord_m, t.moment_reference_m, "one Reynolds number")
    sc = setup.scenario
    model = FlightModel.build(table, AtmosphereTable.standard(), mass_kg=sc.mass.mass_kg, iy_kg_m2=setup.iy_kg_m2,
                              cg_m=setup.cg_m, gravity_m_s2=sc.environment.gravity_m_s2)
    single = dataclasses.replace(setup, table=table, model=model)
    d = differences(fly_tailglide(single), fly_jsbsim(single, tmp_path))
    assert d["position"] < POSITION_TOL_M and d["theta"] < ANGLE_TOL_RAD and d["speed"] < SPEED_TOL_M_S, d
    assert "log10-re" not in jm.fdm_xml(table, AtmosphereTable.standard(), mass_kg=1.0, iy_kg_m2=0.02,
                                        cg_m=(0.0, 0.0), gravity_m_s2=9.8, span_m=0.2).split("<axis")[1]


def test_the_comparison_sees_the_damping_and_the_arms(setups, tmp_path):
    """The comparison can fail: JSBSim without the pitch damping is metres away (the release
    oscillation of every case is damped by it), and the cases put the cg ahead of (0.16 c) and
    below (0.5 c) the moment reference point, so JSBSim's own r x F is flown."""
    setup = setups["pitch-rate"]
    assert differences(fly_tailglide(setup), fly_jsbsim(setup, tmp_path, cmq_per_rad=0.0))["position"] > 1.0
    ref = setups["baseline"].table.moment_reference_m
    assert ref[0] - setups["baseline"].cg_m[0] > 0.03 and ref[1] - setups["gliding"].cg_m[1] == pytest.approx(0.1)


def test_what_is_left_is_jsbsims_integration(setups, tmp_path):
    """Step convergence of the difference. With Adams-Bashforth 4 the angle difference falls as
    dt^2 (JSBSim starts its multistep history filled with the first derivative: the first steps
    are Euler-like, a second-order global error), and the position difference reaches a floor of a
    few 1e-5 m (rounding of the position integrated 1e10 m from the planet's centre). JSBSim's
    default integrators (rectangular Euler in attitude and pitch rate) are first order: 16 cm at
    1 ms."""
    setup = setups["baseline"]
    ours = fly_tailglide(setup)
    ab4 = {dt: differences(ours, fly_jsbsim(setup, tmp_path, dt_s=dt)) for dt in (2e-3, 1e-3, 5e-4)}
    for coarse, fine in ((2e-3, 1e-3), (1e-3, 5e-4)):
        assert 3.6 < ab4[coarse]["theta"] / ab4[fine]["theta"] < 4.4, ab4
    assert f"{ab4[5e-4]['position'] * 1e3:.2f}" == README_FLOOR_MM, ab4
    default = {dt: differences(ours, fly_jsbsim(setup, tmp_path, dt_s=dt, integrator=None)) for dt in (1e-3, 5e-4)}
    assert 1.8 < default[1e-3]["position"] / default[5e-4]["position"] < 2.2, default
    assert f"{default[1e-3]['position'] * 1e2:.0f}" == README_DEFAULT_CM, default


def test_the_planet_is_flat_to_below_a_millimetre(setups, tmp_path):
    """The curvature and the gravity variation of the 1e10 m planet: the JSBSim flight moves by
    exactly 1/R (flights at R = 1e7, 1e8, 1e9 m differ in the ratio 10 to 0.1 %), so at 1e10 m it
    is d(1e8, 1e9) / 90, below 1e-5 m; gravity at the release height is g to 1e-12."""
    setup = setups["baseline"]
    flights = {r: fly_jsbsim(setup, tmp_path, radius_m=r) for r in (1e7, 1e8, 1e9)}
    d1 = differences(flights[1e7], flights[1e8])["position"]
    d2 = differences(flights[1e8], flights[1e9])["position"]
    assert d1 / d2 == pytest.approx(10.0, rel=1e-3)
    residual = d2 / 90.0
    assert residual < 1e-3
    assert f"{residual * 1e3:.3f}" == README_CURVATURE_MM, residual
    fdm = _loaded(setup, tmp_path)
    assert fdm["accelerations/gravity-ft_sec2"] * jm.FT_M == pytest.approx(setup.scenario.environment.gravity_m_s2,
                                                                          rel=1e-12)


def test_a_steady_wind_is_a_change_of_frame(setups, tmp_path):
    """Galilean invariance (the reference for the file's use of air-relative speed, angle of
    attack and pitch rate, which a wind comparison needs): in a uniform steady 10 m/s headwind
    JSBSim flies the calm flight shifted by W t, to 1e-5 m, 1e-7 rad and 1e-5 m/s."""
    setup = setups["baseline"]
    calm, windy = fly_jsbsim(setup, tmp_path), fly_jsbsim(setup, tmp_path, wind_m_s=-10.0)
    assert np.max(np.abs(windy["x"] - (-10.0) * windy["t"] - calm["x"])) < 1e-5
    assert np.max(np.abs(windy["h"] - calm["h"])) < 1e-5
    for key in ("theta", "alpha"):
        assert np.max(np.abs(windy[key] - calm[key])) < 1e-7, key
    assert np.max(np.abs(windy["speed"] - calm["speed"])) < 1e-5
    assert np.max(np.abs(windy["x"] - calm["x"])) > 99.0  # the wind did blow


def test_both_fly_the_same_air(setups, tmp_path):
    """The density JSBSim flies is our table's at JSBSim's height (1e-12); JSBSim's own standard
    atmosphere, not used, is 8e-6 denser than the ICAO 1993 table of ``ambiance`` along the flight
    (the difference the file avoids)."""
    setup = setups["gliding"]
    flight = fly_jsbsim(setup, tmp_path)
    ours = AtmosphereTable.standard().density(flight["h"])
    np.testing.assert_allclose(flight["rho"], ours, rtol=1e-12)
    ratio = flight["rho_jsbsim"] / standard_atmosphere(flight["h"]).density_kg_m3 - 1.0
    assert np.all((ratio > 7.5e-6) & (ratio < 8.5e-6)), ratio
    assert f"{np.mean(ratio):.0e}" == README_DENSITY_OFFSET


def _loaded(setup, tmp_path):
    sc = setup.scenario
    xml = jm.fdm_xml(setup.table, AtmosphereTable.standard(), mass_kg=sc.mass.mass_kg, iy_kg_m2=setup.iy_kg_m2,
                     cg_m=setup.cg_m, gravity_m_s2=sc.environment.gravity_m_s2, span_m=sc.shape.span_m,
                     gravity_height_m=sc.deployment.altitude_m)
    jm.write_aircraft(tmp_path, xml, "loaded")
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.set_aircraft_path(str(tmp_path))
    assert fdm.load_model("loaded")
    for key, value in jm.initial_conditions(setup.initial_state).items():
        fdm[key] = value
    assert fdm.run_ic()
    return fdm


def test_the_file_holds_the_mass_properties_and_metrics(setups, tmp_path):
    """JSBSim reads back what was written, in its units: mass, I_yy, cg, S, c (exact conversions)."""
    setup = setups["gliding"]
    fdm = _loaded(setup, tmp_path)
    assert fdm["inertia/mass-slugs"] * jm.SLUG_KG == pytest.approx(setup.scenario.mass.mass_kg, rel=1e-12)
    assert fdm["inertia/iyy-slugs_ft2"] * jm.SLUG_KG * jm.FT_M**2 == pytest.approx(setup.iy_kg_m2, rel=1e-12)
    assert fdm["inertia/cg-x-in"] * jm.IN_M == pytest.approx(setup.cg_m[0], rel=1e-12)
    assert fdm["inertia/cg-z-in"] * jm.IN_M == pytest.approx(setup.cg_m[1], rel=1e-12)
    assert fdm["metrics/Sw-sqft"] * jm.FT_M**2 == pytest.approx(setup.table.reference_area_m2, rel=1e-12)
    assert fdm["metrics/cbarw-ft"] * jm.FT_M == pytest.approx(setup.table.reference_chord_m, rel=1e-12)


def test_writer_refuses_bad_inputs(setups):
    setup = setups["baseline"]
    kwargs = dict(mass_kg=1.0, iy_kg_m2=0.02, cg_m=(0.0, 0.0), gravity_m_s2=9.8, span_m=0.2)
    with pytest.raises(ValueError, match="mass_kg"):
        jm.fdm_xml(setup.table, AtmosphereTable.standard(), **{**kwargs, "mass_kg": 0.0})
    with pytest.raises(ValueError, match="ixz_kg_m2"):
        jm.fdm_xml(setup.table, AtmosphereTable.standard(), **kwargs, ixz_kg_m2=1.0)
    with pytest.raises(ValueError, match="name = "):
        jm.write_aircraft(".", "<fdm/>", "../up")
    with pytest.raises(ValueError, match="x = "):
        jm.initial_conditions([60.0, 0.0, 0.0, 0.0, 1.0, 500.0])

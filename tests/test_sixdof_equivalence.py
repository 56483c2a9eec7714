"""The 6-DOF model reproduces the 3-DOF model in the symmetric case (issue 16: 1e-9).

Reference: the 3-DOF integrator (tailglide.flight.integrate), a second code for the same equations
in the plane. With no sideslip, no wind and wings level, every lateral term of the 6-DOF
right-hand side vanishes and its attitude step is the 3-DOF step on theta, so the two flights
agree in every common state to 1e-9 relative (to the largest |value| of the state over the flight)
at T_b and on the output grid: with and without process noise and coefficient/density deviations,
on the baseline (a near-ballistic fall) and on a gliding variant (cg_z = -0.1 m, static margin
0.03 c), with the scenario's lattice derivatives switched on."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tailglide.config.scenario import Scenario
from tailglide.flight.integrate import integrate_batch
from tailglide.flight.integrate6 import integrate_batch6
from tailglide.flight.setup6 import prepare6

TOL = 1e-9
GLIDING = {"mass": {"cg_z_m": -0.1, "static_margin_c": 0.03}}
# (3-DOF index, 6-DOF index) of the common states u, w, q, x, h
COMMON = {"u": (0, 3), "w": (1, 5), "q": (2, 11), "x": (4, 0), "h": (5, 2)}


@pytest.fixture(scope="module", params=["baseline", "gliding"])
def setup6(request):
    sc = Scenario(name=request.param, dynamics={"model": "6dof"})
    if request.param == "gliding":
        sc = sc.replace(**GLIDING)
    return prepare6(sc)


def _fly_both(s6, *, deviations: bool):
    base, sc = s6.base, s6.scenario
    n = 3
    kw = dict(t_end_s=sc.t_end_s, dt_s=base.dt_s, output_interval_s=0.05)
    if deviations:
        kw["factors"] = np.array([[1.0, 1.0, 1.0, 0.0], [1.04, 0.95, 1.03, 2.0], [0.97, 1.06, 0.96, -1.5]])
        kw["noise_sigma_m_s_sqrt_s"] = (0.1, 0.15)
        kw["noise_keys"] = np.array([11, 2**63 + 5, 987654321], dtype=np.uint64)
    r3 = integrate_batch(base.model, np.repeat(base.initial_state[None], n, 0), **kw)
    r6 = integrate_batch6(s6.model, np.repeat(s6.initial_state[None], n, 0), **kw)
    return r3, r6


@pytest.mark.parametrize("deviations", [False, True], ids=["nominal", "noise+deviations"])
def test_symmetric_six_dof_equals_three_dof(setup6, deviations):
    r3, r6 = _fly_both(setup6, deviations=deviations)
    assert np.array_equal(r3.time_s, r6.time_s)
    assert np.array_equal(r3.status, r6.status)
    assert r6.stop_time_s == pytest.approx(r3.stop_time_s, rel=TOL)
    for name, (i3, i6) in COMMON.items():
        a, b = r3.states[:, :, i3], r6.states[:, :, i6]
        scale = np.nanmax(np.abs(a))
        assert np.array_equal(np.isnan(a), np.isnan(b)), name
        assert np.nanmax(np.abs(a - b)) <= TOL * scale, name
        assert np.max(np.abs(r3.final_states[:, i3] - r6.final_states[:, i6])) <= TOL * scale, name
    # pitch: the quaternion is (cos theta/2, 0, sin theta/2, 0)
    for states3, states6 in ((r3.states, r6.states), (r3.final_states[:, None], r6.final_states[:, None])):
        theta, q = states3[..., 3], states6[..., 6:10]
        ok = ~np.isnan(theta)
        assert np.max(np.abs(np.sin(theta) - 2 * q[..., 0] * q[..., 2])[ok]) <= TOL
        assert np.max(np.abs(np.cos(theta) - (q[..., 0] ** 2 - q[..., 2] ** 2))[ok]) <= TOL
        # and nothing lateral: y, v, q1, q3, p, r stay exactly 0
        assert np.all(states6[..., [1, 4, 7, 9, 10, 12]][ok] == 0.0)
    assert r6.alpha_max_rad == pytest.approx(r3.alpha_max_rad, rel=TOL)


def test_the_gliding_variant_glides_and_the_baseline_falls(setup6):
    """Guard that the two cases differ as intended: the variant trims at a lifting glide, the
    baseline at zero lift (so the equivalence covers both a lifting and a ballistic flight)."""
    basis = setup6.lateral_basis
    cl = float(basis.split("CL = ")[1].split(" ")[0])
    if setup6.scenario.name == "gliding":
        assert cl > 0.05
    else:
        assert abs(cl) < 1e-3


def test_simulate_six_dof_matches_simulate_three_dof_at_the_same_step():
    """Through the public entry (tailglide.simulate, a scenario with dynamics.model = "6dof" and the
    3-DOF step given): the trajectory file's common variables agree to 1e-9 and the eq 5 verdict is
    the same; the 6-DOF file adds y, v, p, r, phi, psi, beta with units and zero drift."""
    import tailglide

    sc3 = Scenario(name="eq").replace(**GLIDING)
    ds3 = tailglide.simulate(sc3)
    sc6 = sc3.replace(dynamics={"model": "6dof"}, solver={"dt_s": float(ds3.attrs["dt_s"])})
    sc3 = sc3.replace(solver={"dt_s": float(ds3.attrs["dt_s"])})
    ds3, ds6 = tailglide.simulate(sc3), tailglide.simulate(sc6)
    for name in ("x", "h", "u", "w", "q", "alpha", "airspeed", "CL", "CD", "Cm", "vx", "vz", "gamma"):
        a, b = ds3[name].values, ds6[name].values
        assert np.nanmax(np.abs(a - b)) <= TOL * max(np.nanmax(np.abs(a)), 1e-300), name
    for key in ("range_at_crossing_m", "height_at_crossing_m"):
        assert ds6.attrs[key] == pytest.approx(ds3.attrs[key], rel=TOL)
    for key in ("mission_success", "above_ground", "inside_chord", "below_release"):
        assert ds6.attrs[key] == ds3.attrs[key]
    for name, units in (("y", "m"), ("v", "m s-1"), ("p", "rad s-1"), ("r", "rad s-1"), ("phi", "rad"),
                        ("psi", "rad"), ("beta", "rad")):
        assert ds6[name].attrs["units"] == units
        assert np.nanmax(np.abs(ds6[name].values)) == 0.0
    assert ds6.attrs["drift_at_crossing_m"] == 0.0
    assert math.isfinite(ds6.attrs["ix_kg_m2"]) and ds6.attrs["iy_kg_m2"] == ds3.attrs["iy_kg_m2"]

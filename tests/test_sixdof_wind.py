"""The 6-DOF model in wind (issue 16 item 4): the symmetric flight in a head/tail wind equals the
3-DOF flight in the same wind, Galilean invariance in a uniform crosswind, a crosswind release
weathervaning into the wind against SciPy on the same right-hand side, and the simulate Dataset."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tailglide import Scenario
from tailglide.flight.dynamics6 import derivatives6, euler_from_quaternion
from tailglide.flight.integrate import integrate_batch
from tailglide.flight.integrate6 import _air_body, integrate_batch6
from tailglide.flight.setup6 import prepare6
from tailglide.studies.simulate import simulate
from tailglide.wind import Gust, SteadyWind, WindField

TOL = 1e-9
COMMON = {"u": (0, 3), "w": (1, 5), "q": (2, 11), "x": (4, 0), "h": (5, 2)}
KEYS = np.array([7, 2**63 + 11, 123456789], dtype=np.uint64)


@pytest.fixture(scope="module")
def s6():
    return prepare6(Scenario(dynamics={"model": "6dof"}))


def _along_track_winds():
    """Head and tail winds along the track: uniform, power law with turbulence, and a vertical gust."""
    heading = math.radians(30.0)
    head = SteadyWind(speed_m_s=7.0, direction_rad=heading)  # from ahead
    tail = SteadyWind(profile="power", speed_m_s=5.0, direction_rad=heading + math.pi, reference_height_m=10.0,
                      exponent=0.143, floor_height_m=2.0)
    return {
        "headwind": WindField.build(head, heading_rad=heading),
        "tailwind+turbulence": WindField.build(tail, heading_rad=heading, w20_m_s=15.4),
        "headwind+gust": WindField.build(head, heading_rad=heading, gust=Gust(4.0, 40.0, 2.0, speed_m_s=60.0)),
    }


@pytest.mark.parametrize("name", list(_along_track_winds()))
def test_symmetric_flight_in_along_track_wind_equals_three_dof(s6, name):
    """Reference: the 3-DOF integrator in the same wind (the same steady profile, the same gust and
    the same turbulence streams of the same keys). v_g is switched off in the 6-DOF flight
    (``lateral_turbulence=False``: v_g = 0, so the flight stays in its plane); u_g and w_g come
    from streams that do not depend on v_g. Agreement to 1e-9 relative, as in still air."""
    wind = _along_track_winds()[name]
    base, sc = s6.base, s6.scenario
    n = KEYS.size
    kw = dict(t_end_s=sc.t_end_s, dt_s=base.dt_s, output_interval_s=0.05, noise_keys=KEYS, wind=wind,
              wind_factors=np.array([[1.0, 0.0], [0.8, 0.0], [1.3, 0.0]]), record_wind=True)
    r3 = integrate_batch(base.model, np.repeat(base.initial_state[None], n, 0), **kw)
    r6 = integrate_batch6(s6.model, np.repeat(s6.initial_state[None], n, 0), lateral_turbulence=False, **kw)
    assert np.array_equal(r3.status, r6.status)
    np.testing.assert_allclose(r6.stop_time_s, r3.stop_time_s, rtol=TOL)
    moved = 0.0
    calm = integrate_batch(base.model, base.initial_state[None], t_end_s=sc.t_end_s, dt_s=base.dt_s,
                           output_interval_s=0.05)
    for key, (i3, i6) in COMMON.items():
        a, b = r3.states[:, :, i3], r6.states[:, :, i6]
        scale = np.nanmax(np.abs(a))
        assert np.array_equal(np.isnan(a), np.isnan(b)), key
        assert np.nanmax(np.abs(a - b)) <= TOL * scale, key
        assert np.max(np.abs(r3.final_states[:, i3] - r6.final_states[:, i6])) <= TOL * scale, key
        moved = max(moved, float(np.nanmax(np.abs(a[0] - calm.states[0, :, i3]))))
    assert moved > 1.0  # the wind matters: the flights are not the calm one
    ok = ~np.isnan(r3.wind_m_s)
    assert np.max(np.abs(r3.wind_m_s - r6.wind_m_s)[ok]) <= TOL * np.max(np.abs(r3.wind_m_s[ok]))
    # y, v, p, r stay at rounding level (a wind from 30 + 180 deg has a crosswind of 5 sin(pi) ~ 6e-16 m/s)
    assert np.max(np.abs(r6.states[..., [1, 4, 10, 12]][~np.isnan(r6.states[..., 0])])) <= TOL
    np.testing.assert_allclose(r6.alpha_max_rad, r3.alpha_max_rad, rtol=TOL)


def test_lateral_turbulence_makes_the_flight_three_dimensional(s6):
    """With v_g (the default) the same turbulent flight leaves its plane; u_g, w_g at release are
    the plane flight's (the v_g stream is a separate one)."""
    wind = _along_track_winds()["tailwind+turbulence"]
    sc = s6.scenario
    kw = dict(t_end_s=sc.t_end_s, dt_s=s6.dt_s, output_interval_s=0.05, noise_keys=KEYS[:1], wind=wind,
              record_wind=True)
    plane = integrate_batch6(s6.model, s6.initial_state[None], lateral_turbulence=False, **kw)
    full = integrate_batch6(s6.model, s6.initial_state[None], **kw)
    assert np.nanmax(np.abs(plane.wind_m_s[0, :, 1])) < 1e-12  # the steady crosswind 5 sin(pi) only
    assert np.nanstd(full.wind_m_s[0, :, 1]) > 0.1
    np.testing.assert_array_equal(full.wind_m_s[0, 0, [0, 2]], plane.wind_m_s[0, 0, [0, 2]])
    assert np.nanmax(np.abs(full.states[0, :, 1])) > 0.1  # lateral drift from v_g


def test_uniform_crosswind_is_a_galilean_shift(s6):
    """Galilean invariance: in a uniform wind (here 6 m/s from 330 deg on a 30 deg track: 5.2 m/s
    across it to the right and a 3 m/s headwind) released relative to the air, the flight relative to the air is the
    calm one: the same body velocity relative to the air, attitude, rates and h, and the ground
    track (x, y) shifted by W t (to 1e-9). As in the 3-DOF test the discrete RK4 map is invariant
    only up to its truncation error (the body-axis wind turns with the attitude), so the step is
    1/10 of the default."""
    dt = s6.dt_s / 10
    kw = dict(t_end_s=s6.scenario.t_end_s, dt_s=dt, output_interval_s=0.05)
    heading = math.radians(30.0)
    wind = WindField.build(SteadyWind(speed_m_s=6.0, direction_rad=math.radians(330.0)), heading_rad=heading)
    still = integrate_batch6(s6.model, s6.initial_state[None], **kw)
    windy = integrate_batch6(s6.model, s6.initial_state[None], wind=wind, record_wind=True, **kw)
    wx, wy, wh = windy.wind_m_s[0, 0]
    assert wh == 0.0 and wx == pytest.approx(-3.0, abs=1e-12) and wy == pytest.approx(3.0 * math.sqrt(3.0), abs=1e-12)
    t, s, w = still.time_s, still.states[0], windy.states[0]

    air = np.array([_air_body(q, *uvw, wx, wy, wh) for q, uvw in zip(w[:, 6:10], w[:, 3:6])])
    np.testing.assert_allclose(air, s[:, 3:6], rtol=0, atol=TOL * 60)
    np.testing.assert_allclose(w[:, 6:], s[:, 6:], rtol=0, atol=TOL)
    np.testing.assert_allclose(w[:, 2], s[:, 2], rtol=0, atol=TOL * 500)
    np.testing.assert_allclose(w[:, 0], s[:, 0] + wx * t, rtol=0, atol=TOL * 500)
    np.testing.assert_allclose(w[:, 1], s[:, 1] + wy * t, rtol=0, atol=TOL * 500)
    assert np.nanmax(np.abs(w[:, 1])) > 40.0


def test_crosswind_release_weathervanes_into_the_wind(s6):
    """A tail released along its track (no sideslip over the ground) into a 5 m/s wind from the
    right (from 90 deg on a track of 0 deg) meets the air at beta0 = atan(5 / 60) and turns its nose
    to the right, into the wind, until the sideslip has gone (directional stability Cn_beta > 0 of
    the side plates). Reference: SciPy's DOP853 on the same right-hand side
    (:func:`~tailglide.flight.dynamics6.derivatives6`) with the quaternion kinematics
    dq/dt = q (x) (0, p, q, r) / 2 integrated directly (not on the rotation group), at rtol 1e-13,
    atol 1e-12: converged to 3e-8 (against max_step = dt/8 and dt/16 at rtol 1e-13 and 1e-12).
    At rtol 1e-10 the reference's own error was 3-5e-6, the size of the quarter step's, and its
    adaptive steps followed 1e-15 changes of the table (a cache written by earlier code): that was
    the order dependence the test once showed (4.9e-6 alone, 6.3e-6 late in the suite). RK4 at the
    default step (7.6 ms) agrees to 3.1e-4 (m, m/s, rad; largest in w and q, the near-ballistic
    pitch over the table's linear interpolation), at a quarter of it to 4.85e-6: the error is the
    step's and falls with it (64-fold here)."""
    assert s6.lateral["Cn_beta"] > 0
    wind = WindField.build(SteadyWind(speed_m_s=5.0, direction_rad=math.radians(90.0)), heading_rad=0.0)
    y0 = s6.initial_state.copy()
    y0[4] = 5.0  # relative to the air: the air comes from the right; over the ground v = 0
    t_end = 3.0
    r = integrate_batch6(s6.model, y0[None], t_end_s=t_end, dt_s=s6.dt_s / 4, output_interval_s=0.01, wind=wind)
    coarse = integrate_batch6(s6.model, y0[None], t_end_s=t_end, dt_s=s6.dt_s, output_interval_s=0.01, wind=wind)
    start = r.states[0, 0]
    assert abs(start[4]) < 1e-12  # the kernel added the wind: no velocity across the track at release
    args = s6.model.kernel_args

    def rhs(t, y):
        q0, q1, q2, q3 = y[6:10] / np.linalg.norm(y[6:10])
        du, dv, dw, dp, dq, dr, dx, dy, dh = derivatives6(y[3], y[4], y[5], y[10], y[11], y[12], y[2], q0, q1, q2,
                                                          q3, *args, 1.0, 1.0, 1.0, 0.0, 0.0, -5.0, 0.0)
        p, q, rr = y[10], y[11], y[12]
        dq0 = 0.5 * (-q1 * p - q2 * q - q3 * rr)
        dq1 = 0.5 * (q0 * p + q2 * rr - q3 * q)
        dq2 = 0.5 * (q0 * q - q1 * rr + q3 * p)
        dq3 = 0.5 * (q0 * rr + q1 * q - q2 * p)
        return [dx, dy, dh, du, dv, dw, dq0, dq1, dq2, dq3, dp, dq, dr]

    ref = solve_ivp(rhs, (0.0, t_end), start, t_eval=r.time_s, rtol=1e-13, atol=1e-12, method="DOP853")
    err_fine, err_coarse = (float(np.max(np.abs(x.states[0] - ref.y.T))) for x in (r, coarse))
    assert err_fine <= 1e-5 and err_coarse <= 5e-4 and err_coarse / err_fine > 30.0
    # README, "Wind and turbulence": 3.1e-4 at the default step, 4.85e-6 at a quarter of it (to the
    # reference's 3e-8); regression values: they change with the kernel or the default table
    assert f"{err_coarse:.1e}" == "3.1e-04" and err_fine == pytest.approx(4.85e-6, abs=3e-8)
    _, _, psi = euler_from_quaternion(r.states[0, :, 6:10])
    beta0 = math.atan2(5.0, math.hypot(start[3], start[5]))
    # closed-form limit: with the sideslip gone the nose points along the velocity relative to the
    # air, whose heading starts at atan(W / V) = beta0 (the side force turns it by 3 % in 3 s)
    assert psi[-1] == pytest.approx(beta0, rel=0.03)
    air = np.array([_air_body(q, *uvw, 0.0, -5.0, 0.0) for q, uvw in zip(r.states[0, :, 6:10], r.states[0, :, 3:6])])
    beta = np.arcsin(air[:, 1] / np.linalg.norm(air, axis=1))
    assert beta[0] == pytest.approx(beta0, rel=1e-12)
    assert abs(beta[-1]) < 0.01 * beta0  # the sideslip has gone (0.083 rad to -1.3e-4 in 3 s)
    assert (round(math.degrees(beta0), 2), round(math.degrees(beta[-1]), 3)) == (4.76, -0.008)  # README


def test_simulate_six_dof_reports_the_wind():
    """The 6-DOF Dataset has the 3-DOF wind variables (wind_y flown) and v_g; in a headwind its
    range at T_b is the 3-DOF one (the symmetric case), in a crosswind it drifts by about W T_b."""
    head = {"wind": {"speed_m_s": 5.0}}
    ds6 = simulate(Scenario(dynamics={"model": "6dof"}, environment=head))
    ds3 = simulate(Scenario(environment=head))
    for name in ("wind_x", "wind_y", "wind_h", "wind_steady_x", "turbulence_x", "turbulence_h", "gust",
                 "turbulence_y"):
        assert name in ds6 and ds6[name].attrs["units"] == "m s-1"
    assert "flown" in ds6["wind_y"].attrs["long_name"]
    assert ds6.attrs["range_at_crossing_m"] == pytest.approx(ds3.attrs["range_at_crossing_m"], rel=TOL)
    np.testing.assert_allclose(ds6["wind_x"].values, ds3["wind_x"].values, rtol=0, atol=1e-9, equal_nan=True)
    cross = simulate(Scenario(dynamics={"model": "6dof"}, environment={"wind": {"speed_m_s": 5.0,
                                                                               "direction_deg": 90.0}}))
    assert "flown by the 6-DOF model" in cross.attrs["crosswind_summary"]
    assert cross.attrs["drift_at_crossing_m"] == pytest.approx(-5.0 * 10.0, rel=0.01)

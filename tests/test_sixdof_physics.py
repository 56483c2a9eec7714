"""The 6-DOF rigid body (tailglide.flight.dynamics6, integrate6) against conservation laws and
closed forms: energy and angular momentum without drag or moments, the torque-free symmetric top
(Euler's equations), the intermediate-axis instability, a steady coordinated level turn, the
weathervane oscillation in sideslip, and Galilean invariance in a steady wind.

Every test builds its table explicitly (constant coefficients), as tests/test_dynamics.py does."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tailglide.aero.table import AeroTable
from tailglide.atmosphere import AtmosphereTable
from tailglide.flight.dynamics import FlightModel
from tailglide.flight.dynamics6 import LATERAL, FlightModel6, dcm, initial_state6, quaternion_from_euler
from tailglide.flight.integrate6 import integrate_batch6
from tailglide.flight.mass import Inertia
from tailglide.wind import SteadyWind, WindField

G = 9.80665
ALPHA = np.linspace(-math.pi, math.pi, 721)
S, C, B = 0.04, 0.2, 0.2
NO_LATERAL = dict.fromkeys(LATERAL, 0.0)


def table(cl=0.0, cd=0.0, cm=0.0, cmq=0.0) -> AeroTable:
    def grid(v):
        return np.full_like(ALPHA, v)[None, :]

    return AeroTable(ALPHA, np.array([6.0]), grid(cl), grid(cd), grid(cm), cmq, S, C, source="test")


def model6(tab, inertia: Inertia, *, lateral=NO_LATERAL, frozen_at=500.0, mass=1.0, gravity=G) -> FlightModel6:
    atm = AtmosphereTable.frozen_at(frozen_at)
    base = FlightModel.build(tab, atm, mass_kg=mass, iy_kg_m2=inertia.iy_kg_m2, cg_m=(0.0, 0.0),
                             gravity_m_s2=gravity)
    return FlightModel6.build(base, inertia, lateral, span_m=B, lateral_area_m2=S)


def rotation(quat: np.ndarray) -> np.ndarray:
    return np.array(dcm(*quat)).reshape(3, 3)


def energy(states: np.ndarray, inertia: Inertia, mass: float = 1.0) -> np.ndarray:
    """Specific energy 0.5 V^2 + g h + 0.5 omega . I omega / m [J/kg] of states (n, 13)."""
    omega = states[:, 10:13]
    rot = np.einsum("ni,ij,nj->n", omega, inertia.tensor, omega)
    return 0.5 * np.sum(states[:, 3:6] ** 2, axis=1) + G * states[:, 2] + 0.5 * rot / mass


def momentum_earth(states: np.ndarray, inertia: Inertia) -> np.ndarray:
    """Angular momentum about the cg in earth axes, R I omega [kg m^2/s], (n, 3)."""
    return np.stack([rotation(s[6:10]) @ inertia.tensor @ s[10:13] for s in states])


TUMBLE = Inertia(0.013, 0.020, 0.016, 0.002)


def _tumble(dt: float):
    """A lifting tumbling body without drag or moments: CL = 0.8 at every angle, CD = Cm = Cm_q = 0,
    no lateral derivatives, cg at the moment reference; all three rates non-zero."""
    m = model6(table(cl=0.8), TUMBLE)
    y0 = initial_state6(40.0, math.radians(20.0), 0.0, 500.0, sideslip_rad=math.radians(10.0),
                        bank_rad=math.radians(15.0), roll_rate_rad_s=6.0, pitch_rate_rad_s=-4.0, yaw_rate_rad_s=5.0)
    return integrate_batch6(m, y0[None], t_end_s=5.0, dt_s=dt, output_interval_s=0.01)


def test_energy_is_conserved_without_drag_at_rk4_accuracy():
    """Reference: lift is normal to the air-relative velocity and there are no aerodynamic moments,
    so 0.5 V^2 + g h and the rotational energy 0.5 omega . I omega are each invariants (work-energy
    theorem; torque-free rigid body). The drift over 5 s of tumbling is below 1e-9 of the energy at
    dt = 0.5 ms and falls as dt^4 (RK4): halving the step divides it by 16 within a factor 2."""
    drift = []
    for dt in (1e-3, 5e-4):
        r = _tumble(dt)
        e = energy(r.states[0], TUMBLE)
        assert np.all(np.isfinite(e))
        drift.append(float(np.max(np.abs(e - e[0])) / e[0]))
    assert drift[1] < 1e-9
    assert 8.0 < drift[0] / drift[1] < 32.0
    r = _tumble(5e-4)
    h = momentum_earth(r.states[0, ::50], TUMBLE)
    assert np.max(np.abs(h - h[0])) < 1e-9 * np.linalg.norm(h[0])
    quat = r.states[0, :, 6:10]
    assert np.max(np.abs(np.linalg.norm(quat, axis=1) - 1.0)) < 1e-14


def test_symmetric_top_against_eulers_closed_form():
    """Reference: Euler's equations of a torque-free body with I_x = I_y = I (Goldstein, Classical
    Mechanics, sec. 5.6): r is constant and (p, q) turns at Omega = (I_z - I) r / I,
    p = p0 cos(Omega t) - q0 sin(Omega t), q = q0 cos(Omega t) + p0 sin(Omega t). No aerodynamics.
    Tolerance 1e-9 rad/s over 4 s at dt = 1 ms."""
    inertia = Inertia(0.01, 0.01, 0.018)
    m = model6(table(), inertia)
    p0, q0, r0 = 2.0, -1.0, 7.0
    y0 = initial_state6(30.0, 0.3, 0.0, 500.0, roll_rate_rad_s=p0, pitch_rate_rad_s=q0, yaw_rate_rad_s=r0)
    res = integrate_batch6(m, y0[None], t_end_s=4.0, dt_s=1e-3, output_interval_s=0.05)
    t, s = res.time_s, res.states[0]
    omega = (inertia.iz_kg_m2 - inertia.ix_kg_m2) * r0 / inertia.ix_kg_m2
    assert s[:, 10] == pytest.approx(p0 * np.cos(omega * t) - q0 * np.sin(omega * t), abs=1e-9)
    assert s[:, 11] == pytest.approx(q0 * np.cos(omega * t) + p0 * np.sin(omega * t), abs=1e-9)
    assert s[:, 12] == pytest.approx(r0, abs=1e-12)
    # the free fall of the cg: the ballistic parabola (no aerodynamic force)
    climb = -(rotation(y0[6:10]) @ y0[3:6])[2]
    assert s[:, 2] == pytest.approx(500.0 + climb * t - 0.5 * G * t**2, abs=1e-8)


def test_intermediate_axis_is_unstable_and_the_others_are_not():
    """Reference: the tennis-racket theorem (Landau & Lifshitz, Mechanics, sec. 37): spin about the
    axis of the intermediate moment grows a small disturbance exponentially at the rate
    s = omega sqrt((I2 - I1)(I3 - I2) / (I1 I3)); spin about the largest or smallest stays bounded.
    The growth rate fitted to the disturbance (log slope after 1.5 s, below 1e-3 of the spin) is
    within 1 % of s."""
    inertia = Inertia(0.010, 0.020, 0.028)       # pitch (y) is the intermediate axis
    m = model6(table(), inertia)
    w0, eps = 5.0, 1e-7
    y0 = initial_state6(30.0, 0.0, 0.0, 500.0, roll_rate_rad_s=eps, pitch_rate_rad_s=w0, yaw_rate_rad_s=eps)
    r = integrate_batch6(m, y0[None], t_end_s=3.0, dt_s=1e-3, output_interval_s=0.01)
    t, p = r.time_s, np.abs(r.states[0, :, 10])
    i1, i2, i3 = inertia.ix_kg_m2, inertia.iy_kg_m2, inertia.iz_kg_m2
    rate = w0 * math.sqrt((i2 - i1) * (i3 - i2) / (i1 * i3))
    window = (t > 1.5) & (p < 1e-3 * w0)       # the decaying root e^(-st) gone below 1e-3
    slope = np.polyfit(t[window], np.log(p[window]), 1)[0]
    assert slope == pytest.approx(rate, rel=0.01)
    for axis in (10, 12):                       # spin about the smallest (x) and the largest (z)
        kw = dict(roll_rate_rad_s=eps, pitch_rate_rad_s=eps, yaw_rate_rad_s=eps)
        kw[{10: "roll_rate_rad_s", 12: "yaw_rate_rad_s"}[axis]] = w0
        y0 = initial_state6(30.0, 0.0, 0.0, 500.0, **kw)
        s = integrate_batch6(m, y0[None], t_end_s=3.0, dt_s=1e-3, output_interval_s=0.01).states[0]
        others = [j for j in (10, 11, 12) if j != axis]
        assert np.max(np.abs(s[:, others])) < 10 * eps


def test_steady_coordinated_level_turn_against_its_closed_form():
    """Reference: the level coordinated turn (Etkin & Reid, Dynamics of Flight, sec. 6.x; Stevens &
    Lewis sec. 3.6): lift L = m g / cos(phi), turn rate Omega = g tan(phi) / V, radius
    R = V^2 / (g tan(phi)), body rates (0, Omega sin(phi), Omega cos(phi)) at alpha = 0. Without
    drag and moments (CD = Cm = 0, no lateral derivatives, a spherical inertia so that the steady
    rotation is torque-free) the flight is that turn: over one full circle the ground track stays on
    the circle within 1e-6 R, the height within 1e-6 m, the speed within 1e-9."""
    inertia = Inertia(0.015, 0.015, 0.015)
    cl, phi, h0 = 0.6, math.radians(30.0), 500.0
    m = model6(table(cl=cl), inertia, frozen_at=h0)
    rho = float(AtmosphereTable.frozen_at(h0).density_kg_m3[0])
    speed = math.sqrt(2.0 * 1.0 * G / (rho * S * cl * math.cos(phi)))
    omega = G * math.tan(phi) / speed
    radius = speed**2 / (G * math.tan(phi))
    y0 = initial_state6(speed, 0.0, 0.0, h0, bank_rad=phi, pitch_rate_rad_s=omega * math.sin(phi),
                        yaw_rate_rad_s=omega * math.cos(phi))
    period = 2.0 * math.pi / omega
    r = integrate_batch6(m, y0[None], t_end_s=period, dt_s=period / 4000, output_interval_s=period / 100)
    t, s = r.time_s, r.states[0]
    assert s[:, 0] == pytest.approx(radius * np.sin(omega * t), abs=1e-6 * radius)
    assert s[:, 1] == pytest.approx(radius * (1.0 - np.cos(omega * t)), abs=1e-6 * radius)
    assert s[:, 2] == pytest.approx(h0, abs=1e-6)
    assert np.linalg.norm(s[:, 3:6], axis=1) == pytest.approx(speed, rel=1e-9)


def test_weathervane_oscillation_in_sideslip_against_the_damped_oscillator():
    """Reference: a body with only C_n_beta and C_n_r (no side force, no roll coupling, no lift or
    drag) in a straight path, released yawed: its velocity stays fixed in earth axes, so
    beta = -psi exactly and the yaw obeys the linear oscillator
    I_z psi'' = qbar S b (-C_n_beta psi + C_n_r b psi' / 2V) (Etkin & Reid's single-degree
    weathercock), whose closed form is compared over 3 s within 1e-7 rad. Gravity is 1e-9 m/s^2
    (so the path stays straight)."""
    cnb, cnr = 0.4, -2.0
    inertia = Inertia(0.013, 0.02, 0.0135)
    lat = {**NO_LATERAL, "Cn_beta": cnb, "Cn_r": cnr}
    m = model6(table(), inertia, lateral=lat, gravity=1e-9)
    speed, psi0 = 40.0, math.radians(8.0)
    quat = quaternion_from_euler(0.0, 0.0, psi0)
    y0 = np.array([0.0, 0.0, 500.0, speed * math.cos(psi0), -speed * math.sin(psi0), 0.0, *quat, 0.0, 0.0, 0.0])
    r = integrate_batch6(m, y0[None], t_end_s=3.0, dt_s=5e-4, output_interval_s=0.01)
    t, s = r.time_s, r.states[0]
    psi = np.unwrap(2.0 * np.arctan2(s[:, 9], s[:, 6]))
    rho = float(AtmosphereTable.frozen_at(500.0).density_kg_m3[0])
    k = 0.5 * rho * speed**2 * S * B / inertia.iz_kg_m2
    wn2, c = k * cnb, -k * cnr * B / (2.0 * speed)
    wd = math.sqrt(wn2 - 0.25 * c * c)
    expected = psi0 * np.exp(-0.5 * c * t) * (np.cos(wd * t) + 0.5 * c / wd * np.sin(wd * t))
    assert psi == pytest.approx(expected, abs=1e-7)
    beta = np.arcsin(s[:, 4] / np.linalg.norm(s[:, 3:6], axis=1))
    assert beta == pytest.approx(-psi, abs=1e-9)


def test_steady_wind_is_a_galilean_shift():
    """Reference: Galilean invariance. In a uniform steady wind W (earth axes) the air-relative
    motion is the still-air motion, so the flight is the still-air flight carried by the wind:
    position + W t, earth velocity + W, attitude and rates unchanged, with all lateral derivatives
    on: within 1e-8 m over 4 s and 120 m (1e-10 relative: the two runs differ by the rounding of
    v - R^T W only), 1e-9 relative in the attitude and rates. The wind is a
    :class:`~tailglide.wind.WindField` (horizontal: the wind package has no steady vertical wind);
    the kernel adds it to the air-relative release velocity."""
    lat = dict(zip(LATERAL, (-3.9, -0.1, 0.4, 0.1, -0.29, -0.05, 5.7, 0.08, -1.96)))
    m = model6(table(cl=0.5, cd=0.05, cm=-0.01, cmq=-3.0), TUMBLE, lateral=lat)
    y0 = initial_state6(40.0, math.radians(8.0), 0.0, 500.0, sideslip_rad=math.radians(5.0),
                        bank_rad=math.radians(20.0), roll_rate_rad_s=0.5)
    wind = np.array([3.0, -5.0, 0.0])                          # (w_x, w_y, w_h up)
    field = WindField.build(SteadyWind(speed_m_s=float(np.hypot(3.0, 5.0)), direction_rad=math.atan2(5.0, -3.0)))
    assert field.evaluate([0.0], [0.0], [500.0])[0] == pytest.approx(wind, abs=1e-12)
    still = integrate_batch6(m, y0[None], t_end_s=4.0, dt_s=1e-3, output_interval_s=0.1)
    windy = integrate_batch6(m, y0[None], t_end_s=4.0, dt_s=1e-3, output_interval_s=0.1, wind=field)
    moved = y0.copy()
    moved[3:6] += rotation(y0[6:10]).T @ (wind * np.array([1.0, 1.0, -1.0]))
    t, a, b = still.time_s, still.states[0], windy.states[0]
    assert b[:, 0] == pytest.approx(a[:, 0] + wind[0] * t, abs=1e-8)
    assert b[:, 1] == pytest.approx(a[:, 1] + wind[1] * t, abs=1e-8)
    assert b[:, 2] == pytest.approx(a[:, 2] + wind[2] * t, abs=1e-8)
    assert b[:, 6:13] == pytest.approx(a[:, 6:13], rel=1e-9, abs=1e-9)
    assert b[0, 3:6] == pytest.approx(moved[3:6], abs=1e-12)  # released with the air's velocity added

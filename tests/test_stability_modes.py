"""Trim and linear modes of the 3-DOF equations (tailglide.flight.linear) against independent
references: the project's own integrator (the trim stays put; the small-disturbance response's
fitted eigenvalues), the classical short-period approximation, Lanchester's phugoid."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tailglide.aero.table import uniform_table
from tailglide.atmosphere import AtmosphereTable
from tailglide.config import Scenario
from tailglide.flight.dynamics import FlightModel
from tailglide.flight.integrate import integrate_batch
from tailglide.flight.linear import find_trims, jacobian, longitudinal_modes
from tailglide.flight.setup import prepare

G = 9.80665
#: The README's gliding variant: cg half a chord below the duct's mid-plane, 3 % margin.
GLIDER = {"mass": {"cg_z_m": -0.1, "static_margin_c": 0.03}}
#: Start height of the integrated checks [m]: in frozen air the height does not enter the dynamics,
#: and the baseline's dive at ~124 m/s would reach the ground from 500 m in 4 s.
HIGH_START_M = 5000.0
#: The paper's optimum shape, which trims at CL < 0 (an inverted glide back along the range).
OPTIMUM = {"shape": {"l1_c": 0.389, "l2_c": -0.848}}
#: The baseline with its cg 0.1 c behind the neutral point (statically unstable).
AFT_CG = {"mass": {"static_margin_c": -0.1}}


def _frozen(**sections) -> Scenario:
    """A scenario in constant air, so that the 4-state (u, w, q, theta) model is exact."""
    return Scenario().replace(environment={"atmosphere": "frozen"}, **sections)


def _trim_and_modes(scenario, *, stable_only: bool = True):
    setup = prepare(scenario)
    trim = find_trims(setup.model, setup.table.alpha_rad, scenario.deployment.altitude_m,
                      scenario.deployment.speed_m_s)
    chosen = [t for t in trim if t.statically_stable or not stable_only][0]
    jac = jacobian(setup.model, chosen.state)
    return setup, chosen, jac, longitudinal_modes(jac)


def _trim_and_modes_any(scenario):
    return _trim_and_modes(scenario, stable_only=False)


@pytest.mark.parametrize("sections", [{}, GLIDER, OPTIMUM], ids=["baseline", "glider", "inverted"])
def test_trim_is_a_fixed_point_of_the_integrated_flight(sections):
    """Reference: the batch RK4 integrator, flown from the trim for 5 s, keeps u, w, q, theta."""
    setup, trim, _, _ = _trim_and_modes(_frozen(**sections))
    assert trim.residual < 1e-9
    y0 = np.array(trim.state)
    y0[5] = HIGH_START_M
    res = integrate_batch(setup.model, y0[None, :], t_end_s=5.0, dt_s=setup.dt_s,
                          output_interval_s=0.5)
    drift = np.abs(res.states[0, :, :4] - np.array(trim.state[:4])).max(axis=0)
    assert drift[0] < 1e-6 * trim.speed_m_s and drift[1] < 1e-6 * trim.speed_m_s
    assert drift[3] < 1e-7
    # the glide angle as flown: the earth-frame velocity of the integrated state
    vx, vh = np.diff(res.states[0, :, 4])[-1], np.diff(res.states[0, :, 5])[-1]
    assert math.atan2(vh, vx) == pytest.approx(trim.flight_path_rad, abs=1e-7)


def test_symmetric_duct_trims_at_zero_lift_in_a_vertical_dive():
    """Closed form: a symmetric, unstaggered duct with its cg on the mid-plane has Cm = CL = 0 at
    alpha = 0, so its only glide is the dive at the terminal speed sqrt(2 m g / (rho S CD0))."""
    setup, trim, _, _ = _trim_and_modes(_frozen())
    assert trim.alpha_rad == pytest.approx(0.0, abs=1e-9) and trim.cl == pytest.approx(0.0, abs=1e-9)
    assert math.degrees(trim.flight_path_rad) == pytest.approx(-90.0, abs=1e-6)
    rho = AtmosphereTable.frozen_at(500.0).density_kg_m3[0]
    assert trim.speed_m_s == pytest.approx(math.sqrt(2 * G / (rho * 0.04 * trim.cd)), rel=1e-12)


def _short_period_approximation(sections):
    """The classical two-state (w, q) short-period matrix from the table's slopes about the cg."""
    sc = _frozen(**sections)
    setup, trim, _, (short, _) = _trim_and_modes_any(sc)
    table = setup.table.with_moment_reference(np.asarray(setup.cg_m))
    v, a, h = trim.speed_m_s, trim.alpha_rad, math.radians(0.5)
    air = AtmosphereTable.frozen_at(500.0)
    rho = air.density_kg_m3[0]
    re = rho * v * 0.2 / air.dynamic_viscosity_pa_s[0]
    cl, cd, cm = table.coefficients(np.array([a - h, a, a + h]), np.full(3, re))
    cla, cma = (cl[2] - cl[0]) / (2 * h), (cm[2] - cm[0]) / (2 * h)
    s, c, m, iy = 0.04, 0.2, 1.0, setup.iy_kg_m2
    z_w = -rho * v * s * (cla + cd[1]) / (2 * m)
    m_w = rho * v * s * c * cma / (2 * iy)
    m_q = rho * v * s * c * c * table.cmq_per_rad / (4 * iy)
    return np.array([[z_w, v], [m_w, m_q]]), short


@pytest.mark.parametrize("sections", [{}, GLIDER], ids=["baseline", "glider"])
def test_short_period_against_the_classical_approximation(sections):
    """Reference: the short-period approximation (Etkin & Reid, Dynamics of Flight, sec. 6.4;
    Nelson, Flight Stability and Automatic Control, sec. 4.4): the (w, q) pair with
    Z_w = -rho V S (CL_a + CD) / 2m, M_w = rho V S c Cm_a / 2 I_y, M_q = rho V S c^2 Cm_q / 4 I_y,
    omega^2 = Z_w M_q - V M_w, 2 zeta omega = -(Z_w + M_q); the slopes from the table about the cg.
    Tolerance 3 % on omega and 10 % on zeta (the approximation drops the speed and pitch coupling)."""
    approx, short = _short_period_approximation(sections)
    omega = math.sqrt(np.linalg.det(approx))
    zeta = -np.trace(approx) / (2 * omega)
    assert short.oscillatory
    assert short.natural_frequency_rad_s == pytest.approx(omega, rel=0.03)
    assert short.damping_ratio == pytest.approx(zeta, rel=0.10)


def test_unstable_cg_diverges_at_the_short_period_approximation_rate():
    """A cg 0.1 c behind the neutral point: the equilibrium at alpha = 0 is statically unstable, the
    short period splits into a growing and a decaying real root; both within 3 % of the two-state
    approximation's (same reference as above), and the time to double is ln 2 / the growing root."""
    approx, short = _short_period_approximation(AFT_CG)
    expected = np.sort(np.linalg.eigvals(approx).real)
    got = np.sort([e.real for e in short.eigenvalues])
    assert not short.oscillatory and got[1] > 0 and np.isnan(short.time_to_half_s)
    assert got == pytest.approx(expected, rel=0.03)
    assert short.time_to_double_s == pytest.approx(math.log(2) / got[1], rel=1e-12)


def _stiff_glider(pitch_stiffness_per_rad: float, lift_to_drag: float) -> FlightModel:
    """A Reynolds-independent table: CL = 5 alpha, constant CD, Cm = -k (alpha - 0.08) about the cg."""
    a = np.radians(np.arange(-10.0, 10.01, 0.5))
    cd = np.full(a.size, 0.4 / lift_to_drag)
    table = uniform_table(a, None, 5.0 * a, cd, -pitch_stiffness_per_rad * (a - 0.08), cmq_per_rad=-5.0,
                          reference_area_m2=0.04, reference_chord_m=0.2)
    return FlightModel.build(table, AtmosphereTable.frozen_at(500.0), mass_kg=1.0, iy_kg_m2=0.02, cg_m=(0.0, 0.0),
                             gravity_m_s2=G)


@pytest.mark.parametrize("lift_to_drag", [10.0, 20.0])
def test_phugoid_against_lanchester(lift_to_drag):
    """Reference: Lanchester's phugoid (constant angle of attack): omega = sqrt(2) g / V, and the
    damping of the point-mass (V, gamma) pair. Level flight with speed-independent thrust gives
    Lanchester's zeta = 1 / (sqrt(2) L/D); in an unpowered glide the weight's component along the
    path (sin gamma = -1/sqrt(1 + (L/D)^2)) adds half again: trace = 3 g sin(gamma) / V, so
    zeta = 3 / (2 sqrt(2) sqrt(1 + (L/D)^2)), while omega^2 = 2 g^2 / V^2 stays exact. A stiff pitch
    (Cm_alpha = -200 /rad) holds alpha: 0.1 % on omega, 0.5 % on zeta."""
    model = _stiff_glider(200.0, lift_to_drag)
    trim = find_trims(model, np.radians(np.arange(-10.0, 10.01, 0.5)), 500.0, 30.0)[0]
    assert trim.lift_to_drag == pytest.approx(lift_to_drag, rel=1e-9)
    _, phugoid = longitudinal_modes(jacobian(model, trim.state))
    assert phugoid.oscillatory
    assert phugoid.natural_frequency_rad_s == pytest.approx(math.sqrt(2) * G / trim.speed_m_s, rel=1e-3)
    glide_zeta = 3.0 / (2.0 * math.sqrt(2.0) * math.hypot(1.0, lift_to_drag))
    assert phugoid.damping_ratio == pytest.approx(glide_zeta, rel=5e-3)
    assert phugoid.damping_ratio / (1.0 / (math.sqrt(2.0) * lift_to_drag)) == pytest.approx(1.5, rel=0.01)


def test_glider_phugoid_near_lanchester():
    """Reference: Lanchester's omega = sqrt(2) g / V for the README's gliding variant, within 6 %
    (its pitch is not stiff and its coefficients depend on the Reynolds number)."""
    _, trim, _, (_, phugoid) = _trim_and_modes(_frozen(**GLIDER))
    assert phugoid.natural_frequency_rad_s == pytest.approx(math.sqrt(2) * G / trim.speed_m_s, rel=0.06)


@pytest.mark.parametrize("sections", [{}, GLIDER, OPTIMUM], ids=["baseline", "glider", "inverted"])
def test_eigenvalues_against_a_fit_of_the_simulated_small_disturbance_response(sections):
    """Second method: fly four small disturbances of the trim with the batch RK4 integrator, fit the
    discrete transition matrix x_{k+1} = A x_k of the deviations (u, w, q, theta) by least squares
    and take log(eig(A)) / dt_out. Agrees with the Jacobian's eigenvalues to 1e-5 relative."""
    setup, trim, jac, _ = _trim_and_modes(_frozen(**sections))
    y0 = np.tile(np.array(trim.state), (4, 1))
    scale = np.array([1e-6 * trim.speed_m_s, 1e-6 * trim.speed_m_s, 1e-6, 1e-6])
    y0[:, :4] += np.diag(scale)
    y0[:, 5] = HIGH_START_M
    dt_out = 0.01
    # a quarter of the default step: RK4's own error on the short period (|lambda dt| = 0.28 at the
    # default step, ~ 6e-5 relative) falls below the tolerance
    res = integrate_batch(setup.model, y0, t_end_s=20.0, dt_s=setup.dt_s / 4, output_interval_s=dt_out)
    dev = (res.states[:, :, :4] - np.array(trim.state[:4])) / scale  # scaled so all four weigh alike
    before = dev[:, :-1].reshape(-1, 4)
    after = dev[:, 1:].reshape(-1, 4)
    a_fit = np.linalg.lstsq(before, after, rcond=None)[0].T
    fitted = np.sort_complex(np.log(np.linalg.eigvals(a_fit).astype(complex)) / dt_out)
    exact = np.sort_complex(np.linalg.eigvals(jac).astype(complex))
    for f, e in zip(fitted, exact):
        assert abs(f - e) < 1e-5 * abs(e), (fitted, exact)

"""Lateral modes of the 6-DOF model (tailglide.flight.linear6): the textbook lateral state space from
the derivatives against the numerical Jacobian of the flown right-hand side, and both against the
eigenvalues identified from the simulated small-disturbance response of the nonlinear integrator."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import logm

from tailglide.config.scenario import Scenario
from tailglide.flight.dynamics6 import quaternion_from_euler
from tailglide.flight.integrate6 import _qmul, integrate_batch6
from tailglide.flight.linear import find_trims, jacobian
from tailglide.flight.linear6 import jacobian6, lateral_block, lateral_modes, lateral_state_space
from tailglide.flight.setup6 import prepare6

CASES = {"baseline": {}, "gliding": {"mass": {"cg_z_m": -0.1, "static_margin_c": 0.03}}}


@pytest.fixture(scope="module", params=list(CASES))
def trimmed(request):
    sc = Scenario(name=request.param, dynamics={"model": "6dof"}, environment={"atmosphere": "frozen"})
    sc = sc.replace(**CASES[request.param])
    s6 = prepare6(sc)
    dep = sc.deployment
    t = [t for t in find_trims(s6.base.model, s6.base.table.alpha_rad, dep.altitude_m, dep.speed_m_s)
         if t.statically_stable][0]
    u, w, q, theta, _, h = t.state
    state = np.array([0.0, 0.0, h, u, 0.0, w, *quaternion_from_euler(0.0, theta, 0.0), 0.0, q, 0.0])
    return s6, t, state


def _sorted(eig):
    return np.array(sorted(eig, key=lambda e: (round(e.real, 6), e.imag)))


def test_analytic_lateral_state_space_equals_the_numerical_jacobian(trimmed):
    """Reference: the textbook lateral equations (Etkin & Reid ch. 4, in body axes with phi_e) built
    from the derivatives, against central differences of the compiled 6-DOF right-hand side: every
    entry within 1e-5 of the matrix's largest, the eigenvalues within 1e-6 relative."""
    s6, t, state = trimmed
    a_num = lateral_block(jacobian6(s6.model, state), t.pitch_rad)
    a_ana = lateral_state_space(s6.model, t.speed_m_s, t.alpha_rad, t.pitch_rad, state[2])
    assert np.max(np.abs(a_num - a_ana)) <= 1e-5 * np.max(np.abs(a_ana))
    e_num, e_ana = _sorted(np.linalg.eigvals(a_num)), _sorted(np.linalg.eigvals(a_ana))
    assert np.max(np.abs(e_num - e_ana)) <= 1e-6 * np.max(np.abs(e_ana))


def test_full_jacobian_splits_into_the_3dof_modes_the_lateral_modes_and_the_heading(trimmed):
    """Reference: symmetry of the wings-level trim. The 9 roots of the 6-DOF Jacobian are the four
    of the 3-DOF model's longitudinal Jacobian (tailglide.flight.linear, a separate code), the four
    lateral ones and a zero for the heading; each matched within 1e-6 of the largest."""
    s6, t, state = trimmed
    full = np.linalg.eigvals(jacobian6(s6.model, state))
    lon = np.linalg.eigvals(jacobian(s6.base.model, t.state))
    lat = np.linalg.eigvals(lateral_state_space(s6.model, t.speed_m_s, t.alpha_rad, t.pitch_rad, state[2]))
    expected = np.concatenate([lon, lat, [0.0]])
    scale = np.max(np.abs(expected))
    left = list(full)
    for e in expected:
        k = int(np.argmin([abs(x - e) for x in left]))
        assert abs(left.pop(k) - e) <= 1e-6 * scale, e


def _lateral_coordinates(states: np.ndarray, q_trim: np.ndarray, theta0: float) -> np.ndarray:
    """(v, p, r, phi_e) of states (n, 13) about the trim attitude: sigma = 2 x vector part of
    q_trim^-1 (x) q (small angles), phi_e = sigma_x cos(theta0) + sigma_z sin(theta0)."""
    inv = q_trim * np.array([1.0, -1.0, -1.0, -1.0])
    rel = np.array([_qmul(*inv, *q) for q in states[:, 6:10]])
    sig = 2.0 * rel[:, 1:] * np.sign(rel[:, :1])
    phi_e = sig[:, 0] * math.cos(theta0) + sig[:, 2] * math.sin(theta0)
    return np.column_stack([states[:, 4], states[:, 10], states[:, 12], phi_e])


def test_linear_modes_match_the_simulated_small_disturbance_response(trimmed):
    """Reference: the simulated response. From the trim, four flights each with one small lateral
    disturbance (v = 1e-6 V, p = 1e-6 rad/s, r = 1e-6 rad/s, bank 1e-6 rad) are flown by the
    nonlinear 6-DOF integrator; their (v, p, r, phi_e) samples every 4 ms over 0.2 s define the
    one-step transition matrix Phi = X1 X0^+ (least squares over all four), and the roots
    log(eig Phi) / dt_out are the modes the simulation shows. They agree with the linear model's
    roll subsidence, Dutch roll and spiral within 1e-4 of the fastest root (rounding and the
    second-order coupling of the disturbance)."""
    s6, t, state = trimmed
    speed, eps = t.speed_m_s, 1e-6
    y0 = np.repeat(state[None], 4, 0)
    y0[0, 4] = eps * speed
    y0[1, 10] = eps
    y0[2, 12] = eps
    y0[3, 6:10] = _qmul(*state[6:10], *quaternion_from_euler(eps, 0.0, 0.0))
    dt_out = 0.004
    r = integrate_batch6(s6.model, y0, t_end_s=0.2, dt_s=2e-4, output_interval_s=dt_out)
    scale = np.array([speed, 1.0, 1.0, 1.0])                 # v in units of V: comparable columns
    runs = [(_lateral_coordinates(r.states[i], state[6:10], t.pitch_rad) / scale).T for i in range(4)]
    x0 = np.hstack([x[:, :-1] for x in runs])
    x1 = np.hstack([x[:, 1:] for x in runs])
    phi = x1 @ np.linalg.pinv(x0)
    simulated = np.linalg.eigvals(logm(phi) / dt_out)
    a = lateral_state_space(s6.model, speed, t.alpha_rad, t.pitch_rad, state[2])
    roll, dutch, spiral = lateral_modes(a)
    linear = np.array([*roll.eigenvalues, *dutch.eigenvalues, *spiral.eigenvalues])
    tol = 1e-4 * np.max(np.abs(linear))
    left = list(simulated)
    for e in linear:
        k = int(np.argmin([abs(x - e) for x in left]))
        assert abs(left.pop(k) - e) <= tol, (e, simulated)


def test_mode_names_follow_the_roots():
    """lateral_modes: a complex pair is the Dutch roll, the fastest real root the roll subsidence,
    the slowest the spiral; time to half amplitude ln 2 / |lambda|, to double ln 2 / lambda."""
    a = np.diag([-8.0, 0.05, 0.0, 0.0])
    a[2:, 2:] = [[-1.0, 4.0], [-4.0, -1.0]]
    roll, dutch, spiral = lateral_modes(a)
    assert roll.eigenvalues[0] == pytest.approx(-8.0) and roll.time_to_half_s == pytest.approx(math.log(2) / 8)
    assert spiral.eigenvalues[0] == pytest.approx(0.05) and spiral.time_to_double_s == pytest.approx(math.log(2) / 0.05)
    assert dutch.oscillatory and dutch.natural_frequency_rad_s == pytest.approx(math.sqrt(17.0))
    assert dutch.damping_ratio == pytest.approx(1.0 / math.sqrt(17.0))
    # two complex pairs: roll and spiral merged into the lateral phugoid, the faster pair the Dutch roll
    b = np.zeros((4, 4))
    b[:2, :2] = [[-1.0, 1.2], [-1.2, -1.0]]
    b[2:, 2:] = [[-3.0, 10.0], [-10.0, -3.0]]
    joint, dutch, spiral = lateral_modes(b)
    assert spiral is None and joint.name == "lateral phugoid" and dutch.name == "Dutch roll"
    assert joint.natural_frequency_rad_s == pytest.approx(math.hypot(1.0, 1.2))
    assert dutch.natural_frequency_rad_s == pytest.approx(math.hypot(3.0, 10.0))

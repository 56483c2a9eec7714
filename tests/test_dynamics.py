"""Glide dynamics and the batch integrator against closed-form solutions and SciPy.

Every test builds its aerodynamic table explicitly (constant or linear coefficients) so that the
reference is exact: nothing here depends on the built-in aerodynamic model.
"""

import math

import numpy as np
import pytest

from tailglide.aero.table import AeroTable
from tailglide.atmosphere import AtmosphereTable, standard_atmosphere
from tailglide.flight.dynamics import FlightModel, initial_state
from tailglide.flight.integrate import STATUS_GROUND, integrate_batch
from tailglide.flight.reference import solve_reference

G = 9.80665
ALPHA = np.linspace(-math.pi, math.pi, 721)
S, C = 0.04, 0.2


def table(cl=0.0, cd=0.0, cm=0.0, cmq=0.0) -> AeroTable:
    """Coefficients as constants or callables of alpha [rad], one Reynolds number."""

    def grid(v):
        return (v(ALPHA) if callable(v) else np.full_like(ALPHA, v))[None, :]

    return AeroTable(ALPHA, np.array([6.0]), grid(cl), grid(cd), grid(cm), cmq, S, C, source="test")


def model(tab, *, frozen_at=None, iy=0.01, mass=1.0, cg=(0.0, 0.0)):
    atm = AtmosphereTable.frozen_at(frozen_at) if frozen_at is not None else AtmosphereTable.standard()
    return FlightModel.build(tab, atm, mass_kg=mass, iy_kg_m2=iy, cg_m=cg, gravity_m_s2=G)


def test_ballistic_parabola():
    """Aerodynamics off: x = V cos(g0) t, h = h0 + V sin(g0) t - g t^2 / 2 exactly (RK4 integrates
    a quadratic without truncation error). Tolerance 1e-6 m over 10 s, as required."""
    m = model(table())
    v, gam = 60.0, math.radians(20.0)
    y0 = initial_state(v, math.radians(8.0), gam, 0.0, 500.0)
    r = integrate_batch(m, y0[None], t_end_s=10.0, dt_s=0.013, output_interval_s=0.05)
    t = r.time_s
    assert np.max(np.abs(r.states[0, :, 4] - v * math.cos(gam) * t)) < 1e-6
    assert np.max(np.abs(r.states[0, :, 5] - (500.0 + v * math.sin(gam) * t - 0.5 * G * t**2))) < 1e-6


def test_ground_crossing_interpolated():
    """The impact time of the same parabola, t = (vz + sqrt(vz^2 + 2 g h0)) / g, is found on the
    step's Hermite polynomial to 1e-9 s, not rounded to the step."""
    m = model(table())
    v, gam = 60.0, math.radians(20.0)
    y0 = initial_state(v, 0.0, gam, 0.0, 500.0)
    r = integrate_batch(m, y0[None], t_end_s=30.0, dt_s=0.05, output_interval_s=0.1)
    vz = v * math.sin(gam)
    t_hit = (vz + math.sqrt(vz**2 + 2 * G * 500.0)) / G
    assert r.status[0] == STATUS_GROUND
    assert r.stop_time_s[0] == pytest.approx(t_hit, abs=1e-9)
    assert r.final_states[0, 4] == pytest.approx(v * math.cos(gam) * t_hit, abs=1e-7)
    assert np.all(np.isnan(r.states[0, r.time_s > t_hit]))


def test_steady_glide_equilibrium():
    """Constant CL, CD (no moment): the glide settles on gamma = -atan(CD/CL) and
    V = sqrt(2 m g cos(gamma) / (rho S CL)) — the equilibrium of lift, drag and weight.
    Tolerances 1e-5 rad and 1e-5 relative after the phugoid has damped (400 s)."""
    cl, cd, h0 = 0.5, 0.05, 3000.0
    rho = float(standard_atmosphere(h0).density_kg_m3)
    gam = -math.atan(cd / cl)
    v_eq = math.sqrt(2 * G * math.cos(gam) / (rho * S * cl))
    m = model(table(cl, cd), frozen_at=h0)
    y0 = initial_state(1.05 * v_eq, gam, gam, 0.0, h0)  # 5 % fast: a phugoid to damp
    r = integrate_batch(m, y0[None], t_end_s=400.0, dt_s=0.01, output_interval_s=1.0)
    u, w, q, th, x, h = r.states[0, -1]
    vx, vz = u * math.cos(th) + w * math.sin(th), u * math.sin(th) - w * math.cos(th)
    assert math.atan2(vz, vx) == pytest.approx(gam, abs=1e-5)
    assert math.hypot(vx, vz) == pytest.approx(v_eq, rel=1e-5)


def test_lanchester_phugoid_period():
    """Drag-free flight at constant CL (trimmed, Cm = Cm_q = 0): small oscillations about level
    flight have Lanchester's period T = pi sqrt(2) V / g. Tolerance 1e-3 relative."""
    cl, h0 = 0.4, 1000.0
    rho = float(standard_atmosphere(h0).density_kg_m3)
    v_trim = math.sqrt(2 * G / (rho * S * cl))
    m = model(table(cl), frozen_at=h0)
    y0 = initial_state(1.001 * v_trim, 0.0, 0.0, 0.0, h0)
    r = integrate_batch(m, y0[None], t_end_s=80.0, dt_s=0.005, output_interval_s=0.005)
    u, w, th = r.states[0, :, 0], r.states[0, :, 1], r.states[0, :, 3]
    vz = u * np.sin(th) - w * np.cos(th)
    i = np.flatnonzero((vz[:-1] < 0) & (vz[1:] >= 0))
    t = r.time_s
    crossings = t[i] - vz[i] * (t[i + 1] - t[i]) / (vz[i + 1] - vz[i])
    period = np.mean(np.diff(crossings))
    assert len(crossings) >= 4
    assert period == pytest.approx(math.pi * math.sqrt(2) * v_trim / G, rel=1e-3)


def test_energy_conserved_without_drag():
    """Drag off, frozen atmosphere, no aerodynamic moment: lift is normal to the velocity, so
    m V^2/2 + m g h (and I q^2/2, with q constant) is conserved. Lift varies with alpha as the body
    rotates, so the path is far from trivial. Tolerance 1e-6 relative over 10 s."""
    m = model(table(cl=lambda a: 2 * math.pi * np.sin(a) * np.cos(a)), frozen_at=500.0)
    y0 = initial_state(60.0, math.radians(8.0), 0.0, 0.3, 500.0)
    r = integrate_batch(m, y0[None], t_end_s=10.0, dt_s=0.002, output_interval_s=0.01)
    u, w, q, th, x, h = r.states[0].T
    energy = 0.5 * (u**2 + w**2) + G * h + 0.5 * 0.01 * q**2
    assert np.max(np.abs(energy / energy[0] - 1.0)) < 1e-6
    assert np.ptp(r.states[0, :, 5]) > 50.0  # the path really climbs and falls


def realistic_table():
    """A stable glider-like table: lift slope 3 /rad with a stall bend, drag polar, restoring
    moment about the reference point and pitch damping."""
    return table(cl=lambda a: 3.0 * np.sin(a) * np.cos(a), cd=lambda a: 0.03 + 0.8 * np.sin(a) ** 2,
                 cm=lambda a: -0.3 * np.sin(a), cmq=-3.0)


def test_batch_matches_scipy_reference():
    """Fixed-step RK4 (dt = 2 ms) against SciPy RK45 at rtol 1e-10 on the same right-hand side,
    standard atmosphere, offset cg: states agree to 1e-6 (relative to their scale) over 10 s,
    on an output grid (0.05 s) that is not a multiple of the step."""
    m = model(realistic_table(), cg=(-0.01, 0.005))
    y0 = initial_state(60.0, math.radians(8.0), 0.0, 0.0, 500.0)
    r = integrate_batch(m, y0[None], t_end_s=10.0, dt_s=0.0023, output_interval_s=0.05)
    ref = solve_reference(m, y0, t_end_s=10.0, t_eval_s=r.time_s)
    scale = np.array([60.0, 60.0, 1.0, 1.0, 600.0, 500.0])
    err = np.abs(r.states[0] - ref.y.T) / scale
    assert np.max(err) < 1e-6


def test_batch_is_samplewise():
    """A batch of different flights gives, row by row, the flights done one at a time; CL/CD
    factors act as scaled tables."""
    m = model(realistic_table())
    y0 = np.array([initial_state(v, math.radians(p), 0.0, 0.0, 500.0) for v, p in [(40, 4), (60, 8), (80, -4)]])
    fac = np.array([[1.02, 0.98, 1.0, 0.0], [1.0, 1.0, 1.0, 0.0], [0.99, 1.01, 1.01, 1.5]])
    kw = dict(t_end_s=5.0, dt_s=0.005, output_interval_s=0.1)
    for kernel in ("block", "reference"):  # each kernel: a flight is the same alone or in a batch, to the bit
        batch = integrate_batch(m, y0, factors=fac, kernel=kernel, **kw)
        for i in range(3):
            one = integrate_batch(m, y0[i : i + 1], factors=fac[i : i + 1], kernel=kernel, **kw)
            np.testing.assert_array_equal(batch.states[i], one.states[0])
    # by default a single flight takes the reference kernel and a batch the block kernel: 1e-12 apart
    batch = integrate_batch(m, y0, factors=fac, **kw)
    for i in range(3):
        one = integrate_batch(m, y0[i : i + 1], factors=fac[i : i + 1], **kw)
        np.testing.assert_allclose(batch.states[i], one.states[0], rtol=1e-12, atol=1e-12)
    base = realistic_table()
    scaled = AeroTable(base.alpha_rad, base.log10_reynolds, 1.02 * base.cl, 0.98 * base.cd, base.cm, base.cmq_per_rad,
                       S, C)
    direct = integrate_batch(model(scaled), y0[:1], t_end_s=5.0, dt_s=0.005, output_interval_s=0.1)
    np.testing.assert_allclose(batch.states[0], direct.states[0], rtol=1e-12, atol=1e-12)


def test_moment_transfer_consistent():
    """A table about one reference point flown with the cg elsewhere gives the same pitch
    acceleration as the table transferred to the cg (AeroTable.with_moment_reference), at the
    table's own angles where no interpolation enters: the two moment-transfer codes agree to 1e-9."""
    from tailglide.flight.dynamics import derivatives

    r = realistic_table()
    base = AeroTable(r.alpha_rad, r.log10_reynolds, r.cl, r.cd, r.cm, -3.0, S, C,
                     moment_reference_m=np.array([0.02, 0.01]))
    cg = (-0.015, -0.004)
    offset, moved = model(base, cg=cg), model(base.with_moment_reference(np.array(cg)), cg=cg)
    for alpha in base.alpha_rad[300:420:7]:
        u, w = 60.0 * math.cos(alpha), 60.0 * math.sin(alpha)
        a = derivatives(u, w, 0.3, 0.1, 500.0, *offset.kernel_args, 1.0, 1.0, 1.0, 0.0)
        b = derivatives(u, w, 0.3, 0.1, 500.0, *moved.kernel_args, 1.0, 1.0, 1.0, 0.0)
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)


def test_invalid_arguments():
    m = model(table())
    with pytest.raises(ValueError, match="dt_s"):
        integrate_batch(m, np.zeros((1, 6)), t_end_s=1.0, dt_s=0.0, output_interval_s=0.1)
    with pytest.raises(ValueError, match="noise_keys"):
        integrate_batch(m, np.zeros((1, 6)), t_end_s=1.0, dt_s=0.01, output_interval_s=0.1,
                        noise_sigma_m_s_sqrt_s=(0.1, 0.1))

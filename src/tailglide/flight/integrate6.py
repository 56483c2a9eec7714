"""Fixed-step RK4 over a batch of 6-DOF flights, compiled and parallel over samples.

The same integrator family as :mod:`tailglide.flight.integrate`: classical RK4 at a fixed step,
output on a uniform grid by cubic Hermite interpolation between steps, the ground crossing by
bisection on the Hermite polynomial of h, the divergence status, and process noise on u and w from
the same counter-based streams (:func:`~tailglide.flight.integrate.normal_pair` of the flight's
key and step), so a flight's noise does not depend on the thread or chunk that flies it and a
symmetric 6-DOF flight with noise is the 3-DOF flight with the same noise.

**Attitude.** The quaternion is advanced on the rotation group (Runge–Kutta–Munthe-Kaas): within a
step from q_n the attitude is q_n (x) exp(sigma / 2), sigma a body rotation vector that starts at 0
and obeys d sigma/dt = omega + sigma x omega / 2 + sigma x (sigma x omega) / 12 (the inverse of the
differential of the exponential, truncated after the terms fourth-order RK needs); RK4 integrates
sigma with the other states, and the step ends at q_n (x) exp(sigma_1 / 2), renormalised to unit
length (a rounding-level correction: the exponential keeps the norm). The output grid interpolates
sigma by the Hermite polynomial of the step. In wings-level flight sigma is parallel to omega, the
cross products vanish, sigma is the pitch increment, and the step is the 3-DOF step on theta
exactly (up to rounding), which is how the two models agree to 1e-9.

**Wind** (:mod:`tailglide.wind`), as in 3-DOF: every RK4 stage gets the wind (w_x, w_y, w_h) of its
time, range and height (steady profile with its crosswind, 1-cosine gust); Dryden turbulence is
advanced once per step at the airspeed of the step's start from the flight's own counter-based
streams, its states held linearly between the step ends, with the lateral component v_g from a third
stream (the u_g and w_g streams do not depend on it). With wind the release (u, v, w) is relative to
the air. In calm air the flights are those of the still-air model bit for bit.

**Divergence.** As in 3-DOF, after each step a non-finite state or derivative, or a specific
kinetic energy 0.5 (V^2 + omega . I omega / m) above
:data:`~tailglide.flight.integrate.DIVERGENCE_ENERGY_RATIO` times the release energy, stops the
flight with status :data:`~tailglide.flight.integrate.STATUS_DIVERGED`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from tailglide import numba_cache  # noqa: F401  (registers the cache key over every kernel file)
from tailglide.flight import block6
from tailglide.flight.block import block_lanes
from tailglide.flight.dynamics import P_G, P_INV_MASS
from tailglide.flight.dynamics6 import (
    Q_IX,
    Q_IXZ,
    Q_IY,
    Q_IZ,
    FlightModel6,
    _attitude,
    _dexpinv,
    _qmul,
    dcm,
    derivatives6,
)
from tailglide.flight.integrate import (
    DIVERGENCE_ENERGY_RATIO,
    STATUS_DIVERGED,
    STATUS_FLYING,
    STATUS_GROUND,
    BatchResult,
    _hermite,
    choose_kernel,
)
from tailglide.flight.rk4 import ground_fraction, per_flight_inputs, time_grid
from tailglide.wind import dryden
from tailglide.wind.field import W_GUST, W_PROFILE, W_TURB, WindField, wind_vector
from tailglide.wind.streams import normal_pair, stream_key

__all__ = ["N_STATE", "N_TANGENT", "integrate_batch6", "_attitude", "_dexpinv", "_qmul"]

N_STATE, N_TANGENT = 13, 12  # (x, y, h, u, v, w, q0..q3, p, q, r); the same with sigma for q0..q3


@njit(cache=True, inline="always", error_model="numpy")
def _stage(z, qn, k, P, coef, air, k_cl, k_cd, k_cm, n_rho, wx, wy, wh):
    """Tangent derivatives ``k`` (12) at the tangent state ``z`` (sigma relative to ``qn``) in the
    wind (wx, wy, wh) [m/s] (earth axes, wh up)."""
    q0, q1, q2, q3 = _attitude(qn, z[6], z[7], z[8])
    du, dv, dw, dp, dq, dr, dx, dy, dh = derivatives6(z[3], z[4], z[5], z[9], z[10], z[11], z[2], q0, q1, q2, q3,
                                                      P, coef, air, k_cl, k_cd, k_cm, n_rho, wx, wy, wh)
    k[0], k[1], k[2], k[3], k[4], k[5] = dx, dy, dh, du, dv, dw
    k[6], k[7], k[8] = _dexpinv(z[6], z[7], z[8], z[9], z[10], z[11])
    k[9], k[10], k[11] = dp, dq, dr


@njit(cache=True, inline="always", error_model="numpy")
def _wind(W, prof, t, x, h, kc, ks, za, zb, c):
    """Wind (w_x, w_y, w_h) at fraction ``c`` of a step whose turbulence states go from ``za`` to
    ``zb`` (linear hold between the step ends, as in 3-DOF; the lateral states included)."""
    g = 1.0 - c
    return wind_vector(W, prof, t, x, h, kc, ks, g * za[0] + c * zb[0], g * za[1] + c * zb[1], g * za[2] + c * zb[2],
                       g * za[3] + c * zb[3], g * za[4] + c * zb[4])


@njit(cache=True, inline="always", error_model="numpy")
def _air_body(quat, u, v, w, wx, wy, wh):
    """Air-relative body velocity (u, v, w) - R^T (wx, wy, -wh) at attitude ``quat``."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = dcm(quat[0], quat[1], quat[2], quat[3])
    return (u - (r00 * wx + r10 * wy - r20 * wh), v - (r01 * wx + r11 * wy - r21 * wh),
            w - (r02 * wx + r12 * wy - r22 * wh))


@njit(cache=True, inline="always", error_model="numpy")
def _energy(z, P):
    """Specific kinetic energy 0.5 (V^2 + omega . I omega / m) of a tangent state [J/kg]."""
    p, q, r = z[9], z[10], z[11]
    rot = P[Q_IX] * p * p + P[Q_IY] * q * q + P[Q_IZ] * r * r - 2.0 * P[Q_IXZ] * p * r
    return 0.5 * (z[3] * z[3] + z[4] * z[4] + z[5] * z[5] + rot * P[P_INV_MASS])


@njit(cache=True, inline="always", error_model="numpy")
def _finite(z, f, quat):
    for j in range(N_TANGENT):
        if not (math.isfinite(z[j]) and math.isfinite(f[j])):
            return False
    return math.isfinite(quat[0]) and math.isfinite(quat[1]) and math.isfinite(quat[2]) and math.isfinite(quat[3])


@njit(cache=True, inline="always", error_model="numpy")
def _store(out, quat, zs, f, z1, f1, fe, dt, s):
    """Hermite state at fraction ``s`` of the step into ``out`` (13): sigma from (0, f) to (z1, fe)."""
    for j in range(6):
        out[j] = _hermite(zs[j], f[j], z1[j], f1[j], dt, s)
    for j in range(3):
        out[10 + j] = _hermite(zs[9 + j], f[9 + j], z1[9 + j], f1[9 + j], dt, s)
    sx = _hermite(0.0, f[6], z1[6], fe[0], dt, s)
    sy = _hermite(0.0, f[7], z1[7], fe[1], dt, s)
    sz = _hermite(0.0, f[8], z1[8], fe[2], dt, s)
    a0, a1, a2, a3 = _attitude(quat, sx, sy, sz)
    n = 1.0 / math.sqrt(a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3)
    out[6], out[7], out[8], out[9] = a0 * n, a1 * n, a2 * n, a3 * n


@njit(cache=True, parallel=True, nogil=True, error_model="numpy")
def _integrate6(y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, W, prof, wind_fac, lateral, states,
                final, t_stop, status, alpha_max, wind_out):
    """One sample at a time, samples spread over the threads."""
    for i in prange(y0.shape[0]):
        _fly6(i, y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, W, prof, wind_fac, lateral, states,
              final, t_stop, status, alpha_max, wind_out)


@njit(cache=True, nogil=True, error_model="numpy")
def _integrate6_serial(y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, W, prof, wind_fac, lateral,
                       states, final, t_stop, status, alpha_max, wind_out):
    """:func:`_integrate6` on the calling thread."""
    for i in range(y0.shape[0]):
        _fly6(i, y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, W, prof, wind_fac, lateral, states,
              final, t_stop, status, alpha_max, wind_out)


@njit(cache=True, nogil=True, error_model="numpy")
def _fly6(i, y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, W, prof, wind_fac, lateral, states, final,
          t_stop, status, alpha_max, wind_out):
    """Sample ``i`` into the output arrays (see the module docstring)."""
    n_out = t_out.size
    sq_dt = math.sqrt(dt)
    half = 0.5 * dt
    k_cl, k_cd, k_cm, n_rho = factors[i, 0], factors[i, 1], factors[i, 2], factors[i, 3]
    noisy = noise[0] > 0.0 or noise[1] > 0.0
    key = keys[i]
    windy = W[W_PROFILE] != 0.0 or W[W_TURB] != 0.0 or W[W_GUST] != 0.0
    turbulent = W[W_TURB] != 0.0
    record = wind_out.shape[1] > 0
    kc, ks = wind_fac[i, 0], wind_fac[i, 1]
    z, f, z1, f1, zt = np.empty(12), np.empty(12), np.empty(12), np.empty(12), np.empty(12)
    k2, k3, k4, fe = np.empty(12), np.empty(12), np.empty(12), np.empty(3)
    quat, quat1, row = np.empty(4), np.empty(4), np.empty(13)
    g0, g1 = np.zeros(dryden.N_STATES), np.zeros(dryden.N_STATES)
    tkeys = np.empty(3 if lateral else 2, dtype=np.uint64)
    if turbulent:
        dryden.start(g0, key, lateral)
        for j in range(tkeys.size):
            tkeys[j] = stream_key(key, j)
    for j in range(6):
        z[j] = y0[i, j]
    for j in range(3):
        z[6 + j] = 0.0
        z[9 + j] = y0[i, 10 + j]
    nq = 1.0 / math.sqrt(y0[i, 6] ** 2 + y0[i, 7] ** 2 + y0[i, 8] ** 2 + y0[i, 9] ** 2)
    for j in range(4):
        quat[j] = y0[i, 6 + j] * nq
    wx0 = wy0 = wh0 = 0.0
    if windy:  # the release velocity is air-relative: the tail leaves with the air's velocity added
        wx0, wy0, wh0 = _wind(W, prof, 0.0, z[0], z[2], kc, ks, g0, g0, 0.0)
        ua, va, wa = _air_body(quat, 0.0, 0.0, 0.0, wx0, wy0, wh0)
        z[3], z[4], z[5] = z[3] - ua, z[4] - va, z[5] - wa
    _stage(z, quat, f, P, coef, air, k_cl, k_cd, k_cm, n_rho, wx0, wy0, wh0)
    ua, va, wa = _air_body(quat, z[3], z[4], z[5], wx0, wy0, wh0)
    amax = abs(math.atan2(wa, ua))
    e_max = DIVERGENCE_ENERGY_RATIO * (_energy(z, P) + P[P_G] * max(z[2], 0.0))
    k = 0
    while k < n_out and t_out[k] <= 0.0:
        for j in range(6):
            states[i, k, j] = z[j]
        for j in range(4):
            states[i, k, 6 + j] = quat[j]
        for j in range(3):
            states[i, k, 10 + j] = z[9 + j]
        if record:
            wind_out[i, k, 0], wind_out[i, k, 1], wind_out[i, k, 2] = wx0, wy0, wh0
        k += 1
    t = 0.0
    status[i] = STATUS_FLYING
    t_stop[i] = n_steps * dt
    if not _finite(z, f, quat) or _energy(z, P) > e_max:
        status[i] = STATUS_DIVERGED
        t_stop[i] = 0.0
    wx = wy = wh = wx1 = wy1 = wh1 = 0.0
    for n in range(n_steps if status[i] == STATUS_FLYING else 0):
        if turbulent:  # exact filter step at the airspeed of the step's start, held over the step
            ua, va, wa = _air_body(quat, z[3], z[4], z[5], wx0, wy0, wh0)
            for j in range(dryden.N_STATES):
                g1[j] = g0[j]
            dryden.advance(g1, tkeys, n, math.sqrt(ua * ua + va * va + wa * wa), z[2], dt)
        t1 = (n + 1) * dt
        for j in range(12):
            zt[j] = z[j] + half * f[j]
        if windy:
            wx, wy, wh = _wind(W, prof, t + half, zt[0], zt[2], kc, ks, g0, g1, 0.5)
        _stage(zt, quat, k2, P, coef, air, k_cl, k_cd, k_cm, n_rho, wx, wy, wh)
        for j in range(12):
            zt[j] = z[j] + half * k2[j]
        if windy:
            wx, wy, wh = _wind(W, prof, t + half, zt[0], zt[2], kc, ks, g0, g1, 0.5)
        _stage(zt, quat, k3, P, coef, air, k_cl, k_cd, k_cm, n_rho, wx, wy, wh)
        for j in range(12):
            zt[j] = z[j] + dt * k3[j]
        if windy:
            wx, wy, wh = _wind(W, prof, t1, zt[0], zt[2], kc, ks, g0, g1, 1.0)
        _stage(zt, quat, k4, P, coef, air, k_cl, k_cd, k_cm, n_rho, wx, wy, wh)
        for j in range(12):
            z1[j] = z[j] + dt / 6.0 * (f[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        if noisy:
            n_u, n_w = normal_pair(key, n)
            z1[3] += noise[0] * sq_dt * n_u
            z1[5] += noise[1] * sq_dt * n_w
        a0, a1, a2, a3 = _attitude(quat, z1[6], z1[7], z1[8])
        nq = 1.0 / math.sqrt(a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3)
        quat1[0], quat1[1], quat1[2], quat1[3] = a0 * nq, a1 * nq, a2 * nq, a3 * nq
        fe[0], fe[1], fe[2] = _dexpinv(z1[6], z1[7], z1[8], z1[9], z1[10], z1[11])
        s1x, s1y, s1z = z1[6], z1[7], z1[8]
        z1[6] = z1[7] = z1[8] = 0.0
        if windy:
            wx1, wy1, wh1 = _wind(W, prof, t1, z1[0], z1[2], kc, ks, g0, g1, 1.0)
        _stage(z1, quat1, f1, P, coef, air, k_cl, k_cd, k_cm, n_rho, wx1, wy1, wh1)
        if not _finite(z1, f1, quat1) or _energy(z1, P) > e_max:
            status[i] = STATUS_DIVERGED
            t_stop[i] = t
            break
        z1[6], z1[7], z1[8] = s1x, s1y, s1z  # for the Hermite of sigma over this step
        s_end = 1.0
        landed = z1[2] < 0.0 and z[2] >= 0.0
        if landed:
            s_end = ground_fraction(z[2], f[2], z1[2], f1[2], dt)
        t_end = t + s_end * dt
        while k < n_out and t_out[k] <= t_end + 1e-9 * dt:  # as the 3-DOF kernels: 1e-12 dt is below the rounding of t
            s = (t_out[k] - t) / dt
            _store(row, quat, z, f, z1, f1, fe, dt, s)
            for j in range(13):
                states[i, k, j] = row[j]
            if record:
                wind_out[i, k, 0], wind_out[i, k, 1], wind_out[i, k, 2] = _wind(W, prof, t_out[k], row[0], row[2], kc,
                                                                                ks, g0, g1, s)
            k += 1
        ua, wa = z1[3], z1[5]
        if windy:
            ua, _, wa = _air_body(quat1, z1[3], z1[4], z1[5], wx1, wy1, wh1)
        a = abs(math.atan2(wa, ua))
        if a > amax:
            amax = a
        if landed:
            _store(row, quat, z, f, z1, f1, fe, dt, s_end)
            for j in range(13):
                final[i, j] = row[j]
            final[i, 2] = 0.0
            status[i] = STATUS_GROUND
            t_stop[i] = t_end
            break
        for j in range(12):
            z[j] = z1[j]
            f[j] = f1[j]
        z[6] = z[7] = z[8] = 0.0
        for j in range(4):
            quat[j] = quat1[j]
        if turbulent:
            for j in range(dryden.N_STATES):
                g0[j] = g1[j]
        wx0, wy0, wh0 = wx1, wy1, wh1
        t = t1
    if status[i] != STATUS_GROUND:  # flying at the end, or the last good state of a diverged flight
        for j in range(6):
            final[i, j] = z[j]
        for j in range(4):
            final[i, 6 + j] = quat[j]
        for j in range(3):
            final[i, 10 + j] = z[9 + j]
    while k < n_out:
        for j in range(13):
            states[i, k, j] = np.nan
        if record:
            for j in range(3):
                wind_out[i, k, j] = np.nan
        k += 1
    alpha_max[i] = amax


def integrate_batch6(
    model: FlightModel6,
    initial_states: np.ndarray,
    *,
    t_end_s: float,
    dt_s: float,
    output_interval_s: float,
    factors: np.ndarray | None = None,
    noise_sigma_m_s_sqrt_s: tuple[float, float] = (0.0, 0.0),
    noise_keys: np.ndarray | None = None,
    wind: WindField | None = None,
    wind_factors: np.ndarray | None = None,
    record_wind: bool = False,
    lateral_turbulence: bool = True,
    kernel: str = "auto",
) -> BatchResult:
    """Fly ``initial_states`` (shape ``(N, 13)``, the order of
    :data:`~tailglide.flight.dynamics6.STATE_NAMES`) to ``t_end_s`` or the ground.

    The arguments are those of :func:`tailglide.flight.integrate.integrate_batch`: ``wind`` (default
    calm; with wind the release body velocity (u, v, w) is relative to the air), ``wind_factors``
    (N, 2) the steady-wind deviation (k_W cos(delta_psi), k_W sin(delta_psi)), ``record_wind`` the
    wind at the output times in ``wind_m_s``. All three components are flown; with turbulence the
    lateral Dryden component v_g is generated too (a third stream) unless ``lateral_turbulence`` is
    False (then v_g = 0 and u_g, w_g are those of the 3-DOF flight of the same key).
    The :class:`~tailglide.flight.integrate.BatchResult` holds 13 states per row; its
    ``alpha_max_rad`` is taken from the air-relative body velocity at the step ends.
    ``kernel`` ("auto", "block" or "reference") chooses the block (structure-of-arrays, SIMD) kernel
    of :mod:`tailglide.flight.block6` or this module's one-sample-at-a-time kernel, as
    ``integrate_batch``'s: the block kernel flies calm air only (with wind the reference kernel
    flies); "auto" takes the reference kernel for a batch smaller than the thread pool and the block
    kernel otherwise; a campaign asks for "block" so that a flight does not depend on its chunk.
    """
    y0 = np.ascontiguousarray(np.atleast_2d(initial_states), dtype=float)
    n = y0.shape[0]
    if y0.shape[1] != N_STATE:
        raise ValueError(f"initial_states: shape {y0.shape}; allowed: (N, {N_STATE})")
    norms = np.linalg.norm(y0[:, 6:10], axis=1)
    if not np.all(norms > 0):
        raise ValueError("initial_states: the quaternion (columns 6-9) must be non-zero")
    n_steps, dt, t_out = time_grid(n, t_end_s, dt_s, output_interval_s, n_variables=N_STATE + (3 if record_wind else 0))
    fac, noise, keys, wf = per_flight_inputs(n, factors, noise_sigma_m_s_sqrt_s, noise_keys, wind_factors)
    wind = wind if wind is not None else WindField.calm()
    wind_out = np.empty((n, t_out.size if record_wind and wind.windy else 0, 3))
    states = np.empty((n, t_out.size, N_STATE))
    final = np.empty((n, N_STATE))
    t_stop = np.empty(n)
    status = np.empty(n, dtype=np.int8)
    alpha_max = np.empty(n)
    kernel, serial, threads = choose_kernel(kernel, n, wind.windy)
    if kernel == "block":
        run = block6.integrate_blocks6_serial if serial else block6.integrate_blocks6
        run(y0, t_out, dt, n_steps, *model.kernel_args, fac, noise, keys, states, final, t_stop, status, alpha_max,
            block_lanes(n, threads))
        return BatchResult(t_out, states, final, t_stop, status, alpha_max, None)
    run = _integrate6_serial if serial else _integrate6
    run(y0, t_out, dt, n_steps, *model.kernel_args, fac, noise, keys, *wind.kernel_args, wf,
           bool(lateral_turbulence), states, final, t_stop, status, alpha_max, wind_out)
    return BatchResult(t_out, states, final, t_stop, status, alpha_max, wind_out if wind_out.shape[1] else None)

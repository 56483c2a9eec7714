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

**Divergence.** As in 3-DOF, after each step a non-finite state or derivative, or a specific
kinetic energy 0.5 (V^2 + omega . I omega / m) above
:data:`~tailglide.flight.integrate.DIVERGENCE_ENERGY_RATIO` times the release energy, stops the
flight with status :data:`~tailglide.flight.integrate.STATUS_DIVERGED`.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

from tailglide import numba_cache  # noqa: F401  (registers the cache key over every kernel file)
from tailglide.flight.budget import check_batch
from tailglide.flight.dynamics import P_G, P_INV_MASS
from tailglide.flight.dynamics6 import Q_IX, Q_IXZ, Q_IY, Q_IZ, FlightModel6, derivatives6
from tailglide.flight.integrate import (
    DIVERGENCE_ENERGY_RATIO,
    STATUS_DIVERGED,
    STATUS_FLYING,
    STATUS_GROUND,
    BatchResult,
    _hermite,
    normal_pair,
)

N_STATE, N_TANGENT = 13, 12  # (x, y, h, u, v, w, q0..q3, p, q, r); the same with sigma for q0..q3


@njit(cache=True, inline="always", error_model="numpy")
def _exp_half(sx, sy, sz):
    """Unit quaternion exp(sigma / 2) of the rotation vector sigma [rad] (Taylor series for
    |sigma| < 0.2, exact to double precision, else the library functions)."""
    s2 = sx * sx + sy * sy + sz * sz
    a2 = 0.25 * s2
    if a2 < 0.01:
        c = 1.0 - a2 / 2.0 * (1.0 - a2 / 12.0 * (1.0 - a2 / 30.0 * (1.0 - a2 / 56.0 * (1.0 - a2 / 90.0))))
        k = 0.5 * (1.0 - a2 / 6.0 * (1.0 - a2 / 20.0 * (1.0 - a2 / 42.0 * (1.0 - a2 / 72.0 * (1.0 - a2 / 110.0)))))
    else:
        a = math.sqrt(a2)
        c, k = math.cos(a), 0.5 * math.sin(a) / a
    return c, k * sx, k * sy, k * sz


@njit(cache=True, inline="always", error_model="numpy")
def _qmul(a0, a1, a2, a3, b0, b1, b2, b3):
    """Quaternion product a (x) b."""
    return (a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3, a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1, a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0)


@njit(cache=True, inline="always", error_model="numpy")
def _attitude(qn, sx, sy, sz):
    """q_n (x) exp(sigma / 2)."""
    e0, e1, e2, e3 = _exp_half(sx, sy, sz)
    return _qmul(qn[0], qn[1], qn[2], qn[3], e0, e1, e2, e3)


@njit(cache=True, inline="always", error_model="numpy")
def _dexpinv(sx, sy, sz, wx, wy, wz):
    """d sigma/dt = omega + sigma x omega / 2 + sigma x (sigma x omega) / 12."""
    cx, cy, cz = sy * wz - sz * wy, sz * wx - sx * wz, sx * wy - sy * wx
    ddx, ddy, ddz = sy * cz - sz * cy, sz * cx - sx * cz, sx * cy - sy * cx
    return wx + 0.5 * cx + ddx / 12.0, wy + 0.5 * cy + ddy / 12.0, wz + 0.5 * cz + ddz / 12.0


@njit(cache=True, inline="always", error_model="numpy")
def _stage(z, qn, k, P, coef, air, k_cl, k_cd, k_cm, n_rho, wind):
    """Tangent derivatives ``k`` (12) at the tangent state ``z`` (sigma relative to ``qn``)."""
    q0, q1, q2, q3 = _attitude(qn, z[6], z[7], z[8])
    du, dv, dw, dp, dq, dr, dx, dy, dh = derivatives6(z[3], z[4], z[5], z[9], z[10], z[11], z[2], q0, q1, q2, q3,
                                                      P, coef, air, k_cl, k_cd, k_cm, n_rho, wind[0], wind[1],
                                                      wind[2])
    k[0], k[1], k[2], k[3], k[4], k[5] = dx, dy, dh, du, dv, dw
    k[6], k[7], k[8] = _dexpinv(z[6], z[7], z[8], z[9], z[10], z[11])
    k[9], k[10], k[11] = dp, dq, dr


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
def _integrate6(y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, wind, states, final, t_stop, status,
                alpha_max):
    """One sample at a time, samples spread over the threads."""
    for i in prange(y0.shape[0]):
        _fly6(i, y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, wind, states, final, t_stop, status,
              alpha_max)


@njit(cache=True, nogil=True, error_model="numpy")
def _integrate6_serial(y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, wind, states, final, t_stop,
                       status, alpha_max):
    """:func:`_integrate6` on the calling thread."""
    for i in range(y0.shape[0]):
        _fly6(i, y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, wind, states, final, t_stop, status,
              alpha_max)


@njit(cache=True, nogil=True, error_model="numpy")
def _fly6(i, y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, wind, states, final, t_stop, status,
          alpha_max):
    """Sample ``i`` into the output arrays (see the module docstring)."""
    n_out = t_out.size
    sq_dt = math.sqrt(dt)
    half = 0.5 * dt
    k_cl, k_cd, k_cm, n_rho = factors[i, 0], factors[i, 1], factors[i, 2], factors[i, 3]
    noisy = noise[0] > 0.0 or noise[1] > 0.0
    key = keys[i]
    z, f, z1, f1, zt = np.empty(12), np.empty(12), np.empty(12), np.empty(12), np.empty(12)
    k2, k3, k4, fe = np.empty(12), np.empty(12), np.empty(12), np.empty(3)
    quat, quat1, row = np.empty(4), np.empty(4), np.empty(13)
    for j in range(6):
        z[j] = y0[i, j]
    for j in range(3):
        z[6 + j] = 0.0
        z[9 + j] = y0[i, 10 + j]
    nq = 1.0 / math.sqrt(y0[i, 6] ** 2 + y0[i, 7] ** 2 + y0[i, 8] ** 2 + y0[i, 9] ** 2)
    for j in range(4):
        quat[j] = y0[i, 6 + j] * nq
    _stage(z, quat, f, P, coef, air, k_cl, k_cd, k_cm, n_rho, wind)
    amax = abs(math.atan2(z[5], z[3]))
    e_max = DIVERGENCE_ENERGY_RATIO * (_energy(z, P) + P[P_G] * max(z[2], 0.0))
    k = 0
    while k < n_out and t_out[k] <= 0.0:
        for j in range(6):
            states[i, k, j] = z[j]
        for j in range(4):
            states[i, k, 6 + j] = quat[j]
        for j in range(3):
            states[i, k, 10 + j] = z[9 + j]
        k += 1
    t = 0.0
    status[i] = STATUS_FLYING
    t_stop[i] = n_steps * dt
    if not _finite(z, f, quat) or _energy(z, P) > e_max:
        status[i] = STATUS_DIVERGED
        t_stop[i] = 0.0
    for n in range(n_steps if status[i] == STATUS_FLYING else 0):
        for j in range(12):
            zt[j] = z[j] + half * f[j]
        _stage(zt, quat, k2, P, coef, air, k_cl, k_cd, k_cm, n_rho, wind)
        for j in range(12):
            zt[j] = z[j] + half * k2[j]
        _stage(zt, quat, k3, P, coef, air, k_cl, k_cd, k_cm, n_rho, wind)
        for j in range(12):
            zt[j] = z[j] + dt * k3[j]
        _stage(zt, quat, k4, P, coef, air, k_cl, k_cd, k_cm, n_rho, wind)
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
        _stage(z1, quat1, f1, P, coef, air, k_cl, k_cd, k_cm, n_rho, wind)
        if not _finite(z1, f1, quat1) or _energy(z1, P) > e_max:
            status[i] = STATUS_DIVERGED
            t_stop[i] = t
            break
        z1[6], z1[7], z1[8] = s1x, s1y, s1z  # for the Hermite of sigma over this step
        s_end = 1.0
        landed = z1[2] < 0.0 and z[2] >= 0.0
        if landed:
            lo, hi = 0.0, 1.0
            for _ in range(42):
                mid = 0.5 * (lo + hi)
                if _hermite(z[2], f[2], z1[2], f1[2], dt, mid) >= 0.0:
                    lo = mid
                else:
                    hi = mid
            s_end = 0.5 * (lo + hi)
        t_end = t + s_end * dt
        while k < n_out and t_out[k] <= t_end + 1e-12 * dt:
            _store(row, quat, z, f, z1, f1, fe, dt, (t_out[k] - t) / dt)
            for j in range(13):
                states[i, k, j] = row[j]
            k += 1
        a = abs(math.atan2(z1[5], z1[3]))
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
        t = (n + 1) * dt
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
    wind_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> BatchResult:
    """Fly ``initial_states`` (shape ``(N, 13)``, the order of
    :data:`~tailglide.flight.dynamics6.STATE_NAMES`) to ``t_end_s`` or the ground.

    The arguments are those of :func:`tailglide.flight.integrate.integrate_batch`; ``wind_m_s``
    is a steady, uniform wind (w_x, w_y, w_h) in earth axes [m/s] (h up), (0, 0, 0) by default.
    The :class:`~tailglide.flight.integrate.BatchResult` holds 13 states per row; its
    ``alpha_max_rad`` is taken from the inertial body velocity (the air-relative one in still air).
    """
    y0 = np.ascontiguousarray(np.atleast_2d(initial_states), dtype=float)
    n = y0.shape[0]
    if y0.shape[1] != N_STATE:
        raise ValueError(f"initial_states: shape {y0.shape}; allowed: (N, {N_STATE})")
    for name, value in (("t_end_s", t_end_s), ("dt_s", dt_s), ("output_interval_s", output_interval_s)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r}: allowed: a finite value > 0")
    norms = np.linalg.norm(y0[:, 6:10], axis=1)
    if not np.all(norms > 0):
        raise ValueError("initial_states: the quaternion (columns 6-9) must be non-zero")
    check_batch(n, t_end_s, dt_s, output_interval_s, n_variables=N_STATE)
    n_steps = int(math.ceil(t_end_s / dt_s - 1e-9))
    dt = t_end_s / n_steps
    n_out = int(math.floor(t_end_s / output_interval_s + 1e-9)) + 1
    t_out = np.arange(n_out) * output_interval_s
    if t_out[-1] < t_end_s - 1e-9 * t_end_s:
        t_out = np.append(t_out, t_end_s)
    if factors is None:
        fac = np.ones((n, 4))
        fac[:, 3] = 0.0
    else:
        fac = np.ascontiguousarray(factors, dtype=float)
    if fac.shape != (n, 4):
        raise ValueError(f"factors: shape {fac.shape}; allowed: ({n}, 4)")
    noise = np.asarray(noise_sigma_m_s_sqrt_s, dtype=float).reshape(2)
    if np.any(noise < 0) or not np.all(np.isfinite(noise)):
        raise ValueError(f"noise_sigma_m_s_sqrt_s = {tuple(noise)}: allowed: finite values >= 0")
    if noise_keys is None:
        if np.any(noise > 0):
            raise ValueError("noise_keys: required when process noise is on")
        noise_keys = np.zeros(n, dtype=np.uint64)
    keys = np.ascontiguousarray(noise_keys, dtype=np.uint64)
    if keys.shape != (n,):
        raise ValueError(f"noise_keys: shape {keys.shape}; allowed: ({n},)")
    wind = np.asarray(wind_m_s, dtype=float).reshape(3)
    if not np.all(np.isfinite(wind)):
        raise ValueError(f"wind_m_s = {tuple(wind)}: allowed: finite values")
    states = np.empty((n, t_out.size, N_STATE))
    final = np.empty((n, N_STATE))
    t_stop = np.empty(n)
    status = np.empty(n, dtype=np.int8)
    alpha_max = np.empty(n)
    kernel = _integrate6_serial if n < numba.get_num_threads() else _integrate6
    kernel(y0, t_out, dt, n_steps, *model.kernel_args, fac, noise, keys, wind, states, final, t_stop, status,
           alpha_max)
    return BatchResult(t_out, states, final, t_stop, status, alpha_max)

"""Fixed-step RK4 over a batch of flights, compiled and parallel over samples.

:func:`integrate_batch` runs the block kernel of :mod:`tailglide.flight.block` (samples in blocks,
SIMD lanes) for batches in calm air, and the kernel of this module, one sample at a time, for single
flights and in wind; the latter is also the former's reference (``kernel=``). Both follow the rules
below and agree to ~1e-13 relative.

Each flight is integrated with the classical fourth-order Runge–Kutta method at a fixed step. The
state is reported on a separate uniform output grid by cubic Hermite interpolation between steps
(the derivative at each step end is the next step's first stage, so this costs nothing), and the
ground crossing h = 0 is found on the same Hermite polynomial (bisection to 1e-12 of a step), not
taken as the last step.

Process noise (the paper's eq 6, system-model deviation) enters as a random walk on u and w: after
each step ``u += sigma_u sqrt(dt) N(0,1)`` and likewise for w, with sigma in m/s/sqrt(s), so the
spread does not depend on the step. The normal deviates come from a counter-based generator
(SplitMix64 of the flight's 64-bit key and the step number, Box–Muller), so a flight's noise depends
only on its key — not on which thread, chunk or worker flies it.

A flight whose state stops being numerically meaningful is stopped with status
:data:`STATUS_DIVERGED`: after each step, a non-finite state or derivative, or a specific kinetic
energy 0.5 V^2 + 0.5 (I_y/m) q^2 above :data:`DIVERGENCE_ENERGY_RATIO` times the specific energy at
release 0.5 V0^2 + 0.5 (I_y/m) q0^2 + g h0 (ten times the speed an unpowered glider can reach),
ends it at the last good step; its outputs after that are NaN. Nothing else changes: a flight that
does not diverge is integrated exactly as without the check.

Wind (:mod:`tailglide.wind`): at every RK4 stage the right-hand side gets the wind of that stage's
time, range and height (steady profile and gust evaluated there). Dryden turbulence is advanced once
per step by its exact discretisation at the airspeed of the step's start (held over the step), from
the flight's own counter-based streams (keys derived from the flight's key, counter = step number);
between the step ends its filter states are held linearly (stages at half a step take the mean of
the two ends), so the wind is continuous in time and the derivative at a step's end is the next
step's first stage. With wind the initial state's (u, w) is the velocity relative to the air at
release: the kernel adds the wind there, so the tail leaves at the given airspeed and angle of
attack. In calm air none of this runs and the flights are those of the still-air model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange

from tailglide import numba_cache  # noqa: F401  (registers the cache key over every kernel file)
from tailglide.flight import block
from tailglide.flight.dynamics import P_G, P_INV_IY, P_INV_MASS, FlightModel, derivatives_air
from tailglide.flight.rk4 import (  # noqa: F401  (STATE_NAMES and the statuses: re-exported)
    DIVERGENCE_ENERGY_RATIO,
    STATE_NAMES,
    STATUS_DIVERGED,
    STATUS_FLYING,
    STATUS_GROUND,
    _diverged,
    _hermite,
    _rotate,
    ground_fraction,
    per_flight_inputs,
    time_grid,
)
from tailglide.wind import dryden
from tailglide.wind.field import W_GUST, W_PROFILE, W_TURB, WindField, wind_vector
from tailglide.wind.streams import normal_pair, stream_key


@njit(cache=True, parallel=True, nogil=True, error_model="numpy")
def _integrate(y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, W, prof, wind_fac, states, final, t_stop,
               status, alpha_max, wind_out):
    """The reference kernel: one sample at a time, samples spread over the threads."""
    for i in prange(y0.shape[0]):
        _fly_sample(i, y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, W, prof, wind_fac, states, final,
                    t_stop, status, alpha_max, wind_out)


@njit(cache=True, nogil=True, error_model="numpy")
def _integrate_serial(y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, W, prof, wind_fac, states, final,
                      t_stop, status, alpha_max, wind_out):
    """:func:`_integrate` on the calling thread."""
    for i in range(y0.shape[0]):
        _fly_sample(i, y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, W, prof, wind_fac, states, final,
                    t_stop, status, alpha_max, wind_out)


@njit(cache=True, inline="always", error_model="numpy")
def _wind(W, prof, t, x, h, kc, ks, za, zb, c):
    """Wind (w_x, w_y, w_h) at fraction ``c`` of a step whose turbulence states go from ``za`` to ``zb``
    (linear hold between the step ends)."""
    g = 1.0 - c
    return wind_vector(W, prof, t, x, h, kc, ks, g * za[0] + c * zb[0], g * za[1] + c * zb[1], g * za[2] + c * zb[2],
                       0.0, 0.0)


@njit(cache=True, inline="always", error_model="numpy")
def _air_velocity(y, st, ct, wx, wh):
    """Air-relative (u_a, w_a) of state ``y`` in the wind (wx, wh)."""
    return y[0] - (wx * ct + wh * st), y[1] - (wx * st - wh * ct)


@njit(cache=True, nogil=True, error_model="numpy")
def _fly_sample(i, y0, t_out, dt, n_steps, P, coef, air, factors, noise, keys, W, prof, wind_fac, states, final,
                t_stop, status, alpha_max, wind_out):
    """Sample ``i`` of the reference kernel into the output arrays."""
    iy_per_m = P[P_INV_MASS] / P[P_INV_IY]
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
    y = np.empty(6)
    f = np.empty(6)
    y1 = np.empty(6)
    f1 = np.empty(6)
    yt = np.empty(6)
    k2 = np.empty(6)
    k3 = np.empty(6)
    k4 = np.empty(6)
    z0 = np.zeros(dryden.N_STATES)
    z1 = np.zeros(dryden.N_STATES)
    tkeys = np.empty(2, dtype=np.uint64)
    if turbulent:
        dryden.start(z0, key, False)
        for j in range(2):
            tkeys[j] = stream_key(key, j)
    for j in range(6):
        y[j] = y0[i, j]
    st0, ct0 = math.sin(y[3]), math.cos(y[3])
    wx0 = wy0 = wh0 = 0.0
    if windy:  # the release state is air-relative: the tail leaves with the air's velocity added
        wx0, wy0, wh0 = _wind(W, prof, 0.0, y[4], y[5], kc, ks, z0, z0, 0.0)
        y[0] += wx0 * ct0 + wh0 * st0
        y[1] += wx0 * st0 - wh0 * ct0
    ua, wa = _air_velocity(y, st0, ct0, wx0, wh0)
    f[0], f[1], f[2], f[3], f[4], f[5] = derivatives_air(y[0], y[1], ua, wa, y[2], st0, ct0, y[5], P, coef, air, k_cl,
                                                         k_cd, k_cm, n_rho)
    amax = abs(math.atan2(wa, ua))
    e_kin0 = 0.5 * (y[0] * y[0] + y[1] * y[1] + iy_per_m * y[2] * y[2])
    e_max = DIVERGENCE_ENERGY_RATIO * (e_kin0 + P[P_G] * max(y[5], 0.0))
    k = 0
    while k < n_out and t_out[k] <= 0.0:
        for j in range(6):
            states[i, k, j] = y[j]
        if record:
            wind_out[i, k, 0], wind_out[i, k, 1], wind_out[i, k, 2] = wx0, wy0, wh0
        k += 1
    t = 0.0
    status[i] = STATUS_FLYING
    t_stop[i] = n_steps * dt
    if _diverged(y, f, e_max, iy_per_m):
        status[i] = STATUS_DIVERGED
        t_stop[i] = 0.0
    wx1 = wh1 = 0.0
    for n in range(n_steps if status[i] == STATUS_FLYING else 0):
        if turbulent:  # exact filter step at the airspeed of the step's start, held over the step
            ua, wa = _air_velocity(y, st0, ct0, wx0, wh0)
            for j in range(dryden.N_STATES):
                z1[j] = z0[j]
            dryden.advance(z1, tkeys, n, math.sqrt(ua * ua + wa * wa), y[5], dt)
        for j in range(6):
            yt[j] = y[j] + half * f[j]
        st, ct = _rotate(st0, ct0, half * f[3])
        ua, wa = yt[0], yt[1]
        if windy:
            wx, _, wh = _wind(W, prof, t + half, yt[4], yt[5], kc, ks, z0, z1, 0.5)
            ua, wa = _air_velocity(yt, st, ct, wx, wh)
        k2[0], k2[1], k2[2], k2[3], k2[4], k2[5] = derivatives_air(yt[0], yt[1], ua, wa, yt[2], st, ct,
                                                                   yt[5], P, coef, air, k_cl, k_cd, k_cm, n_rho)
        for j in range(6):
            yt[j] = y[j] + half * k2[j]
        st, ct = _rotate(st0, ct0, half * k2[3])
        ua, wa = yt[0], yt[1]
        if windy:
            wx, _, wh = _wind(W, prof, t + half, yt[4], yt[5], kc, ks, z0, z1, 0.5)
            ua, wa = _air_velocity(yt, st, ct, wx, wh)
        k3[0], k3[1], k3[2], k3[3], k3[4], k3[5] = derivatives_air(yt[0], yt[1], ua, wa, yt[2], st, ct,
                                                                   yt[5], P, coef, air, k_cl, k_cd, k_cm, n_rho)
        for j in range(6):
            yt[j] = y[j] + dt * k3[j]
        st, ct = _rotate(st0, ct0, dt * k3[3])
        t1 = (n + 1) * dt
        ua, wa = yt[0], yt[1]
        if windy:
            wx, _, wh = _wind(W, prof, t1, yt[4], yt[5], kc, ks, z0, z1, 1.0)
            ua, wa = _air_velocity(yt, st, ct, wx, wh)
        k4[0], k4[1], k4[2], k4[3], k4[4], k4[5] = derivatives_air(yt[0], yt[1], ua, wa, yt[2], st, ct,
                                                                   yt[5], P, coef, air, k_cl, k_cd, k_cm, n_rho)
        for j in range(6):
            y1[j] = y[j] + dt / 6.0 * (f[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        if noisy:
            n_u, n_w = normal_pair(key, n)
            y1[0] += noise[0] * sq_dt * n_u
            y1[1] += noise[1] * sq_dt * n_w
        st1, ct1 = math.sin(y1[3]), math.cos(y1[3])
        ua1, wa1 = y1[0], y1[1]
        if windy:
            wx1, _, wh1 = _wind(W, prof, t1, y1[4], y1[5], kc, ks, z0, z1, 1.0)
            ua1, wa1 = _air_velocity(y1, st1, ct1, wx1, wh1)
        f1[0], f1[1], f1[2], f1[3], f1[4], f1[5] = derivatives_air(y1[0], y1[1], ua1, wa1, y1[2], st1, ct1, y1[5], P,
                                                                   coef, air, k_cl, k_cd, k_cm, n_rho)
        if _diverged(y1, f1, e_max, iy_per_m):
            status[i] = STATUS_DIVERGED
            t_stop[i] = t
            break
        s_end = 1.0
        landed = y1[5] < 0.0 and y[5] >= 0.0
        if landed:
            s_end = ground_fraction(y[5], f[5], y1[5], f1[5], dt)
        t_end = t + s_end * dt
        while k < n_out and t_out[k] <= t_end + 1e-9 * dt:  # 1e-12 dt was below the rounding of t
            s = (t_out[k] - t) / dt
            for j in range(6):
                states[i, k, j] = _hermite(y[j], f[j], y1[j], f1[j], dt, s)
            if record:
                wind_out[i, k, 0], wind_out[i, k, 1], wind_out[i, k, 2] = _wind(
                    W, prof, t_out[k], states[i, k, 4], states[i, k, 5], kc, ks, z0, z1, s)
            k += 1
        a = abs(math.atan2(wa1, ua1))
        if a > amax:
            amax = a
        if landed:
            for j in range(6):
                final[i, j] = _hermite(y[j], f[j], y1[j], f1[j], dt, s_end)
            final[i, 5] = 0.0
            status[i] = STATUS_GROUND
            t_stop[i] = t_end
            break
        for j in range(6):
            y[j] = y1[j]
            f[j] = f1[j]
        if turbulent:
            for j in range(dryden.N_STATES):
                z0[j] = z1[j]
        st0, ct0 = st1, ct1
        wx0, wh0 = wx1, wh1
        t = t1
    if status[i] != STATUS_GROUND:  # flying at t_end, or the last good state of a diverged flight
        for j in range(6):
            final[i, j] = y[j]
    while k < n_out:
        for j in range(6):
            states[i, k, j] = np.nan
        if record:
            for j in range(3):
                wind_out[i, k, j] = np.nan
        k += 1
    alpha_max[i] = amax


@dataclass(frozen=True)
class BatchResult:
    """States of a batch on the output grid.

    ``states[i, k]`` is sample i at ``time_s[k]``; rows after a ground crossing are NaN.
    ``final_states[i]`` is the state at ``stop_time_s[i]``: the interpolated ground crossing
    (h = 0), the end time, or the last good step of a diverged flight. ``status`` is 0 (still
    flying at the end time), 1 (reached the ground) or 2 (diverged: not a result, see the module
    docstring),
    ``alpha_max_rad`` the largest |alpha| seen at step ends (air-relative). ``wind_m_s[i, k]`` is
    the wind (w_x along the track, w_y to its right, w_h up) [m/s] at ``time_s[k]`` when it was
    recorded, else None.
    """

    time_s: np.ndarray
    states: np.ndarray
    final_states: np.ndarray
    stop_time_s: np.ndarray
    status: np.ndarray
    alpha_max_rad: np.ndarray
    wind_m_s: np.ndarray | None = None

    @property
    def diverged(self) -> np.ndarray:
        """Per-sample flag: the flight diverged and is not a result."""
        return self.status == STATUS_DIVERGED


def integrate_batch(
    model: FlightModel,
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
    kernel: str = "auto",
) -> BatchResult:
    """Fly ``initial_states`` (shape ``(N, 6)``) to ``t_end_s`` or the ground.

    Parameters
    ----------
    factors : (N, 4) array, optional
        Per-sample multipliers on CL, CD, Cm and the density deviate N_rho (default 1, 1, 1, 0);
        see :mod:`tailglide.flight.deviations`.
    noise_sigma_m_s_sqrt_s : (sigma_u, sigma_w)
        Random-walk intensity of the process noise on u and w [m/s/sqrt(s)].
    noise_keys : (N,) uint64 array, optional
        Per-sample keys of the process-noise streams (required when noise is on); the turbulence
        streams derive from them.
    wind : WindField, optional
        The wind (default calm). With wind, ``initial_states``' (u, w) are relative to the air.
    wind_factors : (N, 2) array, optional
        Per-sample steady-wind deviation (k_W cos(delta_psi), k_W sin(delta_psi)) (default (1, 0)).
    record_wind : bool
        Keep the wind at the output times in ``wind_m_s`` (when there is wind).
    kernel : "auto", "block" or "reference"
        The block (structure-of-arrays, SIMD) kernel of :mod:`tailglide.flight.block`, or the
        one-sample-at-a-time reference kernel of this module; they agree to ~1e-13 relative. The
        block kernel flies calm air only: with wind the reference kernel flies. "auto" (default)
        takes the reference kernel for a batch smaller than the thread pool (one flight: 0.34 ms
        against the block kernel's 2.2 ms) and the block kernel otherwise. A campaign asks for
        "block" whatever its chunk's size, so that a flight's result does not depend on its chunk.

    Raises
    ------
    ScenarioError
        When the steps or the output arrays exceed :mod:`tailglide.flight.budget`'s budgets.
    """
    y0 = np.ascontiguousarray(np.atleast_2d(initial_states), dtype=float)
    n = y0.shape[0]
    if y0.shape[1] != 6:
        raise ValueError(f"initial_states: shape {y0.shape}; allowed: (N, 6)")
    n_steps, dt, t_out = time_grid(n, t_end_s, dt_s, output_interval_s)
    fac, noise, keys, wf = per_flight_inputs(n, factors, noise_sigma_m_s_sqrt_s, noise_keys, wind_factors)
    wind = wind if wind is not None else WindField.calm()
    wind_out = np.empty((n, t_out.size if record_wind and wind.windy else 0, 3))
    states = np.empty((n, t_out.size, 6))
    final = np.empty((n, 6))
    t_stop = np.empty(n)
    status = np.empty(n, dtype=np.int8)
    alpha_max = np.empty(n)
    kernel, serial, threads = choose_kernel(kernel, n, wind.windy)
    if kernel == "block":
        run = block.integrate_blocks_serial if serial else block.integrate_blocks
        run(y0, t_out, dt, n_steps, *model.kernel_args, fac, noise, keys, states, final, t_stop, status, alpha_max,
            block.block_lanes(n, threads))
    else:
        run = _integrate_serial if serial else _integrate
        run(y0, t_out, dt, n_steps, *model.kernel_args, fac, noise, keys, *wind.kernel_args, wf, states, final, t_stop,
            status, alpha_max, wind_out)
    return BatchResult(t_out, states, final, t_stop, status, alpha_max, wind_out if wind_out.shape[1] else None)


def choose_kernel(kernel: str, n: int, windy: bool) -> tuple[str, bool, int]:
    """``(kernel, serial, threads)`` for a batch of ``n`` flights (both integrators' rule).

    ``kernel`` "auto", "block" or "reference": "auto" takes the reference kernel for a batch
    smaller than the thread pool (one lane of a block pays every loop's set-up: 2.2 ms against
    0.34 ms for one flight) and the block kernel otherwise; the block kernel flies calm air only, so
    with wind the reference kernel flies. ``serial``: the batch runs on the calling thread (smaller
    than the pool: waking it for one flight cost 8-16 ms on a loaded machine)."""
    if kernel not in ("auto", "block", "reference"):
        raise ValueError(f"kernel = {kernel!r}: allowed: 'auto', 'block', 'reference'")
    threads = numba.get_num_threads()
    if kernel == "auto":
        kernel = "reference" if n < threads else "block"
    if windy:
        kernel = "reference"
    return kernel, n < threads, threads


def default_time_step_s(short_period_rad_s: float, *, steps_per_period: int = 40, max_step_s: float = 0.01) -> float:
    """RK4 step from the short-period frequency: 1/40 of its period, at most 10 ms.

    At 40 steps per period RK4's phase error per period is ~ (2 pi / 40)^4 / 120 ~ 5e-6, and the
    step stays far inside RK4's stability limit |lambda dt| < 2.8.
    """
    if not (short_period_rad_s > 0 and np.isfinite(short_period_rad_s)):
        return max_step_s
    return min(max_step_s, 2.0 * math.pi / short_period_rad_s / steps_per_period)

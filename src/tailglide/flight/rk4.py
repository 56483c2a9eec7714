"""What both batch integrators share: statuses, the divergence rule, Hermite output and the pitch
angle's rotation (see :mod:`tailglide.flight.integrate` for what each means)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tailglide import numba_cache  # noqa: F401  (registers the cache key over every kernel file)
from tailglide.flight.budget import check_batch

STATUS_FLYING, STATUS_GROUND, STATUS_DIVERGED = 0, 1, 2
#: A flight whose kinetic energy exceeds this multiple of its release energy has diverged.
DIVERGENCE_ENERGY_RATIO = 100.0
STATE_NAMES = ("u", "w", "q", "theta", "x", "h")


@njit(cache=True, inline="always", error_model="numpy")
def _hermite(y0, f0, y1, f1, dt, s):
    """Cubic Hermite value at fraction ``s`` of a step from (y0, f0) to (y1, f1)."""
    s2 = s * s
    s3 = s2 * s
    h00 = 2 * s3 - 3 * s2 + 1
    h10 = s3 - 2 * s2 + s
    h01 = -2 * s3 + 3 * s2
    h11 = s3 - s2
    return h00 * y0 + h10 * dt * f0 + h01 * y1 + h11 * dt * f1


@njit(cache=True, inline="always", error_model="numpy")
def _rotate(st, ct, d):
    """sin and cos of (theta + d) from those of theta. For the small stage increments of a step
    (|d| < 0.1 rad) a Taylor series to d^9 is exact to double precision and replaces two library
    calls; larger increments use them."""
    if abs(d) < 0.1:
        d2 = d * d
        sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0))))
        cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0 * (1.0 - d2 / 90.0))))
    else:
        sd, cd = math.sin(d), math.cos(d)
    return st * cd + ct * sd, ct * cd - st * sd


@njit(cache=True, inline="always", error_model="numpy")
def _diverged(y, f, e_max, iy_per_m):
    """Whether state ``y`` with derivatives ``f`` is no longer a flight: a non-finite value, or a
    specific kinetic energy above ``e_max`` [J/kg]."""
    for j in range(6):
        if not (math.isfinite(y[j]) and math.isfinite(f[j])):
            return True
    return 0.5 * (y[0] * y[0] + y[1] * y[1] + iy_per_m * y[2] * y[2]) > e_max


@njit(cache=True, inline="always", error_model="numpy")
def ground_fraction(h0, f0, h1, f1, dt):
    """Fraction of a step at which the Hermite height from (h0, dh/dt f0) to (h1, f1) crosses zero
    (bisection to 2^-42 of the step; h0 >= 0 > h1)."""
    lo, hi = 0.0, 1.0
    for _ in range(42):
        mid = 0.5 * (lo + hi)
        if _hermite(h0, f0, h1, f1, dt, mid) >= 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def time_grid(n: int, t_end_s: float, dt_s: float, output_interval_s: float, *, n_variables: int = 6):
    """Checked ``(n_steps, dt, t_out)`` of a batch of ``n`` flights: ceil(t_end / dt) steps of
    exactly t_end / n_steps [s], and the output times every ``output_interval_s`` plus t_end [s].

    Refuses non-finite or non-positive times and batches over :mod:`tailglide.flight.budget`'s
    budgets before anything is allocated."""
    for name, value in (("t_end_s", t_end_s), ("dt_s", dt_s), ("output_interval_s", output_interval_s)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r}: allowed: a finite value > 0")
    check_batch(n, t_end_s, dt_s, output_interval_s, n_variables=n_variables)
    n_steps = int(math.ceil(t_end_s / dt_s - 1e-9))
    dt = t_end_s / n_steps  # land exactly on t_end
    n_out = int(math.floor(t_end_s / output_interval_s + 1e-9)) + 1
    t_out = np.arange(n_out) * output_interval_s
    if t_out[-1] < t_end_s - 1e-9 * t_end_s:
        t_out = np.append(t_out, t_end_s)
    return n_steps, dt, t_out


def per_flight_inputs(n: int, factors, noise_sigma_m_s_sqrt_s, noise_keys, wind_factors):
    """Checked contiguous ``(factors (n, 4), noise (2,), keys (n,) uint64, wind_factors (n, 2))``
    of a batch, with their defaults (nominal coefficients and density, no noise, the scenario's
    wind)."""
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
    wf = np.tile([1.0, 0.0], (n, 1)) if wind_factors is None else np.ascontiguousarray(wind_factors, dtype=float)
    if wf.shape != (n, 2) or not np.all(np.isfinite(wf)):
        raise ValueError(f"wind_factors: shape {wf.shape}; allowed: ({n}, 2), finite")
    return fac, noise, keys, wf

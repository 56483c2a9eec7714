"""Dryden turbulence per MIL-F-8785C (and MIL-HDBK-1797): intensities, scale lengths, spectra and
the forming filters, discretised exactly per step.

Spectra (MIL-F-8785C, spatial frequency Omega [rad/m], one-sided: each integrates to sigma^2 over
0 < Omega < inf)::

    Phi_u(Omega) = sigma_u^2 (2 L_u / pi) / (1 + (L_u Omega)^2)
    Phi_w(Omega) = sigma_w^2 (L_w / pi) (1 + 3 (L_w Omega)^2) / (1 + (L_w Omega)^2)^2   (v: L_v, sigma_v)

flown at airspeed V: omega = V Omega [rad/s], Phi(omega) = Phi(Omega) / V.

Low altitude (h in ft, 10 <= h <= 1000 ft): L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4, W20 the wind speed at
20 ft (light 15 kt, moderate 30 kt, severe 45 kt). Below 10 ft the 10 ft values are used. Above
2000 ft the medium/high-altitude Dryden scale lengths L_u = L_v = L_w = 1750 ft (the form above),
linearly interpolated between 1000 and 2000 ft. **Intensities above 1000 ft are clamped** at their
1000 ft value, sigma_u = sigma_v = sigma_w = 0.1 W20: the medium/high-altitude intensity table
(probability of exceedance against altitude) is not implemented.

Forming filters, unit-intensity white noise xi, tau = L / V::

    u_g = sigma_u sqrt(tau) / (1 + tau s) xi             (Ornstein–Uhlenbeck, variance sigma_u^2)
    w_g = sigma_w sqrt(tau) (1 + sqrt(3) tau s) / (1 + tau s)^2 xi

The second-order filter is carried as two states normalised to unit stationary variance and zero
cross-covariance, z1 = x / sd(x), z2 = x' / sd(x') of x'' + 2 a x' + a^2 x = b xi (a = 1/tau);
then w_g = sigma_w (z1 + sqrt(3) z2) / 2. Over a step dt at airspeed V held (s = V dt / L) the
exact transition is z <- Phi z + chol(Q) n with

    Phi = e^-s [[1 + s, s], [-s, 1 - s]],   Q = I - Phi Phi^T   (first order: e^-s, 1 - e^-2s),

n standard normal: the sampled process has exactly the continuous one's statistics for any step
and any airspeed history held piecewise constant per step. The intensity sigma(h) is an output
gain, evaluated at the current height. The states start from their stationary distribution.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tailglide import numba_cache  # noqa: F401  (registers the cache key over every kernel file)
from tailglide.wind.streams import normal_pair, stream_key

FT_M = 0.3048
KNOT_M_S = 1852.0 / 3600.0
#: W20 of the severity levels of MIL-F-8785C, the wind speed at 20 ft [kt].
SEVERITY_W20_KT = {"light": 15.0, "moderate": 30.0, "severe": 45.0}
#: Medium/high-altitude Dryden scale length (MIL-F-8785C, Dryden form) [m].
HIGH_SCALE_M = 1750.0 * FT_M
#: Number of filter states: u (1), w (2), v (2).
N_STATES = 5
_SQRT3 = math.sqrt(3.0)


def severity_w20_m_s(severity: str) -> float:
    """W20 [m/s] of a severity level."""
    if severity not in SEVERITY_W20_KT:
        raise ValueError(f"severity = {severity!r}; allowed: {', '.join(map(repr, SEVERITY_W20_KT))}")
    return SEVERITY_W20_KT[severity] * KNOT_M_S


@njit(cache=True, inline="always", error_model="numpy")
def intensities_m_s(h, w20):
    """``(sigma_u, sigma_w)`` [m/s] at height ``h`` [m] for W20 = ``w20`` [m/s]; sigma_v = sigma_u."""
    hf = min(max(h / FT_M, 10.0), 1000.0)
    sigma_w = 0.1 * w20
    return sigma_w / (0.177 + 0.000823 * hf) ** 0.4, sigma_w


@njit(cache=True, inline="always", error_model="numpy")
def scale_lengths_m(h):
    """``(L_u, L_w)`` [m] at height ``h`` [m]; L_v = L_u."""
    hf = max(h / FT_M, 10.0)
    if hf <= 1000.0:
        return FT_M * hf / (0.177 + 0.000823 * hf) ** 1.2, FT_M * hf
    if hf >= 2000.0:
        return HIGH_SCALE_M, HIGH_SCALE_M
    f = (hf - 1000.0) / 1000.0
    length = FT_M * 1000.0 * (1.0 - f) + HIGH_SCALE_M * f
    return length, length


@njit(cache=True, inline="always", error_model="numpy")
def _first_order(z, s, n):
    """Exact step of the unit-variance first-order filter over s = V dt / L."""
    return math.exp(-s) * z + math.sqrt(-math.expm1(-2.0 * s)) * n


@njit(cache=True, inline="always", error_model="numpy")
def _second_order(z1, z2, s, n1, n2):
    """Exact step of the normalised second-order Dryden filter over s = V dt / L."""
    if not s > 0.0:
        return z1, z2
    e = math.exp(-s)
    x = 2.0 * s
    e2 = e * e
    if x < 1.0:  # 1 - e^-x (1 + x + x^2/2) = e^-x sum_{k>=3} x^k / k!, without the cancellation
        term, total = x * x * x / 6.0, 0.0
        for k in range(3, 30):
            total += term
            term *= x / (k + 1)
            if term < 1e-17 * total:
                break
        q11 = e2 * total
    else:
        q11 = 1.0 - e2 * (1.0 + x + 0.5 * x * x)
    q12 = 2.0 * s * s * e2
    q22 = 1.0 - e2 * (1.0 - x + 0.5 * x * x)
    l11 = math.sqrt(q11)
    l21 = q12 / l11
    l22 = math.sqrt(max(q22 - l21 * l21, 0.0))
    return (e * (1.0 + s) * z1 + e * s * z2 + l11 * n1,
            -e * s * z1 + e * (1.0 - s) * z2 + l21 * n1 + l22 * n2)


@njit(cache=True, inline="always", error_model="numpy")
def start(z, flight_key, lateral):
    """Fill the normalised filter states ``z`` (length :data:`N_STATES`) from their stationary
    distribution (stream 3 of the flight's turbulence, counters 0-2)."""
    k = stream_key(flight_key, 3)
    z[0], z[1] = normal_pair(k, 0)
    z[2], _ = normal_pair(k, 1)
    if lateral:
        z[3], z[4] = normal_pair(k, 2)
    else:
        z[3] = z[4] = 0.0


@njit(cache=True, inline="always", error_model="numpy")
def advance(z, keys, step, airspeed_m_s, h, dt):
    """Advance ``z`` by one step ``step`` of ``dt`` [s] at ``airspeed_m_s`` held, at height ``h``
    [m]. ``keys`` are the flight's sub-stream keys ``stream_key(flight_key, 0..2)``; the lateral
    states advance only when ``keys`` has three entries. Deviates: stream 0 gives (u, w1), stream 1
    (w2, unused), stream 2 (v1, v2), all at counter ``step``, so u_g and w_g do not depend on
    whether v_g is generated."""
    l_u, l_w = scale_lengths_m(h)
    s_u = airspeed_m_s * dt / l_u
    s_w = airspeed_m_s * dt / l_w
    n_u, n_w1 = normal_pair(keys[0], step)
    n_w2, _ = normal_pair(keys[1], step)
    z[0] = _first_order(z[0], s_u, n_u)
    z[1], z[2] = _second_order(z[1], z[2], s_w, n_w1, n_w2)
    if keys.size > 2:
        n_v1, n_v2 = normal_pair(keys[2], step)
        z[3], z[4] = _second_order(z[3], z[4], s_u, n_v1, n_v2)


@njit(cache=True, inline="always", error_model="numpy")
def outputs(zu, zw1, zw2, zv1, zv2, h, w20):
    """Turbulence velocities ``(u_g, v_g, w_g)`` [m/s] at height ``h`` from (interpolated)
    normalised states."""
    sigma_u, sigma_w = intensities_m_s(h, w20)
    return sigma_u * zu, 0.5 * sigma_u * (zv1 + _SQRT3 * zv2), 0.5 * sigma_w * (zw1 + _SQRT3 * zw2)


@njit(cache=True, error_model="numpy")
def _record(flight_key, n_steps, dt, airspeed, h, w20, out):
    keys = np.empty(3, dtype=np.uint64)
    for j in range(3):
        keys[j] = stream_key(flight_key, j)
    z = np.empty(N_STATES)
    start(z, flight_key, True)
    for n in range(n_steps + 1):
        out[n, 0], out[n, 1], out[n, 2] = outputs(z[0], z[1], z[2], z[3], z[4], h, w20)
        if n < n_steps:
            advance(z, keys, n, airspeed, h, dt)


def turbulence_record(flight_key: int, n_steps: int, dt_s: float, airspeed_m_s: float, height_m: float,
                      w20_m_s: float) -> np.ndarray:
    """``(n_steps + 1, 3)`` samples of (u_g, v_g, w_g) [m/s] every ``dt_s`` at constant airspeed and
    height, generated exactly as in flight (same streams, same filters)."""
    out = np.empty((int(n_steps) + 1, 3))
    _record(np.uint64(flight_key), int(n_steps), float(dt_s), float(airspeed_m_s), float(height_m), float(w20_m_s),
            out)
    return out


def dryden_psd(omega_rad_s, component: str, sigma_m_s: float, scale_m: float, airspeed_m_s: float):
    """One-sided Dryden power spectral density of MIL-F-8785C in time frequency omega [rad/s]
    [(m/s)^2 / (rad/s)] for ``component`` "u", "v" or "w"."""
    big_omega = np.asarray(omega_rad_s, dtype=float) / airspeed_m_s
    lo = scale_m * big_omega
    if component == "u":
        phi = sigma_m_s**2 * 2.0 * scale_m / np.pi / (1.0 + lo**2)
    elif component in ("v", "w"):
        phi = sigma_m_s**2 * scale_m / np.pi * (1.0 + 3.0 * lo**2) / (1.0 + lo**2) ** 2
    else:
        raise ValueError(f"component = {component!r}; allowed: 'u', 'v', 'w'")
    return phi / airspeed_m_s

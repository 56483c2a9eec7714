"""What both batch integrators share: statuses, the divergence rule, Hermite output and the pitch
angle's rotation (see :mod:`tailglide.flight.integrate` for what each means)."""

from __future__ import annotations

import math

from numba import njit

from tailglide import numba_cache  # noqa: F401  (registers the cache key over every kernel file)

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

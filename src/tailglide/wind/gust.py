"""Discrete 1-cosine gusts (MIL-F-8785C).

A gust of amplitude v_m [m/s] and length d [m], at distance s [m] into it:

    full:  v = v_m / 2 (1 - cos(2 pi s / d))   for 0 <= s <= d, else 0      (peak v_m at s = d / 2)
    ramp:  v = v_m / 2 (1 - cos(pi s / d))     for 0 <= s <= d, v_m beyond   (MIL-F-8785C's form, d = d_m)

The distance is either the range flown past the gust's start (a gust frozen in space, passed at the
ground speed) or the release airspeed times the time since the gust's start (a gust met at a given
time). Both are smooth in time; the right-hand side evaluates the gust at every RK4 stage.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tailglide import numba_cache  # noqa: F401  (registers the cache key over every kernel file)


@njit(cache=True, inline="always", error_model="numpy")
def one_minus_cosine(s, length, ramp):
    """Gust shape (0 to 1) at distance ``s`` [m] into a gust of length ``length`` [m]; ``ramp``
    True for the rise-and-hold form."""
    if s <= 0.0:
        return 0.0
    if s >= length:
        return 1.0 if ramp else 0.0
    if ramp:
        return 0.5 * (1.0 - math.cos(math.pi * s / length))
    return 0.5 * (1.0 - math.cos(2.0 * math.pi * s / length))


def gust_shape(s_m, length_m: float, ramp: bool = False) -> np.ndarray:
    """:func:`one_minus_cosine` over an array of distances [m]."""
    s = np.asarray(s_m, dtype=float)
    return np.array([one_minus_cosine(float(v), float(length_m), bool(ramp)) for v in s.ravel()]).reshape(s.shape)

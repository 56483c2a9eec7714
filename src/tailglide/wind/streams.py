"""Counter-based normal deviates: every number a function of (64-bit key, counter) only.

SplitMix64 of the key and the counter gives uniform words, Box–Muller turns two into two standard
normal deviates. The process noise of the integrator and the Dryden turbulence both draw from here,
each with its own key, with the step number as the counter, so a flight's noise does not depend on
which thread, chunk or worker flies it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tailglide import numba_cache  # noqa: F401  (registers the cache key over every kernel file)

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)


@njit(cache=True, inline="always", error_model="numpy")
def splitmix64(key, counter):
    """Word ``counter`` of the SplitMix64 sequence started at ``key`` (both uint64)."""
    z = key + (counter + np.uint64(1)) * _GOLDEN
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return z ^ (z >> np.uint64(31))


@njit(cache=True, inline="always", error_model="numpy")
def normal_pair(key, step):
    """Two independent standard normal deviates for step ``step`` of the stream ``key``."""
    c = np.uint64(2) * np.uint64(step)
    u1 = (float(splitmix64(key, c) >> np.uint64(11)) + 0.5) * 1.1102230246251565e-16
    u2 = (float(splitmix64(key, c + np.uint64(1)) >> np.uint64(11)) + 0.5) * 1.1102230246251565e-16
    r = math.sqrt(-2.0 * math.log(u1))
    return r * math.cos(2.0 * math.pi * u2), r * math.sin(2.0 * math.pi * u2)


#: Tag mixed into a flight's key to make the keys of its turbulence streams (never change it).
_TURBULENCE_TAG = np.uint64(0x74757262756C656E)  # "turbulen"


@njit(cache=True, inline="always", error_model="numpy")
def stream_key(flight_key, stream):
    """Key of sub-stream ``stream`` (0, 1, 2, ...) of the turbulence of the flight ``flight_key``."""
    return splitmix64(flight_key ^ _TURBULENCE_TAG, np.uint64(stream))

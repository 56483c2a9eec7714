"""Deviations of a Monte Carlo campaign: per-flight draws that depend only on (seed, flight index).

Every random quantity has its own stream, a Philox counter-based generator keyed by the master
seed and the stream number; flight ``i`` takes the ``i``-th 64-bit word of each stream. A chunk of
flights ``[start, stop)`` therefore draws exactly the numbers those flights would get in any other
chunking or on any worker, without generating the flights before it. Uniform words are turned
into normal deviates by the inverse normal CDF, so one word is one draw.

The sampled deviations turn into plain inputs of the deterministic integrator (multipliers on CL,
CD and Cm, a density deviate, a 64-bit key for the process-noise stream, from which the flight's
turbulence streams also derive, and the steady wind's scale and turn as (k_W cos(delta_psi),
k_W sin(delta_psi))), as a stochastic wrapper should.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import ndtri

from tailglide.config.scenario import Deviations

#: Stream numbers of the per-flight draws; never renumber (results would change).
STREAMS = {"cl": 1, "cd": 2, "cm": 3, "density": 4, "noise_key": 5, "wind_speed": 6, "wind_direction": 7}
_SQRT3 = np.sqrt(3.0)


def raw_words(seed: int, stream: str, start: int, stop: int) -> np.ndarray:
    """64-bit words ``start..stop-1`` of ``stream`` for master ``seed`` (uint64 array)."""
    if not 0 <= start <= stop:
        raise ValueError(f"flight range [{start}, {stop}): allowed: 0 <= start <= stop")
    key = np.array([seed & 0xFFFFFFFFFFFFFFFF, STREAMS[stream]], dtype=np.uint64)
    bits = np.random.Philox(key=key)
    bits.advance(start // 4)  # the counter moves in blocks of four 64-bit words
    words = bits.random_raw(start % 4 + (stop - start))
    return np.asarray(words, dtype=np.uint64)[start % 4 :]


def standard_draws(seed: int, stream: str, start: int, stop: int, distribution: str = "normal") -> np.ndarray:
    """Zero-mean, unit-variance draws for flights ``start..stop-1``."""
    words = raw_words(seed, stream, start, stop)
    u = ((words >> np.uint64(11)).astype(np.float64) + 0.5) * 2.0**-53  # in (0, 1)
    if distribution == "normal":
        return ndtri(u)
    if distribution == "uniform":
        return _SQRT3 * (2.0 * u - 1.0)
    raise ValueError(f"distribution = {distribution!r}: allowed: 'normal', 'uniform'")


@dataclass(frozen=True)
class DeviationSample:
    """Draws for flights ``start..stop-1``.

    ``factors`` (n, 4) are what the integrator takes: multipliers on CL, CD, Cm and the density
    deviate N_rho scaled (rho = rho_N + N_rho sigma_rho(h) rho_N). ``noise_keys`` (n,) uint64 key
    each flight's process-noise stream; ``noise_sigma`` is (sigma_u, sigma_w) [m/s/sqrt(s)].
    ``wind_scale`` (n,) and ``wind_turn_rad`` (n,) are the steady wind's speed multiplier k_W and
    direction change delta_psi (clockwise) [rad].
    """

    start: int
    stop: int
    factors: np.ndarray
    noise_keys: np.ndarray
    noise_sigma: tuple[float, float]
    wind_scale: np.ndarray
    wind_turn_rad: np.ndarray

    @property
    def wind_factors(self) -> np.ndarray:
        """(n, 2) (k_W cos(delta_psi), k_W sin(delta_psi)), what the integrator takes."""
        return np.column_stack([self.wind_scale * np.cos(self.wind_turn_rad),
                                self.wind_scale * np.sin(self.wind_turn_rad)])

    @property
    def index(self) -> np.ndarray:
        """Global flight indices."""
        return np.arange(self.start, self.stop)


def sample_deviations(dev: Deviations, start: int, stop: int) -> DeviationSample:
    """Draw the deviations of flights ``start..stop-1`` of a campaign with settings ``dev``."""
    n = stop - start
    factors = np.ones((n, 4))
    factors[:, 3] = 0.0
    for col, name in enumerate(("cl", "cd", "cm")):
        spec = getattr(dev, name)
        if spec.enabled and spec.sigma > 0:
            factors[:, col] = 1.0 + spec.sigma * standard_draws(dev.seed, name, start, stop, spec.distribution)
    if dev.density.enabled and dev.density.scale > 0:
        factors[:, 3] = dev.density.scale * standard_draws(dev.seed, "density", start, stop, dev.density.distribution)
    noise = dev.process_noise
    sigma = (noise.sigma_u_m_s_sqrt_s, noise.sigma_w_m_s_sqrt_s) if noise.enabled else (0.0, 0.0)
    keys = raw_words(dev.seed, "noise_key", start, stop)
    scale, turn = np.ones(n), np.zeros(n)
    wind = dev.wind
    if wind.enabled and wind.speed_sigma > 0:
        draws = standard_draws(dev.seed, "wind_speed", start, stop, wind.distribution)
        scale = np.maximum(0.0, 1.0 + wind.speed_sigma * draws)
    if wind.enabled and wind.direction_sigma_deg > 0:
        turn = np.radians(wind.direction_sigma_deg) * standard_draws(dev.seed, "wind_direction", start, stop,
                                                                     wind.distribution)
    return DeviationSample(start, stop, factors, keys, sigma, scale, turn)

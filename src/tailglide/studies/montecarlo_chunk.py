"""One chunk of a Monte Carlo campaign: what a worker runs (draw, fly one batch, score).

The variables of a campaign's files (:data:`TRAJECTORIES`, :data:`PER_SAMPLE`), the picklable
:class:`Flight` sent with each task, and :func:`fly_chunk`. Orchestration, files and resume are in
:mod:`tailglide.studies.montecarlo`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from tailglide.config.scenario import Deviations, Mission
from tailglide.flight.budget import check_batch
from tailglide.flight.deviations import sample_deviations
from tailglide.flight.dynamics import FlightModel
from tailglide.flight.integrate import integrate_batch
from tailglide.mission import evaluate, zone_centre_x_m
from tailglide.mission_kernel import chunk_outputs
from tailglide.studies.montecarlo6 import fly_chunk6
from tailglide.studies.montecarlo_outputs import scored_outputs
from tailglide.wind import WindField

#: (sample, time) float32 trajectories, per-sample float64 results, int8 flags and the drawn inputs.
TRAJECTORIES = {"x": ("m", "range (horizontal distance from release)"), "h": ("m", "height above ground"),
                "vx": ("m s-1", "earth-frame horizontal velocity"),
                "vz": ("m s-1", "earth-frame vertical velocity (up)"),
                "airspeed": ("m s-1", "airspeed (relative to the air)"),
                "theta": ("rad", "pitch angle of the chord to the horizontal")}
PER_SAMPLE = {  # float64, except the 0/1 flags (int8) and noise_key (uint64)
    "range_at_crossing_m": ("m", "range at T_b (at the ground crossing if landed first)"),
    "height_at_crossing_m": ("m", "height at T_b (0 if landed first)"),
    "stop_time_s": ("s", "end of the flight (t_end or ground)"),
    "time_inside_zone_s": ("s", "time inside the defended hemisphere during [0, T_b]"),
    "min_uav_distance_m": ("m", "closest approach to the UAV during [0, T_b] (0 when released at its altitude)"),
    "uav_distance_at_crossing_m": ("m", "distance to the UAV at T_b (or at the ground crossing)"),
    "alpha_max_deg": ("deg", "largest |angle of attack|"),
    "reached_ground": ("1", "1 if it hit the ground before the end time"),
    "above_ground": ("1", "1 if above the ground at T_b"),
    "inside_chord": ("1", "1 if 0 <= range <= zone chord up to T_b"),
    "below_release": ("1", "1 if not above the release height at T_b"),
    "mission_success": ("1", "1 if every constraint of eq 5 holds"),
    "diverged": ("1", "1 if the flight diverged numerically (not a result: NaN range and height, no constraint met)"),
    "k_cl": ("1", "multiplier on CL"),
    "k_cd": ("1", "multiplier on CD"), "k_cm": ("1", "multiplier on Cm"),
    "n_rho": ("1", "density deviate N_rho: rho = rho_N (1 + N_rho sigma_rho(h))"),
    "noise_key": ("1", "64-bit key of the process-noise stream (and of the turbulence streams)"),
    "k_wind": ("1", "multiplier on the steady wind speed"),
    "wind_turn_deg": ("deg", "turn of the steady wind direction (clockwise)"),
}


@dataclass(frozen=True, eq=False)
class Flight:
    """Everything a worker needs to fly a chunk (picklable, about 0.1 MB, sent with each task)."""

    model: FlightModel
    initial_state: np.ndarray
    dt_s: float
    t_end_s: float
    output_interval_s: float
    deviations: Deviations
    mission: Mission
    wind: WindField = field(default_factory=WindField.calm)
    model6: object | None = None            # a FlightModel6: the campaign flies the 6-DOF model
    initial_state6: np.ndarray | None = None


def fly_chunk(flight: Flight, start: int, stop: int, numba_threads: int | None = None,
              kernel: str = "block", into: dict | None = None) -> dict[str, np.ndarray]:
    """Draw, fly (one batch) and score flights ``start..stop-1``: arrays keyed by variable name.

    ``kernel``: the integrator's (:func:`~tailglide.flight.integrate.integrate_batch`); campaigns keep
    "block" whatever their chunk's size, so that a flight's result does not depend on its chunk; "auto"
    flies a single flight on the one-sample kernel (0.35 ms against 1.5-1.7 ms for one lane of a block).

    A flight that diverged numerically has ``diverged = 1``, NaN range, height, time inside and
    distances, and meets no constraint. The chunk is refused before it is flown when its steps or
    output exceed :mod:`tailglide.flight.budget` (the campaign as a whole is checked by
    :func:`tailglide.flight.budget.check_budget`).

    ``into`` (3-DOF): the campaign's (sample, time) float32 arrays of :data:`TRAJECTORIES`; the
    chunk's trajectories are written into their rows ``start..stop-1`` (and returned as views)."""
    if numba_threads:  # for this chunk only: the caller's thread keeps its own setting
        before = numba.get_num_threads()
        numba.set_num_threads(min(numba_threads, numba.config.NUMBA_NUM_THREADS))
        try:
            return fly_chunk(flight, start, stop, None, kernel, into)
        finally:
            numba.set_num_threads(before)
    if flight.model6 is not None:
        return fly_chunk6(flight, start, stop, kernel=kernel)
    check_batch(stop - start, flight.t_end_s, flight.dt_s, flight.output_interval_s,
                n_variables=15 if flight.wind.windy else 12,
                names={"n_flights": "chunk size", "output_interval_s": "output interval"})
    dev = sample_deviations(flight.deviations, start, stop)
    y0 = np.repeat(flight.initial_state[None], stop - start, axis=0)
    r = integrate_batch(flight.model, y0, t_end_s=flight.t_end_s, dt_s=flight.dt_s,
                        output_interval_s=flight.output_interval_s,
                        factors=dev.factors, noise_sigma_m_s_sqrt_s=dev.noise_sigma, noise_keys=dev.noise_keys,
                        wind=flight.wind, wind_factors=dev.wind_factors, record_wind=True,
                        kernel=kernel)
    x, h = r.states[..., 4], r.states[..., 5]
    m, tb = flight.mission, min(flight.mission.crossing_time_s, flight.t_end_s)
    v = evaluate(r.time_s, x, h, stop_time_s=r.stop_time_s, final_range_m=r.final_states[:, 4], crossing_time_s=tb,
                 chord_length_m=m.chord_length_m, release_height_m=flight.initial_state[5], diverged=r.diverged)
    # the stored trajectories, the time inside the hemisphere and the closest approach to the UAV: one pass
    out = chunk_outputs(r.time_s, r.states, r.wind_m_s, r.diverged, crossing_time_s=tb,
                        zone_centre_x_m=zone_centre_x_m(m.chord_length_m), zone_radius_m=m.zone_radius_m,
                        uav_altitude_m=m.uav_altitude_m, uav_speed_m_s=m.uav_speed_m_s,
                        serial=stop - start < numba.get_num_threads(),
                        into=None if into is None else {k: a[start:stop] for k, a in into.items()})
    out.update(scored_outputs(r, v, dev, m, tb, v.success))
    return out

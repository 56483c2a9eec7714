"""A chunk of a Monte Carlo campaign flown with the 6-DOF model (``dynamics.model = "6dof"``).

The same draws as the 3-DOF chunk (:func:`tailglide.flight.deviations.sample_deviations` of the
flight indices: CL/CD/Cm/density factors, process noise, wind speed and direction; the turbulence
streams from each flight's key, v_g included), flown in one batch by
:func:`tailglide.flight.integrate6.integrate_batch6`, so a flight depends only on the seed and its
index, not on the chunk or worker that flies it. Scored by eq 5 on (x, h) as in 3-DOF, and by the
lateral additions of :func:`tailglide.mission.lateral_verdict` at T_b: inside the hemisphere's
footprint and at least ``mission.min_track_offset_m`` from the UAV's track (0 by default);
``mission_success`` is all of them. The trajectories are the 3-DOF file's (x along the track, h, the
earth velocities along x and up, the airspeed relative to the air, the 3-2-1 Euler pitch) and the
lateral drift y.
"""

from __future__ import annotations

import math

import numpy as np

from tailglide.flight.budget import check_batch
from tailglide.flight.deviations import sample_deviations
from tailglide.flight.dynamics6 import euler_from_quaternion
from tailglide.flight.integrate6 import integrate_batch6
from tailglide.flight.setup import steady_wind
from tailglide.mission import (
    evaluate,
    inside_hemisphere,
    lateral_verdict,
    time_inside_s,
    uav_distance_m,
    values_at,
)
from tailglide.studies.montecarlo_outputs import scored_outputs

#: 6-DOF campaign variables besides the 3-DOF ones: (sample, time) trajectories and per-sample results.
TRAJECTORIES6 = {"y": ("m", "lateral drift (earth y, horizontal, to the right of the release track)")}
PER_SAMPLE6 = {
    "drift_at_crossing_m": ("m", "lateral drift y at T_b (at the ground crossing if landed first)"),
    "inside_footprint": ("1", "1 if inside the hemisphere's base circle at T_b, (x - x_c)^2 + y^2 <= R^2"),
    "away_from_track": ("1", "1 if |y| >= mission.min_track_offset_m at T_b"),
}


def lateral_attributes(scenario, nominal: dict) -> dict:
    """Attributes of a 6-DOF campaign file for its ground footprint: the track margin, the nominal
    flight's drift at T_b (``nominal``: its chunk's arrays) and the steady wind at the release height
    on the release track (along it, towards its right) [m/s], the wind each flight's draws scale
    and turn."""
    dep = scenario.deployment
    along, cross = steady_wind(scenario).track_components(dep.altitude_m, math.radians(dep.heading_deg))
    return {"min_track_offset_m": float(scenario.mission.min_track_offset_m),
            "nominal_drift_at_crossing_m": float(nominal["drift_at_crossing_m"][0]),
            "wind_along_at_release_m_s": float(along), "wind_cross_at_release_m_s": float(cross)}


def _earth_velocity(states: np.ndarray) -> np.ndarray:
    """Earth-frame velocity (x, y, z down) of 6-DOF states ``(..., 13)``."""
    q0, q1, q2, q3 = np.moveaxis(states[..., 6:10], -1, 0)
    r = (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2),
         2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 - q0 * q1),
         2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3)  # R, row-major
    u, v, w = np.moveaxis(states[..., 3:6], -1, 0)
    return np.stack([r[0] * u + r[1] * v + r[2] * w, r[3] * u + r[4] * v + r[5] * w, r[6] * u + r[7] * v + r[8] * w])


def _airspeed(states: np.ndarray, wind_m_s: np.ndarray | None) -> np.ndarray:
    """|(u, v, w) - R^T (w_x, w_y, -w_h)| (the inertial speed without wind)."""
    vel = _earth_velocity(states)
    if wind_m_s is not None:
        vel = vel - np.stack([wind_m_s[..., 0], wind_m_s[..., 1], -wind_m_s[..., 2]])
    return np.sqrt(np.sum(vel * vel, axis=0))


def fly_chunk6(flight, start: int, stop: int, kernel: str = "block") -> dict[str, np.ndarray]:
    """Draw, fly and score flights ``start..stop-1`` of ``flight`` (a
    :class:`~tailglide.studies.montecarlo_chunk.Flight` with ``model6`` and ``initial_state6``): the
    3-DOF chunk's arrays plus :data:`TRAJECTORIES6` and :data:`PER_SAMPLE6`. ``kernel``: the
    integrator's (:func:`~tailglide.flight.integrate6.integrate_batch6`); "block" (in calm air the
    block kernel whatever the chunk's size, so that a flight does not depend on its chunk)."""
    n = stop - start
    check_batch(n, flight.t_end_s, flight.dt_s, flight.output_interval_s, n_variables=16 if flight.wind.windy else 13,
                names={"n_flights": "chunk size", "output_interval_s": "output interval"})
    dev = sample_deviations(flight.deviations, start, stop)
    y0 = np.repeat(flight.initial_state6[None], n, axis=0)
    r = integrate_batch6(flight.model6, y0, t_end_s=flight.t_end_s, dt_s=flight.dt_s,
                         output_interval_s=flight.output_interval_s, factors=dev.factors,
                         noise_sigma_m_s_sqrt_s=dev.noise_sigma, noise_keys=dev.noise_keys, wind=flight.wind,
                         wind_factors=dev.wind_factors, record_wind=True, kernel=kernel)
    x, y, h = (r.states[..., j] for j in (0, 1, 2))
    m, tb = flight.mission, min(flight.mission.crossing_time_s, flight.t_end_s)
    v = evaluate(r.time_s, x, h, stop_time_s=r.stop_time_s, final_range_m=r.final_states[:, 0], crossing_time_s=tb,
                 chord_length_m=m.chord_length_m, release_height_m=flight.initial_state6[2], diverged=r.diverged)
    landed = r.stop_time_s < tb - 1e-9
    drift = np.where(landed, r.final_states[:, 1], values_at(r.time_s, y, tb))
    drift = np.where(r.diverged, np.nan, drift)
    footprint, away = lateral_verdict(v.range_m, drift, zone_radius_m=m.zone_radius_m,
                                      chord_length_m=m.chord_length_m, min_track_offset_m=m.min_track_offset_m)
    good = ~r.diverged
    footprint, away = footprint & good, away & good
    inside = inside_hemisphere(x, h, zone_radius_m=m.zone_radius_m, chord_length_m=m.chord_length_m)
    within = r.time_s <= tb + 1e-9
    dist = uav_distance_m(r.time_s[within], x[:, within], h[:, within], uav_altitude_m=m.uav_altitude_m,
                          uav_speed_m_s=m.uav_speed_m_s)
    vel = _earth_velocity(r.states)
    _, theta, _ = euler_from_quaternion(r.states[..., 6:10])
    theta = np.where(np.isnan(x), np.nan, theta)
    out = {k: a.astype(np.float32) for k, a in
           {"x": x, "h": h, "vx": vel[0], "vz": -vel[2], "airspeed": _airspeed(r.states, r.wind_m_s),
            "theta": theta, "y": y}.items()}
    out.update(scored_outputs(r, v, dev, m, tb, v.success & footprint & away),
               time_inside_zone_s=np.where(r.diverged, np.nan, time_inside_s(r.time_s, inside, tb)),
               min_uav_distance_m=np.where(r.diverged, np.nan, np.nanmin(dist, axis=1)),
               drift_at_crossing_m=drift, inside_footprint=footprint.astype(np.int8),
               away_from_track=away.astype(np.int8))
    return out

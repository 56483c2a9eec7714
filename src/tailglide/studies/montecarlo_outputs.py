"""The per-flight values every campaign chunk stores, 3-DOF and 6-DOF alike: the eq 5 verdicts at
T_b, the distance to the UAV there, the flight's end and the drawn inputs (see
:data:`tailglide.studies.montecarlo_chunk.PER_SAMPLE`)."""

from __future__ import annotations

import numpy as np

from tailglide.flight.integrate import STATUS_GROUND


def scored_outputs(r, v, dev, mission, crossing_time_s: float, success: np.ndarray) -> dict[str, np.ndarray]:
    """From a batch result ``r``, its verdicts ``v`` (:func:`tailglide.mission.evaluate`), its draws
    ``dev`` and the mission; ``success`` is the campaign's own verdict (the 6-DOF one adds the
    footprint and the track)."""
    m, tb = mission, crossing_time_s
    out = dict(range_at_crossing_m=v.range_m, height_at_crossing_m=v.height_m, stop_time_s=r.stop_time_s,
               uav_distance_at_crossing_m=np.hypot(v.range_m - m.uav_speed_m_s * np.minimum(r.stop_time_s, tb),
                                                   v.height_m - m.uav_altitude_m),
               alpha_max_deg=np.degrees(r.alpha_max_rad), reached_ground=(r.status == STATUS_GROUND).astype(np.int8),
               diverged=r.diverged.astype(np.int8),
               above_ground=v.above_ground.astype(np.int8), inside_chord=v.inside_chord.astype(np.int8),
               below_release=v.below_release.astype(np.int8),
               mission_success=success.astype(np.int8), noise_key=dev.noise_keys, k_wind=dev.wind_scale,
               wind_turn_deg=np.degrees(dev.wind_turn_rad))
    out.update({k: dev.factors[:, j].copy() for j, k in enumerate(("k_cl", "k_cd", "k_cm", "n_rho"))}, time_s=r.time_s)
    return out

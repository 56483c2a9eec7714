"""The defended-zone task (paper's eq 5): what a decoy flight must achieve during the crossing.

The UAV crosses a defended hemisphere of radius R at altitude H2 and speed V2 in
T_b = 2 sqrt(R^2 - H2^2) / V2. Released at the zone's edge at height H1, the decoy must, during T_b,
stay above the ground (descent <= H1), not end above its release height (0 <= descent at T_b: the
lower bound of the fourth line of eq 5) and stay inside the zone's chord
(0 <= range <= 2 sqrt(R^2 - H2^2)).

A flight that diverged numerically (:data:`tailglide.flight.integrate.STATUS_DIVERGED`) is not a
result: its range and height are NaN and it meets no constraint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MissionVerdict:
    """Per-flight outcome arrays (shape ``(N,)``) at the crossing time."""

    range_m: np.ndarray
    """Range at T_b, or at the ground crossing if the tail landed first [m]."""
    height_m: np.ndarray
    """Height at T_b (0 if it landed first) [m]."""
    above_ground: np.ndarray
    inside_chord: np.ndarray
    """0 <= x <= 2 sqrt(R^2 - H2^2) held throughout the flight up to T_b."""
    below_release: np.ndarray
    """Height at T_b not above the release height H1 (descent >= 0)."""
    diverged: np.ndarray | None = None
    """The flight diverged numerically: NaN range and height, every constraint False."""

    @property
    def success(self) -> np.ndarray:
        """Every constraint of eq 5 holds (never for a diverged flight)."""
        return self.above_ground & self.inside_chord & self.below_release


def evaluate(
    time_s: np.ndarray,
    range_m: np.ndarray,
    height_m: np.ndarray,
    *,
    stop_time_s: np.ndarray,
    final_range_m: np.ndarray,
    crossing_time_s: float,
    chord_length_m: float,
    release_height_m,
    diverged=None,
) -> MissionVerdict:
    """Check eq 5 on trajectories sampled at ``time_s`` (arrays ``(N, n_time)``, NaN after landing).

    ``stop_time_s`` and ``final_range_m`` are each flight's end (ground crossing or end time) and
    the range there; ``release_height_m`` is H1 (a number or one per flight). The range and
    height at T_b are interpolated linearly on the samples, so
    ``time_s`` must cover T_b; a flight that landed before T_b is scored at its ground crossing.
    ``diverged`` (one flag per flight, optional) marks flights that diverged numerically: they get
    NaN range and height and fail every constraint.
    """
    time_s = np.asarray(time_s, dtype=float)
    x = np.atleast_2d(range_m)
    h = np.atleast_2d(height_m)
    if time_s[-1] < crossing_time_s - 1e-9:
        raise ValueError(f"time_s ends at {time_s[-1]:g} s, before the crossing time {crossing_time_s:g} s")
    within = time_s <= crossing_time_s + 1e-9
    landed = np.asarray(stop_time_s) < crossing_time_s - 1e-9
    x_in = np.where(np.isnan(x[:, within]), np.asarray(final_range_m)[:, None], x[:, within])
    inside = np.all((x_in >= 0.0) & (x_in <= chord_length_m), axis=1)
    range_tb = np.where(landed, final_range_m, values_at(time_s, x, crossing_time_s))
    height_tb = values_at(time_s, h, crossing_time_s)
    height_tb = np.where(landed, 0.0, height_tb)
    below = height_tb <= np.asarray(release_height_m, dtype=float) + 1e-9
    bad = np.zeros(x.shape[0], dtype=bool) if diverged is None else np.asarray(diverged, dtype=bool).reshape(x.shape[0])
    good = ~bad
    return MissionVerdict(np.where(bad, np.nan, range_tb), np.where(bad, np.nan, height_tb), ~landed & good,
                          inside & good, below & good, bad)


def _value_at(time_s: np.ndarray, values: np.ndarray, t: float) -> float:
    ok = ~np.isnan(values)
    if not ok.any():
        return float("nan")
    tt, vv = time_s[ok], values[ok]
    return float(np.interp(min(t, tt[-1]), tt, vv))


def values_at(time_s: np.ndarray, values: np.ndarray, t: float) -> np.ndarray:
    """Each row of ``values`` ``(N, n_time)`` at time ``t`` [s], or at its last sample before NaNs
    if that comes earlier: row by row ``np.interp(min(t, t_last), t_valid, v_valid)`` over the
    row's non-NaN samples (NaN for a row without any), with the same arithmetic as ``np.interp``
    for one point -- bit-identical -- but for all rows at once. The trajectories of a batch are
    NaN only after their end, a trailing block; a row with NaNs elsewhere is done one at a time."""
    time_s = np.asarray(time_s, dtype=float)
    v = np.atleast_2d(np.asarray(values, dtype=float))
    out = np.full(v.shape[0], np.nan)
    valid = ~np.isnan(v)
    n_valid = np.count_nonzero(valid, axis=1)
    trailing = np.all(valid == (np.arange(v.shape[1]) < n_valid[:, None]), axis=1)
    rows = np.flatnonzero(trailing & (n_valid > 0))
    last = n_valid[rows] - 1
    x = np.minimum(t, time_s[last])
    j = np.searchsorted(time_s, x, side="right") - 1  # time_s[j] <= x < time_s[j + 1], as np.interp finds it
    at_sample = (j < 0) | (j == last) | (time_s[np.maximum(j, 0)] == x)
    jj = np.clip(j, 0, None)
    y = v[rows, jj]
    inner = ~at_sample
    j0, r0 = jj[inner], rows[inner]
    slope = (v[r0, j0 + 1] - v[r0, j0]) / (time_s[j0 + 1] - time_s[j0])
    y[inner] = slope * (x[inner] - time_s[j0]) + v[r0, j0]
    out[rows] = y
    for i in np.flatnonzero(~trailing):
        out[i] = _value_at(time_s, v[i], t)
    return out


def zone_centre_x_m(chord_length_m: float) -> float:
    """Range of the hemisphere's centre: the decoy is released where the UAV enters, at x = 0,
    so the centre is half the chord ahead [m]."""
    return 0.5 * chord_length_m


def inside_hemisphere(range_m: np.ndarray, height_m: np.ndarray, *, zone_radius_m: float,
                      chord_length_m: float) -> np.ndarray:
    """Whether points lie inside the defended hemisphere (x - x_c)^2 + h^2 <= R^2, h >= 0
    (NaN points are outside)."""
    x = np.asarray(range_m, dtype=float) - zone_centre_x_m(chord_length_m)
    h = np.asarray(height_m, dtype=float)
    with np.errstate(invalid="ignore"):
        return (x * x + h * h <= zone_radius_m**2) & (h >= 0.0)


def time_inside_s(time_s: np.ndarray, inside: np.ndarray, crossing_time_s: float) -> np.ndarray:
    """Time spent inside the hemisphere during [0, T_b], by the trapezoid rule on the samples
    (``inside`` of shape ``(N, n_time)``) [s]."""
    t = np.asarray(time_s, dtype=float)
    within = t <= crossing_time_s + 1e-9
    tt = t[within]
    f = np.asarray(inside, dtype=float)[..., within]
    return np.sum(0.5 * (f[..., 1:] + f[..., :-1]) * np.diff(tt), axis=-1)


def uav_distance_m(time_s: np.ndarray, range_m: np.ndarray, height_m: np.ndarray, *, uav_altitude_m: float,
                   uav_speed_m_s: float) -> np.ndarray:
    """Distance from the decoy to the UAV, which flies level at H2 and V2 from x = 0 at release
    (a decoy that stays close to the UAV draws fire onto it) [m]."""
    t = np.asarray(time_s, dtype=float)
    dx = np.asarray(range_m, dtype=float) - uav_speed_m_s * t
    dh = np.asarray(height_m, dtype=float) - uav_altitude_m
    return np.hypot(dx, dh)


def lateral_verdict(range_m, drift_m, *, zone_radius_m: float, chord_length_m: float,
                    min_track_offset_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The 6-DOF additions to eq 5, at T_b (range and lateral drift y [m] there, NaN for a diverged
    flight): ``(inside_footprint, away_from_track)``. Inside the footprint: the ground point
    (x, y) within the hemisphere's base circle, (x - x_c)^2 + y^2 <= R^2 (x_c half the chord ahead
    of the release, :func:`zone_centre_x_m`). Away from the track: |y| >= ``min_track_offset_m``
    (the UAV flies along y = 0; 0 m: always). A flight in the vertical plane (y = 0) inside the
    chord is inside the footprint, so with no drift and no margin the verdict is the paper's."""
    x = np.asarray(range_m, dtype=float) - zone_centre_x_m(chord_length_m)
    y = np.asarray(drift_m, dtype=float)
    with np.errstate(invalid="ignore"):
        inside = x * x + y * y <= zone_radius_m * zone_radius_m
        away = np.abs(y) >= min_track_offset_m
    return inside, away

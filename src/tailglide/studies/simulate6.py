"""One deterministic 6-DOF flight of a scenario (``dynamics.model = "6dof"``) as an
``xarray.Dataset``: the 3-DOF file's variables and attributes plus the lateral ones; with wind the
wind variables of :data:`WIND_VARIABLES6` (all three components flown), alpha, beta and the
airspeed relative to the air, the velocities over the ground."""

from __future__ import annotations

import json
import math

import numpy as np

from tailglide.config.scenario import Scenario
from tailglide.errors import ScenarioError
from tailglide.flight.budget import check_budget
from tailglide.flight.deviations import raw_words
from tailglide.flight.dynamics6 import STATE_NAMES, air_state, euler_from_quaternion
from tailglide.flight.integrate import DIVERGENCE_ENERGY_RATIO, STATUS_DIVERGED, STATUS_GROUND, BatchResult
from tailglide.flight.integrate6 import _air_body, integrate_batch6
from tailglide.flight.setup6 import FlightSetup6, prepare6
from tailglide.mission import evaluate, lateral_verdict, values_at
from tailglide.studies.wind_report import WIND_VARIABLES, wind_summary, wind_variables

#: Output variables: name -> (units, long name).
VARIABLES6 = {
    "x": ("m", "range (earth x, horizontal along the release heading)"),
    "y": ("m", "lateral drift (earth y, horizontal, to the right of the release heading)"),
    "h": ("m", "height above ground"),
    "u": ("m s-1", "body-axis velocity along the chord (forward)"),
    "v": ("m s-1", "body-axis velocity along the span (right)"),
    "w": ("m s-1", "body-axis velocity normal to the chord (down)"),
    "q0": ("1", "attitude quaternion, scalar part (body to earth axes)"),
    "q1": ("1", "attitude quaternion, x part"),
    "q2": ("1", "attitude quaternion, y part"),
    "q3": ("1", "attitude quaternion, z part"),
    "p": ("rad s-1", "roll rate (body x)"),
    "q": ("rad s-1", "pitch rate (body y)"),
    "r": ("rad s-1", "yaw rate (body z)"),
    "phi": ("rad", "bank angle (3-2-1 Euler roll, right wing down positive)"),
    "theta": ("rad", "pitch angle (3-2-1 Euler pitch of the chord to the horizontal, -pi/2 to pi/2)"),
    "psi": ("rad", "heading (3-2-1 Euler yaw from the release heading)"),
    "alpha": ("rad", "angle of attack"),
    "beta": ("rad", "sideslip angle (positive with the wind from the right)"),
    "airspeed": ("m s-1", "airspeed"),
    "vx": ("m s-1", "earth-frame velocity along x"),
    "vy": ("m s-1", "earth-frame velocity along y"),
    "vz": ("m s-1", "earth-frame vertical velocity (up)"),
    "gamma": ("rad", "flight-path angle (velocity above the horizontal)"),
    "CL": ("1", "lift coefficient on the reference area"),
    "CD": ("1", "drag coefficient on the reference area"),
    "Cm": ("1", "pitching-moment coefficient about the table reference point (static part)"),
    "reynolds": ("1", "Reynolds number on the chord"),
}
#: Wind variables of a 6-DOF trajectory (only with wind): the 3-DOF ones, all flown, and v_g.
WIND_VARIABLES6 = {
    **WIND_VARIABLES,
    "wind_y": ("m s-1", "crosswind, towards the right of the track, flown: steady + turbulence"),
    "turbulence_y": ("m s-1", "Dryden turbulence across the track (to the right) v_g"),
}


def simulate6(scenario: Scenario):
    """Fly ``scenario`` once with the 6-DOF model (no deviations) and return the Dataset of
    :data:`VARIABLES6` (units attributes), the mission verdict of eq 5 from (x, h) and the lateral
    drift as attributes."""
    setup = prepare6(scenario)
    check_budget(scenario, setup.dt_s, output_interval_s=scenario.solver.output_interval_s,
                 n_variables=len(VARIABLES6) + 1 + (len(WIND_VARIABLES6) if setup.wind.windy else 0))
    result = integrate_batch6(setup.model, setup.initial_state[None, :], t_end_s=scenario.t_end_s, dt_s=setup.dt_s,
                              output_interval_s=scenario.solver.output_interval_s,
                              noise_keys=raw_words(scenario.deviations.seed, "noise_key", 0, 1), wind=setup.wind,
                              record_wind=True)
    if result.diverged[0]:
        raise ScenarioError(f"scenario '{scenario.name}': the 6-DOF flight diverged at t = "
                            f"{float(result.stop_time_s[0]):.4g} s (state not finite, or kinetic energy above "
                            f"{DIVERGENCE_ENERGY_RATIO:g} x the release energy) with solver.dt_s = {setup.dt_s:.3g} s; "
                            "allowed: a smaller solver.dt_s, or check the aerodynamic data and mass properties")
    return trajectory_dataset6(setup, result, 0)


def derived_quantities6(setup: FlightSetup6, states: np.ndarray,
                        wind_m_s: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Euler angles, alpha, beta, airspeed, earth velocities, coefficients and Reynolds number for
    states ``(n, 13)`` (NaN rows give NaN); with the wind ``wind_m_s`` (n, 3) in earth axes the
    air data are relative to the air (the earth velocities are over the ground either way)."""
    n = states.shape[0]
    out = {k: np.full(n, np.nan) for k in ("alpha", "beta", "airspeed", "CL", "CD", "Cm", "reynolds")}
    for k in np.flatnonzero(~np.isnan(states[:, 3])):
        s = states[k]
        ua, va, wa = s[3], s[4], s[5]
        if wind_m_s is not None:
            ua, va, wa = _air_body(s[6:10], ua, va, wa, wind_m_s[k, 0], wind_m_s[k, 1], wind_m_s[k, 2])
        vel, _, a, b, _, re, cl, cd, cm = air_state(ua, va, wa, s[2], *setup.model.kernel_args, 1.0, 1.0, 1.0, 0.0)
        out["alpha"][k], out["beta"][k], out["airspeed"][k], out["reynolds"][k] = a, b, vel, re
        out["CL"][k], out["CD"][k], out["Cm"][k] = cl, cd, cm
    phi, theta, psi = euler_from_quaternion(states[:, 6:10])
    q0, q1, q2, q3 = states[:, 6:10].T
    rot = np.array([[q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
                    [2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 - q0 * q1)],
                    [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3]])
    vel_e = np.einsum("ijn,nj->ni", rot, states[:, 3:6])
    vx, vy, vz = vel_e[:, 0], vel_e[:, 1], -vel_e[:, 2]
    out.update(phi=phi, theta=theta, psi=psi, vx=vx, vy=vy, vz=vz, gamma=np.arctan2(vz, np.hypot(vx, vy)))
    return out


def trajectory_dataset6(setup: FlightSetup6, result: BatchResult, index: int):
    """Dataset of flight ``index`` of a 6-DOF batch result."""
    import xarray as xr

    states = result.states[index]
    data = dict(zip(STATE_NAMES, states.T))
    wind = result.wind_m_s[index] if result.wind_m_s is not None else None
    data.update(derived_quantities6(setup, states, wind))
    variables = dict(VARIABLES6)
    if wind is not None:
        xh = np.zeros((states.shape[0], 6))
        xh[:, 4], xh[:, 5] = states[:, 0], states[:, 2]
        data.update(wind_variables(setup.base, result.time_s, xh, wind))
        steady_y = _steady_cross(setup, states)
        data["turbulence_y"] = np.where(np.isnan(states[:, 0]), np.nan, wind[:, 1] - steady_y)
        variables.update(WIND_VARIABLES6)
    scenario, base = setup.scenario, setup.base
    mission = scenario.mission
    crossing = min(mission.crossing_time_s, scenario.t_end_s)
    stop = result.stop_time_s[index : index + 1]
    final = result.final_states[index : index + 1]
    verdict = evaluate(
        result.time_s, states[None, :, 0], states[None, :, 2], stop_time_s=stop, final_range_m=final[:, 0],
        crossing_time_s=crossing, chord_length_m=mission.chord_length_m,
        release_height_m=scenario.deployment.altitude_m, diverged=result.diverged[index : index + 1],
    )
    landed = bool(stop[0] < crossing - 1e-9)
    drift = float(final[0, 1]) if landed else float(values_at(result.time_s, states[None, :, 1], crossing)[0])
    footprint, away = (bool(a[0]) and not result.diverged[index] for a in lateral_verdict(
        verdict.range_m, np.array([drift]), zone_radius_m=mission.zone_radius_m, chord_length_m=mission.chord_length_m,
        min_track_offset_m=mission.min_track_offset_m))
    ds = xr.Dataset(
        {name: ("time", data[name], {"units": u, "long_name": ln}) for name, (u, ln) in variables.items()},
        coords={"time": ("time", result.time_s, {"units": "s", "long_name": "time since release"})},
    )
    finite_speed = data["airspeed"][~np.isnan(data["airspeed"])]
    ground = result.status[index] == STATUS_GROUND
    inertia = setup.inertia
    ds.attrs.update(
        title=f"tailglide 6-DOF trajectory: {scenario.name}", dynamics_model="6dof",
        scenario_json=json.dumps(scenario.model_dump(mode="json")), aero_source=base.table.source,
        cg_x_m=base.cg_m[0], cg_z_m=base.cg_m[1], ix_kg_m2=inertia.ix_kg_m2, iy_kg_m2=inertia.iy_kg_m2,
        iz_kg_m2=inertia.iz_kg_m2, ixz_kg_m2=inertia.ixz_kg_m2,
        neutral_point_x_m=base.neutral_point_x_m, cmq_per_rad=base.table.cmq_per_rad,
        lateral_derivatives_json=json.dumps(setup.lateral), lateral_derivatives_basis=setup.lateral_basis,
        dt_s=setup.dt_s, crossing_time_s=mission.crossing_time_s, chord_length_m=mission.chord_length_m,
        range_at_crossing_m=float(verdict.range_m[0]), height_at_crossing_m=float(verdict.height_m[0]),
        drift_at_crossing_m=drift, drift_at_ground_m=float(final[0, 1]) if ground else math.nan,
        min_airspeed_m_s=float(finite_speed.min()) if finite_speed.size else math.nan,
        above_ground=int(verdict.above_ground[0]), inside_chord=int(verdict.inside_chord[0]),
        below_release=int(verdict.below_release[0]), inside_footprint=int(footprint), away_from_track=int(away),
        mission_success=int(bool(verdict.success[0]) and footprint and away),
        stop_time_s=float(stop[0]), reached_ground=int(ground),
        diverged=int(result.status[index] == STATUS_DIVERGED),
        impact_time_s=float(stop[0]) if ground else math.nan,
        alpha_max_deg=math.degrees(float(result.alpha_max_rad[index])),
        beta_max_deg=math.degrees(float(np.nanmax(np.abs(data["beta"])))),
        table_alpha_range_deg=[math.degrees(base.table.alpha_rad[0]), math.degrees(base.table.alpha_rad[-1])],
        Conventions="CF-1.8",
    )
    if setup.wind.windy:
        flown, cross = wind_summary(setup.base)
        ds.attrs["wind_summary"] = flown
        ds.attrs["crosswind_summary"] = cross.replace("(reported, not flown by the 3-DOF model)",
                                                      "(flown by the 6-DOF model)")
    finite = data["reynolds"][np.isfinite(data["reynolds"])]
    logre = base.table.log10_reynolds
    ds.attrs.update(reynolds_min=float(finite.min()) if finite.size else math.nan,
                    reynolds_max=float(finite.max()) if finite.size else math.nan,
                    table_reynolds_range=[10.0 ** float(logre[0]), 10.0 ** float(logre[-1])] if logre.size > 1
                    else [math.nan, math.nan])
    return ds


def _steady_cross(setup: FlightSetup6, states: np.ndarray) -> np.ndarray:
    """Steady crosswind [m/s] at the heights of ``states`` (turbulence and gust left out)."""
    from tailglide.wind.field import W_GUST, W_TURB, WindField

    p = setup.wind.params.copy()
    p[W_TURB] = p[W_GUST] = 0.0
    x, h = np.nan_to_num(states[:, 0]), np.nan_to_num(states[:, 2])
    return WindField(p, setup.wind.profile).evaluate(np.zeros_like(x), x, h)[:, 1]

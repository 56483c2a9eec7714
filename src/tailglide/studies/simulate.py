"""One deterministic flight of a scenario, returned as an ``xarray.Dataset``."""

from __future__ import annotations

import json
import math

import numpy as np

from tailglide.config.scenario import Scenario
from tailglide.errors import ScenarioError
from tailglide.flight.budget import check_budget
from tailglide.flight.deviations import raw_words
from tailglide.flight.dynamics import air_and_coefficients, air_relative
from tailglide.flight.integrate import (
    DIVERGENCE_ENERGY_RATIO,
    STATUS_DIVERGED,
    STATUS_GROUND,
    BatchResult,
    integrate_batch,
)
from tailglide.flight.setup import FlightSetup, prepare
from tailglide.flight.stability import describe_modes, fastest_rates_1_s
from tailglide.mission import evaluate
from tailglide.studies.wind_report import WIND_VARIABLES, wind_summary, wind_variables

#: Output variables: name -> (units, long name).
VARIABLES = {
    "x": ("m", "range (horizontal distance from release)"),
    "h": ("m", "height above ground"),
    "u": ("m s-1", "body-axis velocity along the chord (forward)"),
    "w": ("m s-1", "body-axis velocity normal to the chord (down)"),
    "q": ("rad s-1", "pitch rate"),
    "theta": ("rad", "pitch angle of the chord to the horizontal"),
    "alpha": ("rad", "angle of attack"),
    "gamma": ("rad", "flight-path angle (velocity above the horizontal)"),
    "airspeed": ("m s-1", "airspeed"),
    "vx": ("m s-1", "earth-frame horizontal velocity"),
    "vz": ("m s-1", "earth-frame vertical velocity (up)"),
    "CL": ("1", "lift coefficient on the reference area"),
    "CD": ("1", "drag coefficient on the reference area"),
    "Cm": ("1", "pitching-moment coefficient about the table reference point (static part)"),
    "reynolds": ("1", "Reynolds number on the chord"),
}


def simulate(scenario: Scenario):
    """Fly ``scenario`` once (no deviations) and return the trajectory Dataset.

    The Dataset has dimension ``time`` and the variables of :data:`VARIABLES` (with wind also
    those of :data:`~tailglide.studies.wind_report.WIND_VARIABLES`), each with a ``units``
    attribute; the scenario itself and the mission verdict are attributes. The turbulence of a
    single flight is that of flight 0 of a campaign with the same seed.

    Examples
    --------
    >>> import tailglide
    >>> ds = tailglide.simulate(tailglide.Scenario())
    >>> bool(ds.attrs["above_ground"])
    True

    With ``dynamics.model = "6dof"`` the flight is the 6-DOF model's
    (:func:`tailglide.studies.simulate6.simulate6`, the variables of its ``VARIABLES6``).
    """
    if scenario.dynamics.model == "6dof":
        from tailglide.studies.simulate6 import simulate6

        return simulate6(scenario)
    setup = prepare(scenario)
    check_budget(scenario, setup.dt_s, output_interval_s=scenario.solver.output_interval_s,
                 n_variables=len(VARIABLES) + 1 + (len(WIND_VARIABLES) if setup.wind.windy else 0))
    result = integrate_batch(
        setup.model,
        setup.initial_state[None, :],
        t_end_s=scenario.t_end_s,
        dt_s=setup.dt_s,
        output_interval_s=scenario.solver.output_interval_s,
        noise_keys=raw_words(scenario.deviations.seed, "noise_key", 0, 1),
        wind=setup.wind,
        record_wind=True,
    )
    if result.diverged[0]:
        raise ScenarioError(divergence_message(setup, float(result.stop_time_s[0])))
    return trajectory_dataset(setup, result, 0)


def divergence_message(setup: FlightSetup, stop_time_s: float) -> str:
    """What diverged, when, and the likely cause (the step against the fastest mode)."""
    sc = setup.scenario
    rates = fastest_rates_1_s(setup.model, setup.initial_state)
    lam_dt = rates["fastest"] * setup.dt_s
    step = f"solver.dt_s = {setup.dt_s:.3g} s" + ("" if sc.solver.dt_s is not None else " (the default)")
    cause = (f"the step is too large for it (|lambda dt| = {lam_dt:.3g} at 1.5 x the release dynamic pressure): "
             "allowed: a smaller solver.dt_s" if lam_dt > 1.0 else
             f"the step resolves it (|lambda dt| = {lam_dt:.3g}), so the aerodynamic data or the mass properties "
             "drive the divergence: check aero.cmq_per_rad, the table, mass.iy_kg_m2 and mass.mass_kg")
    return (f"scenario '{sc.name}': the flight diverged at t = {stop_time_s:.4g} s (state not finite, or kinetic "
            f"energy above {DIVERGENCE_ENERGY_RATIO:g} x the release energy) with {step}; "
            f"{describe_modes(rates)}; {cause}")


def derived_quantities(setup: FlightSetup, states: np.ndarray, factors=(1.0, 1.0, 1.0, 0.0),
                       wind_m_s: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """alpha, gamma, airspeed, earth velocities, coefficients and Reynolds number for states of
    shape ``(n, 6)`` (NaN rows give NaN); alpha, airspeed and Reynolds number relative to the air
    when the wind ``wind_m_s`` (n, 3) is given, velocities and gamma over the ground."""
    u, w, q, theta, x, h = states.T
    n = states.shape[0]
    ua, wa = (u, w) if wind_m_s is None else air_relative(u, w, theta, wind_m_s[:, 0], wind_m_s[:, 2])
    out = {k: np.full(n, np.nan) for k in ("alpha", "airspeed", "CL", "CD", "Cm", "reynolds")}
    ok = ~np.isnan(u)
    for k in np.flatnonzero(ok):
        v, a, _, re, cl, cd, cm = air_and_coefficients(ua[k], wa[k], h[k], *setup.model.kernel_args, *factors)
        out["alpha"][k], out["airspeed"][k], out["reynolds"][k] = a, v, re
        out["CL"][k], out["CD"][k], out["Cm"][k] = cl, cd, cm
    vx = u * np.cos(theta) + w * np.sin(theta)
    vz = u * np.sin(theta) - w * np.cos(theta)
    out.update(vx=vx, vz=vz, gamma=np.arctan2(vz, vx))
    return out


def trajectory_dataset(setup: FlightSetup, result: BatchResult, index: int):
    """Dataset of flight ``index`` of a batch result."""
    import xarray as xr

    states = result.states[index]
    data = dict(zip(("u", "w", "q", "theta", "x", "h"), states.T))
    wind = result.wind_m_s[index] if result.wind_m_s is not None else None
    data.update(derived_quantities(setup, states, wind_m_s=wind))
    variables = dict(VARIABLES)
    if wind is not None:
        data.update(wind_variables(setup, result.time_s, states, wind))
        variables.update(WIND_VARIABLES)
    scenario = setup.scenario
    mission = scenario.mission
    verdict = evaluate(
        result.time_s, states[None, :, 4], states[None, :, 5],
        stop_time_s=result.stop_time_s[index : index + 1], final_range_m=result.final_states[index : index + 1, 4],
        crossing_time_s=min(mission.crossing_time_s, scenario.t_end_s), chord_length_m=mission.chord_length_m,
        release_height_m=scenario.deployment.altitude_m, diverged=result.diverged[index : index + 1],
    )
    ds = xr.Dataset(
        {name: ("time", data[name], {"units": u, "long_name": ln}) for name, (u, ln) in variables.items()},
        coords={"time": ("time", result.time_s, {"units": "s", "long_name": "time since release"})},
    )
    finite_speed = data["airspeed"][~np.isnan(data["airspeed"])]
    ds.attrs.update(
        title=f"tailglide trajectory: {scenario.name}",
        scenario_json=json.dumps(scenario.model_dump(mode="json")),
        aero_source=setup.table.source,
        cg_x_m=setup.cg_m[0], cg_z_m=setup.cg_m[1], iy_kg_m2=setup.iy_kg_m2,
        neutral_point_x_m=setup.neutral_point_x_m, cmq_per_rad=setup.table.cmq_per_rad,
        dt_s=setup.dt_s, crossing_time_s=mission.crossing_time_s, chord_length_m=mission.chord_length_m,
        range_at_crossing_m=float(verdict.range_m[0]), height_at_crossing_m=float(verdict.height_m[0]),
        min_airspeed_m_s=float(finite_speed.min()) if finite_speed.size else math.nan,
        above_ground=int(verdict.above_ground[0]), inside_chord=int(verdict.inside_chord[0]),
        below_release=int(verdict.below_release[0]),
        mission_success=int(verdict.success[0]),
        stop_time_s=float(result.stop_time_s[index]), reached_ground=int(result.status[index] == STATUS_GROUND),
        diverged=int(result.status[index] == STATUS_DIVERGED),
        impact_time_s=float(result.stop_time_s[index]) if result.status[index] == STATUS_GROUND else math.nan,
        **_reynolds_attrs(setup, data["reynolds"]),
        alpha_max_deg=math.degrees(float(result.alpha_max_rad[index])),
        table_alpha_range_deg=[math.degrees(setup.table.alpha_rad[0]), math.degrees(setup.table.alpha_rad[-1])],
        Conventions="CF-1.8",
    )
    if setup.wind.windy:
        ds.attrs["wind_summary"], ds.attrs["crosswind_summary"] = wind_summary(setup)
    return ds


def _reynolds_attrs(setup: FlightSetup, reynolds: np.ndarray) -> dict:
    """The flight's Reynolds-number range and the table's (NaN for a table of one Reynolds
    number, which does not depend on it): the summary warns when the flight left the table's."""
    finite = reynolds[np.isfinite(reynolds)]
    logre = setup.table.log10_reynolds
    table = [10.0 ** float(logre[0]), 10.0 ** float(logre[-1])] if logre.size > 1 else [math.nan, math.nan]
    return {"reynolds_min": float(finite.min()) if finite.size else math.nan,
            "reynolds_max": float(finite.max()) if finite.size else math.nan, "table_reynolds_range": table}

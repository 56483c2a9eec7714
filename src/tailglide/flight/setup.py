"""From a scenario to what the integrator flies: aerodynamic table, centre of gravity, inertia,
atmosphere, initial state and time step."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tailglide.aero.table import AeroTable
from tailglide.atmosphere import AtmosphereTable, standard_atmosphere
from tailglide.config.scenario import Scenario
from tailglide.errors import ScenarioError, TableError
from tailglide.flight.budget import MAX_STEPS_PER_FLIGHT, check_budget, step_count
from tailglide.flight.dynamics import FlightModel, initial_state
from tailglide.flight.integrate import default_time_step_s
from tailglide.flight.stability import (
    RK4_STABILITY_LIMIT,
    STEP_FRACTION,
    describe_modes,
    fastest_rate_1_s,
    fastest_rates_1_s,
)
from tailglide.geometry import DuctedTail
from tailglide.wind import Gust, SteadyWind, WindField, load_wind_table
from tailglide.wind.dryden import SEVERITY_EXCEEDANCE, severity_w20_m_s

#: The largest default step [s] (:func:`~tailglide.flight.integrate.default_time_step_s`).
MAX_DEFAULT_STEP_S = 0.01
#: Angle window over which static derivatives (lift slope, neutral point) are taken [rad].
LINEAR_WINDOW_RAD = math.radians(2.0)


@dataclass(frozen=True, eq=False)
class FlightSetup:
    """A scenario resolved into numbers."""

    scenario: Scenario
    table: AeroTable
    cg_m: tuple[float, float]
    iy_kg_m2: float
    neutral_point_x_m: float
    model: FlightModel
    initial_state: np.ndarray
    dt_s: float
    wind: WindField = field(default_factory=WindField.calm)


def wind_field(scenario: Scenario) -> WindField:
    """The scenario's wind ([environment.wind], .turbulence, .gust) on its release track."""
    env, dep = scenario.environment, scenario.deployment
    steady = steady_wind(scenario)
    turb = env.turbulence
    w20 = 0.0 if not turb.enabled else (turb.w20_m_s if turb.w20_m_s is not None else severity_w20_m_s(turb.severity))
    poe = turb.probability_of_exceedance
    if poe is None and turb.w20_m_s is None:
        poe = SEVERITY_EXCEEDANCE[turb.severity]
    g = env.gust
    gust = None
    if g.enabled:
        by_distance = g.start_distance_m is not None
        gust = Gust(g.amplitude_m_s, g.length_m, g.start_distance_m if by_distance else g.start_time_s,
                    by_distance=by_distance, axis=g.axis, ramp=g.shape == "ramp", speed_m_s=dep.speed_m_s)
    return WindField.build(steady, heading_rad=math.radians(dep.heading_deg), w20_m_s=w20,
                           probability_of_exceedance=poe, gust=gust)


def steady_wind(scenario: Scenario) -> SteadyWind:
    """The scenario's steady wind profile alone."""
    w = scenario.environment.wind
    if w.profile == "table":
        try:
            return load_wind_table(scenario.wind_table_path())
        except TableError as exc:
            raise ScenarioError(f"environment.wind.table = {w.table!r}: {exc}") from None
    return SteadyWind(profile=w.profile, speed_m_s=w.speed_m_s, direction_rad=math.radians(w.direction_deg),
                      reference_height_m=w.reference_height_m, exponent=w.exponent, floor_height_m=w.floor_height_m)


def default_inertia_kg_m2(tail: DuctedTail, mass_kg: float, cg_m: tuple[float, float]) -> float:
    """Pitch inertia of the two sections as thin uniform plates of half the mass each, about the
    centre of gravity [kg m^2]: sum of m/2 (c^2/12 + d_i^2), d_i the distance from the cg to the
    element's mid-chord point. The side plates are neglected."""
    mid = tail.leading_edges_m() + np.array([0.5 * tail.chord_m, 0.0])
    d2 = np.sum((mid - np.asarray(cg_m)) ** 2, axis=1)
    return float(np.sum(0.5 * mass_kg * (tail.chord_m**2 / 12.0 + d2)))


def static_slopes(table: AeroTable, reynolds: float) -> tuple[float, float]:
    """``(dCN/dalpha, dCm/dalpha)`` [1/rad] about the table's reference point, by central
    difference over +-2 deg around alpha = 0 at ``reynolds``; CN = CL cos(alpha) + CD sin(alpha)
    is the normal-force coefficient, whose moment arm is what moves with the cg."""
    a = np.array([-LINEAR_WINDOW_RAD, LINEAR_WINDOW_RAD])
    cl, cd, cm = table.coefficients(a, np.full(2, reynolds) if table.log10_reynolds.size > 1 else None)
    cn = cl * np.cos(a) + cd * np.sin(a)
    return float((cn[1] - cn[0]) / (a[1] - a[0])), float((cm[1] - cm[0]) / (a[1] - a[0]))


def neutral_point_x_m(table: AeroTable, reynolds: float) -> float:
    """Stick-fixed neutral point in the tail frame, x_np = x_ref - c (dCm/dalpha)/(dCN/dalpha) [m]."""
    cna, cma = static_slopes(table, reynolds)
    if not cna > 0:
        raise ScenarioError(f"aerodynamic table: normal-force slope {cna:.4g} /rad near alpha = 0 at the release "
                            f"Re = {reynolds:.3g} is not positive; the neutral point (and a cg from "
                            "mass.static_margin_c) is undefined: give mass.cg_x_m")
    return float(table.moment_reference_m[0] - table.reference_chord_m * cma / cna)


def resolve_aero(scenario: Scenario, *, use_cache: bool = True) -> tuple[AeroTable, float, tuple[float, float]]:
    """The aerodynamic table (Cm about its reference point, Cm_q about the cg), the neutral point
    [m] and the centre of gravity (x, z) in the tail frame [m]. ``use_cache`` False: the built-in
    model's table is neither read from nor written to its caches (a search flies each shape once)."""
    tail = scenario.shape.tail()
    reynolds = release_reynolds(scenario)
    if scenario.aero.source == "builtin":
        from tailglide.aero.builtin import builtin_aero, pitch_damping_per_rad

        aero = builtin_aero(tail, **scenario.aero.builtin_options(), use_cache=use_cache)
        table = aero.table
        x_np = _neutral_point_if_defined(scenario, table, reynolds)
        cg = _cg(scenario, x_np)
        cmq = (scenario.aero.cmq_per_rad if scenario.aero.cmq_per_rad is not None
               else pitch_damping_per_rad(aero, cg, reynolds))
        return table.with_pitch_damping(cmq), x_np, cg
    if scenario.aero.source == "surrogate":
        return _surrogate_aero(scenario, tail, reynolds)
    from tailglide.aero.loader import load_table

    path = scenario.table_path()
    table = load_table(
        path,
        cmq_per_rad=scenario.aero.cmq_per_rad,
        reference_area_m2=tail.reference_area_m2,
        reference_chord_m=tail.chord_m,
        moment_reference_m=(scenario.aero.moment_reference_x_m, scenario.aero.moment_reference_z_m),
    )
    if scenario.mass.cg_x_m is not None:
        return table, math.nan, _cg(scenario, math.nan)
    x_np = neutral_point_x_m(table, reynolds)
    return table, x_np, _cg(scenario, x_np)


def _surrogate_aero(scenario: Scenario, tail: DuctedTail,
                    reynolds: float) -> tuple[AeroTable, float, tuple[float, float]]:
    """The table of the scenario's shape from its Kriging surrogate. Pitch damping as for the
    built-in model (:func:`~tailglide.aero.builtin.pitch_damping_from_slopes`); the elements'
    lift slopes, which a surrogate of the totals does not give, are recovered from the total
    normal-force and moment slopes (:func:`~tailglide.aero.builtin.split_lift_slope`). Against the
    built-in model's own Cm_q (its per-element 3-D slopes) this is within 1 % for the unstaggered
    baseline and 4-32 % low for 15 random staggered shapes in L1 0.3-1.2 c, L2 -1...1 c; flown,
    a change of Cm_q of that size moved range and height at T_b by < 0.6 % and < 2.5 m on four
    shapes (the damping acts in the release transient only). Give ``aero.cmq_per_rad`` to override."""
    from tailglide.aero.builtin import pitch_damping_from_slopes, split_lift_slope
    from tailglide.surrogate.kriging import load_surrogate

    shape = scenario.shape
    table = load_surrogate(scenario.surrogate_path()).table(shape.l1_c, shape.l2_c, chord_m=shape.chord_m,
                                                            span_m=shape.span_m, airfoil=shape.airfoil)
    x_np = neutral_point_x_m(table, reynolds) if scenario.mass.cg_x_m is None else math.nan
    cg = _cg(scenario, x_np)
    cmq = scenario.aero.cmq_per_rad
    if cmq is None:
        slopes = split_lift_slope(tail, *static_slopes(table, reynolds), float(table.moment_reference_m[0]))
        cmq = pitch_damping_from_slopes(tail, slopes, cg)
    return table.with_pitch_damping(cmq), x_np, cg


def _neutral_point_if_defined(scenario: Scenario, table: AeroTable, reynolds: float) -> float:
    """The neutral point [m]; NaN when it is undefined (no positive normal-force slope, e.g. at
    the low Reynolds numbers of a release at a few m/s) but not needed, because the cg is given."""
    try:
        return neutral_point_x_m(table, reynolds)
    except ScenarioError:
        if scenario.mass.cg_x_m is None:
            raise
        return math.nan


def _cg(scenario: Scenario, neutral_point_x: float) -> tuple[float, float]:
    mass = scenario.mass
    if mass.cg_x_m is not None:
        return (float(mass.cg_x_m), float(mass.cg_z_m))
    return (float(neutral_point_x - mass.static_margin_c * scenario.shape.chord_m), float(mass.cg_z_m))


def short_period_rad_s(table: AeroTable, cg_m, iy_kg_m2: float, dynamic_pressure_pa: float, reynolds: float) -> float:
    """Undamped short-period frequency sqrt(-M_alpha / I_y) about the cg [rad/s]
    (|M_alpha| when statically unstable, which sets the step just as well)."""
    cla, cma = static_slopes(table.with_moment_reference(np.asarray(cg_m)), reynolds)
    m_alpha = dynamic_pressure_pa * table.reference_area_m2 * table.reference_chord_m * cma
    return math.sqrt(abs(m_alpha) / iy_kg_m2)


def release_reynolds(scenario: Scenario) -> float:
    """Chord Reynolds number at release (standard atmosphere at the release height)."""
    dep, air = scenario.deployment, standard_atmosphere(scenario.deployment.altitude_m)
    return float(air.density_kg_m3 * dep.speed_m_s * scenario.shape.chord_m / air.dynamic_viscosity_pa_s)


def release_time_step_s(scenario: Scenario, table: AeroTable, cg_m, iy_kg_m2: float,
                        model: FlightModel | None = None) -> float:
    """Default RK4 step for ``scenario``'s release: 1/40 of the short period at 1.5 x the release
    dynamic pressure (margin for the speed a dive can gain), at most 10 ms, and at most
    :data:`~tailglide.flight.stability.STEP_FRACTION` / the fastest mode of the linearised dynamics
    at that dynamic pressure (heave and pitch damping can be far faster than the short period for a
    large, light tail; see :mod:`tailglide.flight.stability`) [s]. ``model``: the flight model of
    ``table``, ``cg_m``, ``iy_kg_m2`` (built from the scenario when not given)."""
    air = standard_atmosphere(scenario.deployment.altitude_m)
    qbar = 1.5 * 0.5 * float(air.density_kg_m3) * scenario.deployment.speed_m_s**2
    dt = default_time_step_s(short_period_rad_s(table, cg_m, iy_kg_m2, qbar, release_reynolds(scenario)))
    model = model if model is not None else _model(scenario, table, cg_m, iy_kg_m2)
    rate = fastest_rate_1_s(model, _initial_state(scenario))
    if not math.isfinite(rate):
        raise ScenarioError("the linearised dynamics at release are not finite; allowed: finite aerodynamic data, "
                            "aero.cmq_per_rad, mass.iy_kg_m2 and mass.mass_kg")
    return min(dt, STEP_FRACTION / rate) if rate > 0 else dt


def _initial_state(scenario: Scenario) -> np.ndarray:
    dep = scenario.deployment
    return initial_state(dep.speed_m_s, math.radians(dep.posture_deg), math.radians(dep.flight_path_deg),
                         math.radians(dep.pitch_rate_deg_s), dep.altitude_m)


def _model(scenario: Scenario, table: AeroTable, cg_m, iy_kg_m2: float) -> FlightModel:
    if scenario.environment.atmosphere == "frozen":
        atmosphere = AtmosphereTable.frozen_at(scenario.deployment.altitude_m)
    else:
        atmosphere = AtmosphereTable.standard()
    return FlightModel.build(table, atmosphere, mass_kg=scenario.mass.mass_kg, iy_kg_m2=iy_kg_m2, cg_m=cg_m,
                             gravity_m_s2=scenario.environment.gravity_m_s2)


def check_step(scenario: Scenario, model: FlightModel, dt_s: float) -> None:
    """Refuse a given ``solver.dt_s`` beyond RK4's stability limit for the fastest mode at release
    (|lambda dt| > 2.785: the flight would diverge at once) and any step whose flight exceeds the
    step budget of :mod:`tailglide.flight.budget`."""
    y0 = _initial_state(scenario)
    try:
        check_budget(scenario, dt_s)
    except ScenarioError as exc:
        if scenario.solver.dt_s is not None or step_count(scenario.t_end_s, MAX_DEFAULT_STEP_S) > MAX_STEPS_PER_FLIGHT:
            raise  # a given step, or a flight too long at any default step
        modes = describe_modes(fastest_rates_1_s(model, y0))
        raise ScenarioError(f"{exc}; the default step follows the {modes}") from None
    if scenario.solver.dt_s is None:
        return
    rates = fastest_rates_1_s(model, y0, 1.0)
    if rates["fastest"] * dt_s > RK4_STABILITY_LIMIT:
        limit = RK4_STABILITY_LIMIT / rates["fastest"]
        raise ScenarioError(f"solver.dt_s = {dt_s:g} s: RK4 is unstable for this tail at that step "
                            f"({describe_modes(rates)}, |lambda dt| = {rates['fastest'] * dt_s:.3g}); "
                            f"allowed: dt_s < {limit:.3g} s "
                            "(or leave dt_s out for the default step)")


def prepare(scenario: Scenario, *, use_cache: bool = True) -> FlightSetup:
    """Resolve ``scenario`` into a :class:`FlightSetup` (``use_cache``: see :func:`resolve_aero`).

    Raises :class:`~tailglide.errors.ScenarioError` when the step is refused (:func:`check_step`)."""
    tail = scenario.shape.tail()
    table, x_np, cg = resolve_aero(scenario, use_cache=use_cache)
    mass = scenario.mass
    iy = mass.iy_kg_m2 if mass.iy_kg_m2 is not None else default_inertia_kg_m2(tail, mass.mass_kg, cg)
    model = _model(scenario, table, cg, iy)
    y0 = _initial_state(scenario)
    dt = scenario.solver.dt_s
    dt = dt if dt is not None else release_time_step_s(scenario, table, cg, iy, model)
    check_step(scenario, model, dt)
    return FlightSetup(scenario, table, cg, float(iy), x_np, model, y0, float(dt), wind_field(scenario))

"""Scenario: every input of a study, validated into typed, frozen models.

A scenario is read from TOML (:func:`load_scenario`) or built in Python. Lengths are in metres
unless the key says chords (``_c``); angles in degrees at this edge only (keys end in ``_deg``),
converted to radians by the properties the physics uses.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from tailglide.config.limits import check_extent, check_scenario
from tailglide.config.optimization import Optimization
from tailglide.config.wind import Gust, Turbulence, Wind, WindDeviation
from tailglide.errors import ScenarioError
from tailglide.geometry import DuctedTail, Naca4

_MODEL = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

#: Longest crossing time T_b a mission may ask for (the largest ``solver.t_end_s``) [s].
MAX_CROSSING_TIME_S = 3600.0


class Shape(BaseModel):
    """[shape]: the two NACA sections and their relative position (paper's Figure 3)."""

    model_config = _MODEL
    airfoil: str = "0012"
    """NACA 4-digit designation of both sections."""
    chord_m: Annotated[float, Field(ge=0.01, le=5)] = 0.2
    """Chord c of each section [m], 0.01 to 5 (a ducted tail of centimetres to a few metres)."""
    span_m: Annotated[float, Field(ge=0.01, le=5)] = 0.2
    """Span b of each section, the duct width between the side plates [m], 0.01 to 5."""
    l1_c: Annotated[float, Field(gt=0, le=20)] = 1.0
    """L1: vertical distance between the chord lines [chords], > 0 to 20, at most 10 m (L1 c) and the
    sections clear by 1 % of chord."""
    l2_c: Annotated[float, Field(ge=-5, le=5)] = 0.0
    """L2: horizontal distance between the trailing edges, positive when the upper one is ahead
    [chords], -5 to 5, at most 10 m (|L2| c)."""
    plate_thickness_m: Annotated[float, Field(gt=0, le=0.5)] | None = None
    """Thickness of each side plate [m] in the 3-D CFD (``tailglide cfd ... --dimension 3``), > 0 to 0.5
    and below both the sections' smallest clearance and half the span; unset: 0.025 chords. The
    built-in model and the 2-D CFD take the plates as infinitely thin end plates."""
    plate_edge: Literal["round", "square"] = "round"
    """Rim of the side plates in the 3-D CFD: "round" (fillets of 0.45 times the thickness) or
    "square"."""

    @model_validator(mode="after")
    def _sections_valid(self) -> "Shape":
        if len(self.airfoil) > 20:  # the geometry's message would repeat the whole text
            raise ValueError(f"airfoil = {self.airfoil[:20]!r}... ({len(self.airfoil)} characters): not a NACA 4-digit "
                             "designation; allowed: four digits such as '0012' or 'NACA2412'")
        Naca4.from_code(self.airfoil)
        check_extent(self.chord_m, self.l1_c, self.l2_c)
        self.tail().check_clearance()
        if self.plate_thickness_m is not None:
            tail = self.tail()
            limit = min(tail.min_clearance_m(), 0.5 * self.span_m)
            if self.plate_thickness_m >= limit:  # a plate as thick as the gap it closes is a block
                raise ValueError(f"plate_thickness_m = {self.plate_thickness_m:g} m with l1_c = {self.l1_c:g}, "
                                 f"l2_c = {self.l2_c:g}: allowed: below the sections' smallest clearance "
                                 f"({tail.min_clearance_m():.4g} m) and half the span ({0.5 * self.span_m:g} m)")
        return self

    def tail(self) -> DuctedTail:
        """The geometry object."""
        return DuctedTail(self.airfoil, self.chord_m, self.span_m, self.l1_c * self.chord_m, self.l2_c * self.chord_m)


class Mass(BaseModel):
    """[mass]: mass properties. The paper's Table 1 says "1 g"; that cannot produce its glides, so
    the default is 1 kg (see README)."""

    model_config = _MODEL
    mass_kg: Annotated[float, Field(ge=0.001, le=50)] = 1.0
    """Mass [kg], 0.001 to 50 (grams to tens of kilograms)."""
    iy_kg_m2: Annotated[float, Field(ge=1e-10, le=1e6)] | None = None
    """Pitch moment of inertia about the centre of gravity [kg m^2], 1e-10 to 1e6, and its radius
    of gyration sqrt(iy / mass) 0.05 to 20 chords; default: the two sections as thin uniform
    plates of half the mass each (see :func:`tailglide.flight.setup.default_inertia_kg_m2`)."""
    ix_kg_m2: Annotated[float, Field(ge=1e-10, le=1e6)] | None = None
    """6-DOF model only: roll moment of inertia about the cg (body x, forward) [kg m^2], 1e-10 to
    1e6; default from the geometry (:mod:`tailglide.flight.mass`). The tensor must be positive
    definite."""
    iz_kg_m2: Annotated[float, Field(ge=1e-10, le=1e6)] | None = None
    """6-DOF model only: yaw moment of inertia about the cg (body z, down) [kg m^2], 1e-10 to 1e6;
    default from the geometry."""
    ixz_kg_m2: Annotated[float, Field(ge=-1e6, le=1e6)] | None = None
    """6-DOF model only: product of inertia I_xz = integral of x z dm in body axes [kg m^2],
    -1e6 to 1e6 with ix_kg_m2 * iz_kg_m2 > ixz_kg_m2^2; default from the geometry."""
    static_margin_c: Annotated[float, Field(ge=-1, le=2)] = 0.10
    """Used when ``cg_x_m`` is not given: the centre of gravity is this many chords ahead of the
    neutral point computed by the aerodynamic model [chords], -1 to 2."""
    cg_x_m: Annotated[float, Field(ge=-100, le=100)] | None = None
    """Centre of gravity in the tail frame (x aft of the reference point midway between the two
    quarter-chord points) [m], within 2 chords of the sections (and -100 to 100). Overrides
    ``static_margin_c``."""
    cg_z_m: Annotated[float, Field(ge=-100, le=100)] = 0.0
    """Height of the centre of gravity above the reference point [m], within 2 chords of the
    sections (and -100 to 100)."""


class Aero(BaseModel):
    """[aero]: where the aerodynamic coefficients come from."""

    model_config = _MODEL
    source: Literal["builtin", "table", "surrogate"] = "builtin"
    span_model: Literal["3d", "2d"] = "3d"
    """Built-in model only: "3d" for the finite duct with side plates (vortex lattice), "2d" for
    sections per unit span (quasi two-dimensional)."""
    transition: Literal["free", "turbulent"] = "free"
    """Built-in model only: boundary-layer transition of the section data, "free" (e^N, Ncrit 9)
    or "turbulent" (tripped at 5 % chord on both surfaces, like the fully turbulent 2-D RANS)."""
    coupling: Literal["none", "circulation", "viscous"] = "none"
    """Built-in model only: "circulation" couples the pair viscously (each element's viscous lift
    loss felt by the other, and the couple of their streamwise forces), "viscous" adds what the
    pair's boundary layers and wakes change, from a viscous-inviscid interaction of the pair (needs
    transition = "turbulent"; 20-50 s per table), "none" takes the interference from the inviscid
    pair."""
    section_data: Literal["neuralfoil", "rans"] = "neuralfoil"
    """Built-in model only: "neuralfoil" section polars, or "rans": the turbulent ones corrected to
    the project's own k-omega SST RANS of the isolated section (NACA 0012 only; needs
    transition = "turbulent")."""
    table: str | None = None
    """Table file (CSV or NetCDF) for ``source = "table"``, relative to the scenario file."""
    surrogate: str | None = None
    """Kriging surrogate file (NetCDF, from ``tailglide surrogate``) for ``source = "surrogate"``,
    relative to the scenario file; it gives the table of the scenario's [shape]."""
    cmq_per_rad: Annotated[float, Field(ge=-10000, le=0)] | None = None
    """Pitch damping dCm/d(q c/2V) about the centre of gravity [1/rad], -10000 to 0 (damping,
    never driving); required for tables without it."""
    moment_reference_x_m: Annotated[float, Field(ge=-100, le=100)] = 0.0
    """x of the point about which a table's Cm is given (tail frame) [m], within 2 chords of the
    sections (and -100 to 100)."""
    moment_reference_z_m: Annotated[float, Field(ge=-100, le=100)] = 0.0
    """z of that point [m], within 2 chords of the sections (and -100 to 100)."""
    lateral_table: str | None = None
    """6-DOF model only: CSV of the user's lateral-directional derivatives (wind tunnel, CFD), relative
    to the scenario file, each row about the point it gives (moved to the cg exactly); the derivatives
    it leaves out are the vortex lattice's (format in :mod:`tailglide.aero.lateral_table`)."""

    @model_validator(mode="after")
    def _source_needs_file(self) -> "Aero":
        if self.lateral_table is not None and ("\0" in self.lateral_table or not self.lateral_table.strip()):
            raise ValueError(f"lateral_table = {self.lateral_table!r}: allowed: a file path (not empty, without NUL "
                             "characters)")
        if self.section_data == "rans" and self.transition != "turbulent":
            raise ValueError(f"section_data = 'rans' with transition = '{self.transition}': the RANS sections are "
                             "fully turbulent; allowed: transition = 'turbulent'")
        if self.coupling == "viscous" and self.transition != "turbulent":
            raise ValueError(f"coupling = 'viscous' with transition = '{self.transition}': the interaction's boundary "
                             "layers are fully turbulent; allowed: transition = 'turbulent'")
        files = {"table": self.table, "surrogate": self.surrogate}
        what = {"table": "a CSV or NetCDF table", "surrogate": "a surrogate file written by 'tailglide surrogate'"}
        if self.source in files and not files[self.source]:
            raise ValueError(f"source = '{self.source}' needs the key '{self.source}' ({what[self.source]} path)")
        for key, value in files.items():
            if value is not None and "\0" in value:
                raise ValueError(f"{key} = {value!r}: a file path cannot contain a NUL character")
            if value and key != self.source:
                raise ValueError(f"{key} is given but source = '{self.source}'; set source = '{key}' to use the file")
        return self

    def builtin_options(self) -> dict:
        """The built-in model's settings, as keyword arguments of ``builtin_aero`` and
        ``builtin_source``: one place, so that a flight, a surrogate fitted for a search and the GUI's
        preview are all the same model."""
        return {"span_model": self.span_model, "transition": self.transition, "coupling": self.coupling,
                "section_data": self.section_data}


class Deployment(BaseModel):
    """[deployment]: release conditions."""

    model_config = _MODEL
    altitude_m: Annotated[float, Field(gt=0, le=20000)] = 500.0
    """Release height above the ground [m], > 0 to 20000."""
    speed_m_s: Annotated[float, Field(ge=1, le=340)] = 60.0
    """Release airspeed V1 [m/s], 1 to 340."""
    posture_deg: Annotated[float, Field(ge=-90, le=90)] = 8.0
    """Pitch angle theta0 of the chord to the horizontal at release [deg], -90 to 90."""
    flight_path_deg: Annotated[float, Field(ge=-90, le=90)] = 0.0
    """Angle of the velocity to the horizontal at release (0 = horizontal, so alpha0 = posture) [deg], -90 to 90."""
    pitch_rate_deg_s: Annotated[float, Field(ge=-3600, le=3600)] = 0.0
    """Pitch rate at release [deg/s], -3600 to 3600."""
    sideslip_deg: Annotated[float, Field(gt=-90, lt=90)] = 0.0
    """6-DOF model only: sideslip beta0 at release, positive with the wind from the right [deg],
    between -90 and 90 (exclusive)."""
    bank_deg: Annotated[float, Field(ge=-180, le=180)] = 0.0
    """6-DOF model only: bank (roll) angle phi0 at release, right wing down positive [deg], -180 to 180."""
    roll_rate_deg_s: Annotated[float, Field(ge=-3600, le=3600)] = 0.0
    """6-DOF model only: roll rate p at release [deg/s], -3600 to 3600."""
    yaw_rate_deg_s: Annotated[float, Field(ge=-3600, le=3600)] = 0.0
    """6-DOF model only: yaw rate r at release [deg/s], -3600 to 3600."""
    heading_deg: Annotated[float, Field(ge=0, le=360)] = 0.0
    """Release track, clockwise from north [deg], 0 to 360: the direction of the range x (a wind
    component along it is a tailwind)."""


class Mission(BaseModel):
    """[mission]: the defended hemisphere and the UAV crossing it (paper's eq 5)."""

    model_config = _MODEL
    zone_radius_m: Annotated[float, Field(gt=0, le=100000)] = 707.0
    """Radius R of the defended hemisphere [m], > 0 to 100000 and above ``uav_altitude_m``."""
    uav_altitude_m: Annotated[float, Field(ge=0, le=20000)] = 500.0
    """UAV altitude H2 [m], 0 to 20000 and below ``zone_radius_m``."""
    uav_speed_m_s: Annotated[float, Field(ge=1, le=1000)] = 100.0
    """UAV speed V2 [m/s], 1 to 1000; the crossing time T_b = 2 sqrt(R^2 - H2^2) / V2 at most 3600 s."""
    min_track_offset_m: Annotated[float, Field(ge=0, le=100000)] = 0.0
    """6-DOF only: the least lateral distance |y| [m] of the decoy from the UAV's track at T_b for a
    success, 0 to 100000 (0: no margin); the 6-DOF verdict also asks the decoy to be inside the
    hemisphere's footprint at T_b."""

    @model_validator(mode="after")
    def _uav_inside(self) -> "Mission":
        if self.uav_altitude_m >= self.zone_radius_m:
            raise ValueError(
                f"uav_altitude_m = {self.uav_altitude_m:g} is not below zone_radius_m = {self.zone_radius_m:g}: "
                "the UAV would not cross the hemisphere; allowed: uav_altitude_m < zone_radius_m"
            )
        if self.crossing_time_s > MAX_CROSSING_TIME_S:
            raise ValueError(
                f"zone_radius_m = {self.zone_radius_m:g}, uav_altitude_m = {self.uav_altitude_m:g} and "
                f"uav_speed_m_s = {self.uav_speed_m_s:g} give a crossing time T_b = {self.crossing_time_s:.6g} s; "
                f"allowed: T_b = 2 sqrt(R^2 - H2^2) / V2 <= {MAX_CROSSING_TIME_S:g} s"
            )
        return self

    @property
    def chord_length_m(self) -> float:
        """Length of the UAV's path inside the hemisphere, 2 sqrt(R^2 - H2^2) [m]."""
        return 2.0 * math.sqrt(self.zone_radius_m**2 - self.uav_altitude_m**2)

    @property
    def crossing_time_s(self) -> float:
        """T_b = 2 sqrt(R^2 - H2^2) / V2 [s]."""
        return self.chord_length_m / self.uav_speed_m_s


class Solver(BaseModel):
    """[solver]: integration settings."""

    model_config = _MODEL
    dt_s: Annotated[float, Field(ge=1e-6, le=1)] | None = None
    """Fixed RK4 step [s], 1e-6 to 1, at most 10 million steps to the end time; default from the
    short-period frequency (see :func:`tailglide.flight.integrate.default_time_step_s`)."""
    t_end_s: Annotated[float, Field(ge=0.001, le=3600)] | None = None
    """End time [s], 0.001 to 3600; default the crossing time T_b."""
    output_interval_s: Annotated[float, Field(ge=0.001, le=60)] = 0.05
    """Interval of the output grid [s], 0.001 to 60, at most 100000 intervals to the end time."""


class Environment(BaseModel):
    """[environment]: gravity and atmosphere."""

    model_config = _MODEL
    gravity_m_s2: Annotated[float, Field(ge=1, le=25)] = 9.80665
    """Gravitational acceleration [m/s^2], 1 to 25."""
    atmosphere: Literal["isa", "frozen"] = "isa"
    """"isa": ICAO standard atmosphere at the current height; "frozen": the release-height values
    throughout (used for closed-form checks)."""
    wind: Wind = Wind()
    turbulence: Turbulence = Turbulence()
    gust: Gust = Gust()


class Dynamics(BaseModel):
    """[dynamics]: which equations fly the tail."""

    model_config = _MODEL
    model: Literal["3dof", "6dof"] = "3dof"
    """"3dof": the paper's longitudinal model in the vertical plane; "6dof": the rigid body in
    three dimensions (quaternion attitude, lateral-directional derivatives of the duct)."""


#: Keys that only the 6-DOF model flies (section, key): a 3-DOF scenario refuses them when not 0/None.
SIX_DOF_KEYS = (("deployment", "sideslip_deg"), ("deployment", "bank_deg"), ("deployment", "roll_rate_deg_s"),
                ("deployment", "yaw_rate_deg_s"), ("mass", "ix_kg_m2"), ("mass", "iz_kg_m2"),
                ("mass", "ixz_kg_m2"), ("mission", "min_track_offset_m"), ("aero", "lateral_table"))


def _check_six_dof_keys(scenario: "Scenario") -> None:
    if scenario.dynamics.model == "6dof":
        return
    for section, key in SIX_DOF_KEYS:
        value = getattr(getattr(scenario, section), key)
        if value not in (None, 0.0):
            shown = repr(value) if isinstance(value, str) else f"{value:g}"
            raise ValueError(f"[{section}] {key} = {shown} is given but [dynamics] model = '3dof', which flies in "
                             "the vertical plane only; allowed: [dynamics] model = '6dof', or leave the key out")


Distribution = Literal["normal", "uniform"]


class CoefficientDeviation(BaseModel):
    """One aerodynamic coefficient's deviation (paper's eq 7–8): C = (1 + N sigma) C_N, one draw
    of N per flight."""

    model_config = _MODEL
    enabled: bool = True
    sigma: Annotated[float, Field(ge=0, le=0.1)] = 0.02
    """Relative standard deviation, 0 to 0.1 (0.02: the paper's 3 sigma = 6 %); at most 0.1 so
    that 1 + N sigma stays positive for every draw (|N| < 8.3 for a normal, sqrt(3) for a uniform)."""
    distribution: Distribution = "normal"
    """"normal", or "uniform" with the same standard deviation (+-sqrt(3) sigma)."""


class DensityDeviation(BaseModel):
    """Air-density deviation (paper's eq 9–10): rho = (1 + N sigma_rho(h)) rho_N with
    sigma_rho(h) = 0.003517 exp(h / 26629.77), one draw of N per flight."""

    model_config = _MODEL
    enabled: bool = True
    scale: Annotated[float, Field(ge=0, le=10)] = 1.0
    """Multiplies sigma_rho(h), 0 to 10 (at 20 km, 10 sigma_rho = 0.074: the density stays positive
    for every draw)."""
    distribution: Distribution = "normal"


class ProcessNoise(BaseModel):
    """System-model deviation (paper's eq 6): random walk on the body velocities u and w."""

    model_config = _MODEL
    enabled: bool = True
    sigma_u_m_s_sqrt_s: Annotated[float, Field(ge=0, le=10)] = 0.1
    """Intensity on u [m/s/sqrt(s)], 0 to 10: after t seconds the velocity has spread sigma sqrt(t).
    The paper gives no value; 0.1 is this package's default (0.32 m/s after 10 s)."""
    sigma_w_m_s_sqrt_s: Annotated[float, Field(ge=0, le=10)] = 0.1
    """Intensity on w [m/s/sqrt(s)], 0 to 10."""


class Deviations(BaseModel):
    """[deviations]: what a Monte Carlo campaign draws for each flight (deterministic flights
    ignore this section)."""

    model_config = _MODEL
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 20240517
    """Master seed, an integer 0 to 9223372036854775807 (2^63 - 1); each flight's draws derive from
    (seed, flight index) only."""
    process_noise: ProcessNoise = ProcessNoise()
    cl: CoefficientDeviation = CoefficientDeviation()
    cd: CoefficientDeviation = CoefficientDeviation()
    cm: CoefficientDeviation = CoefficientDeviation()
    density: DensityDeviation = DensityDeviation()
    wind: WindDeviation = WindDeviation()


class Scenario(BaseModel):
    """A complete study input; every section has defaults reproducing the paper's baseline."""

    model_config = _MODEL
    name: str = "scenario"
    """Name of the study, without control characters."""
    shape: Shape = Shape()
    mass: Mass = Mass()
    aero: Aero = Aero()
    deployment: Deployment = Deployment()
    mission: Mission = Mission()
    solver: Solver = Solver()
    environment: Environment = Environment()
    dynamics: Dynamics = Dynamics()
    deviations: Deviations = Deviations()
    optimize: Optimization = Optimization()
    base_dir: str = Field(default=".", exclude=True)
    """Directory that relative paths in the scenario are taken from (the scenario file's)."""

    @field_validator("name")
    @classmethod
    def _printable(cls, name: str) -> str:
        if any(ord(ch) < 0x20 or ord(ch) == 0x7F for ch in name):
            raise ValueError("allowed: text without control characters (newline, tab, NUL, ...)")
        return name

    @model_validator(mode="after")
    def _keys_agree(self) -> "Scenario":
        check_scenario(self)
        _check_six_dof_keys(self)
        return self

    @property
    def t_end_s(self) -> float:
        """End time of a flight [s]: ``solver.t_end_s`` or the crossing time."""
        return self.solver.t_end_s if self.solver.t_end_s is not None else self.mission.crossing_time_s

    def table_path(self) -> Path | None:
        """Absolute path of the aerodynamic table, if any."""
        return self._path(self.aero.table)

    def wind_table_path(self) -> Path | None:
        """Absolute path of the wind table, if any."""
        return self._path(self.environment.wind.table)

    def lateral_table_path(self) -> Path | None:
        """Absolute path of the lateral derivatives' table, if any."""
        return self._path(self.aero.lateral_table)

    def surrogate_path(self) -> Path | None:
        """Absolute path of the surrogate file, if any."""
        return self._path(self.aero.surrogate)

    def _path(self, name: str | None) -> Path | None:
        if name is None:
            return None
        path = Path(name)
        return path if path.is_absolute() else Path(self.base_dir) / path

    def replace(self, **sections) -> "Scenario":
        """A copy with some fields changed, validated again, e.g.
        ``s.replace(deployment={"speed_m_s": 80.0})``; a value out of bounds raises
        :class:`~tailglide.errors.ScenarioError` (the message of a scenario file's)."""
        from pydantic import ValidationError

        from tailglide.config.messages import format_validation_error

        data = self.model_dump()
        for key, value in sections.items():
            if isinstance(value, dict):
                data[key] = {**data[key], **value}
            else:
                data[key] = value
        try:
            return Scenario.model_validate({**data, "base_dir": self.base_dir})
        except ValidationError as exc:
            raise ScenarioError(format_validation_error(exc, f"scenario {self.name!r}", type(self))) from None

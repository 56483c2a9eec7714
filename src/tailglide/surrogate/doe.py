"""Designs of experiments over the tail's shape and flow, and their evaluation (paper, Section 3.4).

The five variables, in this order everywhere: ``l1_c`` (gap L1 / c), ``l2_c`` (stagger L2 / c),
``alpha_deg`` [deg], ``speed_m_s`` (V) and ``altitude_m`` (H). Two designs:

* :func:`latin_hypercube` — ``n_shapes`` shapes from a Latin hypercube in (L1, L2), each flown at
  ``flow_points`` conditions; the ``n_shapes * flow_points`` conditions are themselves a Latin
  hypercube in (alpha, V, H), dealt out at random to the shapes. Grouping several conditions per
  shape is what makes a design cheap: the aerodynamic table of a shape is built once (~0.03 s for
  the built-in model) and covers every angle and Reynolds number.
* :func:`full_grid` — the paper's "n equal parts": each range cut into n equal parts, i.e. n + 1
  levels including both ends, and every combination.

:func:`evaluate` asks an aerodynamic source for CL, CD, Cm at each sample, one table per distinct
shape, interpolated at the sample's (alpha, Re) with Re = rho V c / mu from
:func:`tailglide.atmosphere.standard_atmosphere`. **Shapes whose sections overlap** (or come closer
than :data:`tailglide.geometry.tail.MIN_CLEARANCE_CHORDS`) are not tails: their samples are skipped,
not the bounds refused (the overlapping corner of a box is often small, e.g. small L1 with small
|L2|), and reported — a warning, and the ``skipped_shapes`` attribute of the result. A sample
outside the source's own angle or Reynolds range is an error (tables clamp; a design must not).

Samples are an :class:`xarray.Dataset` over ``sample`` with variables ``l1_c, l2_c, alpha_deg,
speed_m_s, altitude_m`` (and, once evaluated, ``reynolds, CL, CD, Cm``); attributes ``bounds``
(JSON), ``design`` and, once evaluated, ``source``, ``airfoil``, ``chord_m``, ``span_m``,
``skipped_shapes`` (JSON list of [l1_c, l2_c]). Save with :func:`tailglide.io.save_netcdf`.
"""

from __future__ import annotations

import itertools
import json
import math
import warnings
from dataclasses import dataclass, fields
from typing import Callable

import numpy as np

from tailglide.aero.threads import single_threaded_blas
from tailglide.errors import AeroDataError

VARIABLES = ("l1_c", "l2_c", "alpha_deg", "speed_m_s", "altitude_m")
UNITS = {"l1_c": "1", "l2_c": "1", "alpha_deg": "deg", "speed_m_s": "m s-1", "altitude_m": "m",
         "reynolds": "1", "CL": "1", "CD": "1", "Cm": "1"}
#: Heights the integrator's atmosphere covers [m] (:data:`tailglide.atmosphere.TABLE_MIN_HEIGHT_M`...).
ALTITUDE_LIMITS_M = (-1000.0, 12000.0)
EXACT_HEIGHTS = 4096


@dataclass(frozen=True)
class DesignBounds:
    """Closed ranges ``(lo, hi)`` of the five design variables; ``lo == hi`` fixes a variable.

    Defaults: a working envelope around the paper's baseline (release at 500 m and 30-80 m/s), not
    ranges from the paper.
    """

    l1_c: tuple[float, float] = (0.4, 1.2)
    l2_c: tuple[float, float] = (-0.9, 0.5)
    alpha_deg: tuple[float, float] = (-4.0, 12.0)
    speed_m_s: tuple[float, float] = (25.0, 100.0)
    altitude_m: tuple[float, float] = (0.0, 1000.0)

    def __post_init__(self) -> None:
        rules = {"l1_c": (0.0, math.inf, "L1 / c > 0"), "l2_c": (-math.inf, math.inf, "finite L2 / c"),
                 "alpha_deg": (-180.0, 180.0, "-180 <= alpha_deg <= 180"),
                 "speed_m_s": (0.0, math.inf, "speed_m_s > 0"),
                 "altitude_m": (*ALTITUDE_LIMITS_M, f"{ALTITUDE_LIMITS_M[0]:g} <= altitude_m <= "
                                                    f"{ALTITUDE_LIMITS_M[1]:g}")}
        for name in VARIABLES:
            value = getattr(self, name)
            try:
                lo, hi = (float(v) for v in value)
            except (TypeError, ValueError):
                raise ValueError(f"bounds {name} = {value!r}: allowed: a pair (lo, hi) of numbers") from None
            low, high, allowed = rules[name]
            strict = name in ("l1_c", "speed_m_s")
            inside = (lo > low if strict else lo >= low) and hi <= high
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi and inside):
                raise ValueError(f"bounds {name} = ({lo!r}, {hi!r}): allowed: finite lo <= hi with {allowed}")
            object.__setattr__(self, name, (lo, hi))

    def as_array(self) -> np.ndarray:
        """``(5, 2)`` array of (lo, hi) in :data:`VARIABLES` order."""
        return np.array([getattr(self, n) for n in VARIABLES], dtype=float)

    def to_json(self) -> str:
        return json.dumps({n: list(getattr(self, n)) for n in VARIABLES})

    @classmethod
    def from_json(cls, text: str) -> "DesignBounds":
        data = json.loads(text)
        return cls(**{f.name: tuple(data[f.name]) for f in fields(cls)})

    def check(self, **values) -> None:
        """Raise :class:`AeroDataError` naming the first variable with a value outside its range.

        Values are arrays (any shape); a relative slack of 1e-9 of the range absorbs rounding.
        """
        for name, value in values.items():
            lo, hi = getattr(self, name)
            v = np.asarray(value, dtype=float)
            slack = 1e-9 * max(hi - lo, abs(lo), abs(hi), 1.0)
            bad = ~((v >= lo - slack) & (v <= hi + slack))  # NaN is outside
            if np.any(bad):
                shown = float(v.ravel()[np.flatnonzero(bad.ravel())[0]])
                raise AeroDataError(f"{name} = {shown!r} is outside the surrogate's design bounds "
                                    f"[{lo:g}, {hi:g}]; allowed: values inside the bounds (no extrapolation)")

    def reynolds_range(self, chord_m: float) -> tuple[float, float]:
        """Smallest and largest Re = rho V c / mu over the box (rho / mu sampled every 10 m)."""
        h0, h1 = self.altitude_m
        ratio = _density_over_viscosity(np.linspace(h0, h1, max(2, int((h1 - h0) / 10.0) + 1)))
        v0, v1 = self.speed_m_s
        return float(v0 * chord_m * ratio.min()), float(v1 * chord_m * ratio.max())


def reynolds_number(speed_m_s, altitude_m, chord_m: float) -> np.ndarray:
    """Re = rho V c / mu on the chord, ICAO standard atmosphere.

    Up to :data:`EXACT_HEIGHTS` heights are evaluated exactly; more (a large prediction)
    interpolate rho / mu linearly between whole metres: a relative error below 1e-9 above sea
    level ((1 m)^2 / (8 H^2), H ~ 9 km its scale height), up to 3e-7 within the metre below it.
    """
    speed, height = np.broadcast_arrays(np.asarray(speed_m_s, dtype=float), np.asarray(altitude_m, dtype=float))
    if height.size <= EXACT_HEIGHTS:
        return speed * chord_m * _density_over_viscosity(height)
    h0 = math.floor(float(height.min()))
    grid = _density_over_viscosity(np.arange(h0, math.ceil(float(height.max())) + 2.0))
    s = height - h0
    i = np.minimum(s.astype(np.int64), grid.size - 2)  # heights >= h0: truncation is floor
    w = s - i
    return speed * chord_m * ((1.0 - w) * grid[i] + w * grid[i + 1])


def _density_over_viscosity(height_m: np.ndarray) -> np.ndarray:
    from tailglide.atmosphere import standard_atmosphere

    air = standard_atmosphere(np.asarray(height_m, dtype=float))
    return np.asarray(air.density_kg_m3 / air.dynamic_viscosity_pa_s, dtype=float)


def latin_hypercube(bounds: DesignBounds, n_shapes: int, *, flow_points: int = 1, seed: int = 0):
    """``n_shapes * flow_points`` samples: shapes from a Latin hypercube in (L1, L2), conditions from
    a Latin hypercube in (alpha, V, H) dealt ``flow_points`` to a shape (scipy.stats.qmc, seeded)."""
    from scipy.stats import qmc

    if int(n_shapes) < 1 or int(flow_points) < 1:
        raise ValueError(f"n_shapes = {n_shapes!r}, flow_points = {flow_points!r}: allowed: integers >= 1")
    n_shapes, flow_points = int(n_shapes), int(flow_points)
    rng = np.random.default_rng(seed)
    shapes = qmc.LatinHypercube(d=2, seed=rng).random(n_shapes)
    flow = qmc.LatinHypercube(d=3, seed=rng).random(n_shapes * flow_points)
    unit = np.column_stack([np.repeat(shapes, flow_points, axis=0), flow])
    b = bounds.as_array()
    values = b[:, 0] + unit * (b[:, 1] - b[:, 0])
    return _design_dataset(values, bounds,
                           f"latin hypercube: {n_shapes} shapes x {flow_points} conditions, seed {seed}")


def full_grid(bounds: DesignBounds, n_parts):
    """The paper's full grid: each range cut into ``n_parts`` equal parts (n + 1 levels, ends
    included; a fixed variable has one level). ``n_parts`` is one integer or a mapping from
    variable name to integer."""
    parts = {n: n_parts for n in VARIABLES} if not isinstance(n_parts, dict) else dict(n_parts)
    unknown = set(parts) - set(VARIABLES)
    if unknown or len(parts) != len(VARIABLES):
        raise ValueError(f"n_parts: keys {sorted(parts)}; allowed: exactly {', '.join(VARIABLES)}")
    levels = []
    for name in VARIABLES:
        n, (lo, hi) = parts[name], getattr(bounds, name)
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n_parts[{name!r}] = {n!r}: allowed: an integer >= 1")
        levels.append(np.array([lo]) if lo == hi else np.linspace(lo, hi, int(n) + 1))
    values = np.array(list(itertools.product(*levels)), dtype=float)
    return _design_dataset(values, bounds, "full grid: " + " x ".join(str(lv.size) for lv in levels) + " levels")


def _design_dataset(values: np.ndarray, bounds: DesignBounds, design: str):
    import xarray as xr

    data = {n: ("sample", values[:, i], {"units": UNITS[n]}) for i, n in enumerate(VARIABLES)}
    return xr.Dataset(data, attrs={"bounds": bounds.to_json(), "design": design})


def builtin_source(span_model: str = "3d", *, transition: str = "free", coupling: str = "none",
                   section_data: str = "neuralfoil", use_cache: bool = False) -> Callable:
    """The built-in model as a source: ``tail -> AeroTable``, with the settings of
    :func:`tailglide.aero.builtin.builtin_aero` (checked here, before any shape is evaluated; a
    scenario's are ``Aero.builtin_options()``). The disk cache is off by default: a design of many
    shapes would fill it with tables used once. ``source.options`` holds the settings."""
    from tailglide.aero.builtin import builtin_aero
    from tailglide.aero.settings import check_options, describe_options

    options = {"span_model": span_model, "transition": transition, "coupling": coupling, "section_data": section_data}
    check_options(**options)

    def source(tail):
        return builtin_aero(tail, **options, use_cache=use_cache).table

    source.name = f"built-in ({describe_options(**options)})"
    source.options = options
    return source


def design_shapes(l1_c, l2_c, *, airfoil: str, chord_m: float, span_m: float):
    """The distinct shapes of a design: ``(shapes (k, 2), which (n,) shape index of each sample,
    tails {index: DuctedTail} of the valid ones, skipped [[l1_c, l2_c], ...] of the overlapping)``."""
    from tailglide.geometry import DuctedTail

    shapes, which = np.unique(np.column_stack([np.ravel(l1_c), np.ravel(l2_c)]), axis=0, return_inverse=True)
    tails, skipped = {}, []
    for k, (l1, l2) in enumerate(shapes):
        tail = DuctedTail(airfoil=airfoil, chord_m=chord_m, span_m=span_m, gap_m=l1 * chord_m, stagger_m=l2 * chord_m)
        try:
            tail.check_clearance()
        except ValueError:
            skipped.append([float(l1), float(l2)])
            continue
        tails[k] = tail
    return shapes, which.ravel(), tails, skipped


def evaluate(design, source: Callable | None = None, *, airfoil: str = "0012", chord_m: float = 0.2,
             span_m: float = 0.2):
    """CL, CD, Cm of every sample of ``design`` from ``source`` (``DuctedTail -> AeroTable``; default
    the built-in 3-D model), one table per distinct shape. Overlapping shapes are skipped and
    reported (module docstring). Returns the evaluated samples."""
    source = source or builtin_source("3d")
    x = {n: np.asarray(design[n].values, dtype=float) for n in VARIABLES}
    reynolds = reynolds_number(x["speed_m_s"], x["altitude_m"], chord_m)
    shapes, which, tails, skipped = design_shapes(x["l1_c"], x["l2_c"], airfoil=airfoil, chord_m=chord_m, span_m=span_m)
    coef = np.full((3, which.size), np.nan)
    with single_threaded_blas():
        for k, tail in tails.items():
            table = source(tail)
            rows = np.flatnonzero(which == k)
            alpha = np.radians(x["alpha_deg"][rows])
            _check_inside_table(table, alpha, reynolds[rows])
            coef[:, rows] = table.coefficients(alpha, reynolds[rows])
    keep = np.isfinite(coef[0])
    if skipped:
        warnings.warn(f"{len(skipped)} of {len(shapes)} shapes skipped ({np.count_nonzero(~keep)} samples): their "
                      f"sections overlap, e.g. L1 = {skipped[0][0]:.4g} c, L2 = {skipped[0][1]:.4g} c", stacklevel=2)
    if not np.any(keep):
        raise AeroDataError("every shape of the design has overlapping sections; allowed: bounds with valid shapes")
    out = design.isel(sample=np.flatnonzero(keep))
    for name, values in (("reynolds", reynolds), ("CL", coef[0]), ("CD", coef[1]), ("Cm", coef[2])):
        out[name] = ("sample", values[keep], {"units": UNITS[name]})
    out.attrs.update(source=getattr(source, "name", getattr(source, "__name__", "user source")), airfoil=airfoil,
                     chord_m=float(chord_m), span_m=float(span_m), skipped_shapes=json.dumps(skipped))
    return out


def _check_inside_table(table, alpha_rad: np.ndarray, reynolds: np.ndarray) -> None:
    a0, a1 = table.alpha_rad[0], table.alpha_rad[-1]
    if np.any(alpha_rad < a0 - 1e-12) or np.any(alpha_rad > a1 + 1e-12):
        raise AeroDataError("alpha_deg: samples span "
                            f"{np.degrees(alpha_rad.min()):.4g}..{np.degrees(alpha_rad.max()):.4g} deg "
                            f"but {table.source} covers {np.degrees(a0):.4g}..{np.degrees(a1):.4g} deg; allowed: "
                            "bounds inside it")
    logre = np.log10(reynolds)
    r0, r1 = table.log10_reynolds[0], table.log10_reynolds[-1]
    if table.log10_reynolds.size > 1 and (np.any(logre < r0 - 1e-9) or np.any(logre > r1 + 1e-9)):
        raise AeroDataError(f"reynolds: samples span {reynolds.min():.4g}..{reynolds.max():.4g} "
                            f"but {table.source} covers "
                            f"{10**r0:.4g}..{10**r1:.4g}; allowed: speed and altitude bounds inside it")

"""Viscous section polars of NACA 4-digit sections: shipped tables, on-demand generation, lookup.

``data/sections_naca4.nc`` (from ``scripts/make_section_tables.py``) holds ``cl``, ``cd``, ``cm``
(quarter chord, nose-up positive) over ``(airfoil, reynolds, alpha)``: alpha uniform over the full
circle [-180, 180] deg, Reynolds number uniform in log10, Mach 0, free transition (Ncrit 9).
``data/sections_naca4_turbulent.nc`` is the same with transition forced near the leading edge
(``transition = "turbulent"``: trips at x/c = :data:`TURBULENT_XTR` on both surfaces).
They are NeuralFoil predictions blended by AeroSandbox into its 360-degree post-stall model, for
the shape of :meth:`tailglide.geometry.naca.Naca4.coordinates` (alpha from its chord line).
Other sections are generated on first use when NeuralFoil is installed
(``pip install "tailglide[neuralfoil]"``) and cached in ``~/.cache/tailglide/sections/``
(or ``$TAILGLIDE_CACHE_DIR``).
"""

from __future__ import annotations

import datetime
import functools
import importlib.util
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tailglide.errors import AeroDataError
from tailglide.geometry.naca import Naca4

DATA_FILE = Path(__file__).with_name("data") / "sections_naca4.nc"
#: Boundary-layer transition of the section data: free (e^N, Ncrit 9) or turbulent from near the
#: leading edge.
TRANSITIONS = ("free", "turbulent")
#: Trip location x/c of ``"turbulent"`` on both surfaces. NeuralFoil's own confidence falls to
#: 0.3-0.6 for trips ahead of x/c ~ 0.03 and its NACA 0012 polar at Re 8e5 there departs from
#: XFOIL's (tripped at 0.01 and Ncrit 0.1) by up to 12 % in cl; at 0.05 it stays within 2 % in
#: cl, 8 % in cd and 0.003 in cm of that XFOIL polar over 0-10 deg (tests/test_sections.py).
TURBULENT_XTR = 0.05
DATA_FILES = {"free": DATA_FILE, "turbulent": DATA_FILE.with_name("sections_naca4_turbulent.nc")}
#: Grid of the shipped table and of polars generated on demand.
ALPHA_DEG = np.linspace(-180.0, 180.0, 721)  # 0.5 deg
LOG10_RE = np.linspace(4.5, 6.75, 19)  # 3.2e4 .. 5.6e6, 8 points per decade
MODEL_SIZE = "xxxlarge"  # the largest NeuralFoil network
N_PER_SIDE = 100  # surface points per side handed to AeroSandbox
_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True, eq=False)
class SectionPolar:
    """Section coefficients of one airfoil on a uniform (log10 Re, alpha) grid.

    ``cl``, ``cd``, ``cm`` have shape ``(n_re, n_alpha)``; ``cm`` is about the quarter chord,
    nose-up positive. ``analysis_confidence`` (same shape, 0..1, NeuralFoil's own estimate) is
    ``None`` when unknown. Arrays are stored as read-only float copies.
    """

    airfoil: str
    alpha_rad: np.ndarray
    log10_reynolds: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    source: str
    analysis_confidence: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("alpha_rad", "log10_reynolds", "cl", "cd", "cm", "analysis_confidence"):
            if (value := getattr(self, name)) is not None:
                object.__setattr__(self, name, value := np.array(value, dtype=float))
                value.setflags(write=False)
        for name in ("cl", "cd", "cm", "analysis_confidence"):
            if (value := getattr(self, name)) is not None and value.shape != (self.log10_reynolds.size,
                                                                              self.alpha_rad.size):
                raise ValueError(f"{name}: shape {value.shape}, expected (n_re, n_alpha)")
        for name, grid in (("alpha_rad", self.alpha_rad), ("log10_reynolds", self.log10_reynolds)):
            step = (grid[-1] - grid[0]) / max(grid.size - 1, 1)
            if grid.size > 1 and not (step > 0 and np.allclose(np.diff(grid), step, rtol=1e-6, atol=1e-12)):
                raise ValueError(f"{name}: grid must be uniform and increasing")

    @property
    def periodic(self) -> bool:
        """True when the alpha grid spans exactly one turn (first and last angle coincide)."""
        return bool(np.isclose(self.alpha_rad[-1] - self.alpha_rad[0], _TWO_PI, rtol=0, atol=1e-9))

    def coefficients(self, alpha_rad, reynolds) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(cl, cd, cm)`` at angles ``alpha_rad`` [rad] and Reynolds numbers ``reynolds``.

        Bilinear in (alpha, log10 Re); the inputs broadcast against each other. Grid ends: when
        the table covers the full circle (the shipped ones do) alpha is wrapped into it, so any
        angle is valid; otherwise alpha is clamped to the table's ends. Reynolds numbers below
        or above the grid are clamped to its first or last value (no extrapolation). Non-finite
        inputs give NaN; a Reynolds number <= 0 raises ValueError.
        """
        a = np.asarray(alpha_rad, dtype=float)
        re = np.asarray(reynolds, dtype=float)
        if np.any(re <= 0.0):
            raise ValueError("reynolds: must be > 0")
        a, re = np.broadcast_arrays(a, re)
        rg = self.log10_reynolds
        i, i1, fa, bad_a = self.alpha_cell(a)
        j, fr, bad_r = _cell(np.log10(re), rg[0], rg[-1], rg.size)
        j1 = np.minimum(j + 1, rg.size - 1)
        out = [np.where(bad_a | bad_r, np.nan, bilinear(t, j, j1, fr, i, i1, fa)) for t in (self.cl, self.cd, self.cm)]
        return out[0], out[1], out[2]

    def alpha_cell(self, alpha_rad: np.ndarray):
        """``(i, i1, fraction, non_finite)``: the alpha grid cell of each angle [rad] (wrapped into
        a full-circle grid, else clamped to its ends), as :meth:`coefficients` interpolates."""
        ag = self.alpha_rad
        if self.periodic:
            alpha_rad = ag[0] + np.mod(alpha_rad - ag[0], _TWO_PI)
        i, fa, bad = _cell(alpha_rad, ag[0], ag[-1], ag.size)
        return i, np.minimum(i + 1, ag.size - 1), fa, bad

    def _stall(self, reynolds) -> tuple[float, float]:
        if np.ndim(reynolds) != 0:
            raise ValueError("reynolds: a single value is expected")
        alpha = np.deg2rad(np.arange(0.0, 30.0 + 1e-9, 0.05))
        cl, _, _ = self.coefficients(alpha, float(reynolds))
        peak = np.maximum.accumulate(cl)
        dropped = np.flatnonzero((cl < peak - 0.02) & (peak > 0.3))
        k = int(np.argmax(cl[: dropped[0] if dropped.size else cl.size]))
        return float(alpha[k]), float(cl[k])

    def cl_max(self, reynolds) -> float:
        """Maximum lift coefficient of the positive attached-flow branch at one Reynolds number.

        The branch runs from alpha = 0 to where cl first falls more than 0.02 below its running
        maximum once that exceeds 0.3 (0.05 deg steps, at most 30 deg). This excludes the second,
        flat-plate lift peak near 45 deg, which at low Reynolds numbers can exceed the first.
        Below Re ~ 1e5 (laminar-separation dead bands) and for thin sections whose lift only
        levels off, the summary is rough and may sit at the 30 deg end.
        """
        return self._stall(reynolds)[1]

    def alpha_stall_rad(self, reynolds) -> float:
        """Angle of attack [rad] at which :meth:`cl_max` is reached."""
        return self._stall(reynolds)[0]


def bilinear(table, j, j1, fr, i, i1, fa):
    """``table`` (n_re, n_alpha) between rows ``j``, ``j1`` (fraction ``fr``) and columns ``i``,
    ``i1`` (fraction ``fa``): the interpolation of :meth:`SectionPolar.coefficients`."""
    return (1 - fr) * ((1 - fa) * table[j, i] + fa * table[j, i1]) + fr * ((1 - fa) * table[j1, i] + fa * table[j1, i1])


def _cell(value, start, stop, n):
    """Lower node index, fraction in the cell and non-finite mask on a uniform grid (clamped)."""
    bad = ~np.isfinite(value)
    if n == 1:
        return np.zeros(value.shape, int), np.zeros(value.shape), bad
    s = np.clip((np.where(bad, start, value) - start) / ((stop - start) / (n - 1)), 0.0, n - 1)
    r = np.rint(s)
    s = np.where(np.abs(s - r) < 1e-9, r, s)  # land exactly on nodes
    i = np.minimum(s.astype(int), n - 2)
    return i, s - i, bad


def _code(airfoil: str) -> str:
    return Naca4.from_code(airfoil).code  # ValueError for an invalid designation


def _open(path):
    from tailglide.io import read_netcdf

    return read_netcdf(path, error=AeroDataError, allowed="a section-polar file written by tailglide.aero.sections "
                       "(delete a damaged cache file to have it regenerated)")


@functools.lru_cache(maxsize=2)
def _shipped(transition: str = "free"):
    return _open(DATA_FILES[_transition(transition)])


def _transition(transition: str) -> str:
    if transition not in TRANSITIONS:
        raise ValueError(f"transition = {transition!r}: allowed: {', '.join(TRANSITIONS)}")
    return transition


def available_airfoils() -> tuple[str, ...]:
    """Four-digit codes of the sections shipped with the package (``"0006"``, ..., ``"4415"``),
    in both transition settings."""
    return tuple(str(c) for c in _shipped()["airfoil"].values)


def _polar_from_dataset(ds, code: str) -> SectionPolar:
    sel = ds.sel(airfoil=code)
    log_re = np.log10(sel["reynolds"].values.astype(float))
    alpha = np.deg2rad(sel["alpha"].values.astype(float))
    c = {k: sel[k].transpose("reynolds", "alpha").values for k in sel.data_vars}
    return SectionPolar(code, np.linspace(alpha[0], alpha[-1], alpha.size),  # exactly uniform
                        np.linspace(log_re[0], log_re[-1], log_re.size), c["cl"], c["cd"], c["cm"],
                        f"NACA {code}: {ds.attrs.get('source', 'unknown')}", c.get("analysis_confidence"))


def cache_dir() -> Path:
    """Polars generated on demand: ``$TAILGLIDE_CACHE_DIR`` or ``~/.cache/tailglide/sections``."""
    env = os.environ.get("TAILGLIDE_CACHE_DIR")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "tailglide" / "sections"


def _neuralfoil_available() -> bool:
    return all(importlib.util.find_spec(m) is not None for m in ("neuralfoil", "aerosandbox"))


@functools.lru_cache(maxsize=64)
def _section_polar(code: str, transition: str) -> SectionPolar:
    if code in _shipped(transition)["airfoil"].values:
        return _polar_from_dataset(_shipped(transition), code)
    suffix = "" if transition == "free" else f"_{transition}"
    path = cache_dir() / f"naca{code}_{MODEL_SIZE}{suffix}.nc"
    if not path.is_file():
        if not _neuralfoil_available():
            raise AeroDataError(
                f"airfoil = 'NACA {code}': no section polar is shipped for it; shipped: "
                f"{', '.join(available_airfoils())}. Installing NeuralFoil with "
                f'pip install "tailglide[neuralfoil]" enables any NACA 4-digit section.'
            )
        generated = generate_polars([code], transition=transition)
        try:  # atomic: a concurrent run never reads a partial file
            write_polars(generated, path)
        except OSError as exc:  # the cache is an optimisation: a full or read-only disk keeps it in memory
            import warnings

            warnings.warn(f"section polar cache: cannot write {str(path)!r} ({exc.strerror or exc}); NACA {code} "
                          "is generated again by the next run (set TAILGLIDE_CACHE_DIR to a writable directory)",
                          UserWarning, stacklevel=2)
            stored = generated.map(lambda v: v.astype("float32"))  # the values a stored file would give
            return _polar_from_dataset(stored, code)
    return _polar_from_dataset(_open(path), code)  # as stored (float32), first use or later


def section_polar(airfoil: str, transition: str = "free") -> SectionPolar:
    """Polar of NACA 4-digit section ``airfoil`` (``"0012"``, ``"NACA2412"``, ...), cached;
    ``transition`` is ``"free"`` or ``"turbulent"`` (:data:`TRANSITIONS`).

    Raises ValueError for an invalid designation, and AeroDataError if the section is neither
    shipped nor cached on disk and NeuralFoil is not installed.
    """
    return _section_polar(_code(airfoil), _transition(transition))


section_polar.cache_clear = _section_polar.cache_clear  # type: ignore[attr-defined]


def generate_polars(codes, alpha_deg=ALPHA_DEG, log10_re=LOG10_RE, model_size=MODEL_SIZE, transition="free"):
    """NeuralFoil polars of NACA 4-digit sections as an :class:`xarray.Dataset` laid out like
    the shipped file. Needs ``neuralfoil`` and ``aerosandbox``.

    Runs ``asb.Airfoil(coordinates=Naca4.coordinates()).get_aero_from_neuralfoil(...,
    mach=0, n_crit=9, xtr_upper=xtr, xtr_lower=xtr, include_360_deg_effects=True)``: the project's
    closed-trailing-edge shape (AeroSandbox fits it with 8 CST weights per side); xtr = 1 (free
    transition) or :data:`TURBULENT_XTR` (``transition = "turbulent"``).
    """
    import aerosandbox as asb
    import neuralfoil
    import xarray as xr

    codes = [_code(c) for c in codes]
    xtr = 1.0 if _transition(transition) == "free" else TURBULENT_XTR
    alpha_deg = np.asarray(alpha_deg, dtype=float)
    reynolds = 10.0 ** np.asarray(log10_re, dtype=float)
    a, r = np.meshgrid(alpha_deg, reynolds)  # (n_re, n_alpha)
    keys = ("CL", "CD", "CM", "analysis_confidence")
    out = {k: np.empty((len(codes), reynolds.size, alpha_deg.size)) for k in keys}
    for n, code in enumerate(codes):
        af = asb.Airfoil(name=f"NACA{code}", coordinates=Naca4.from_code(code).coordinates(N_PER_SIDE))
        res = af.get_aero_from_neuralfoil(alpha=a.ravel(), Re=r.ravel(), mach=0.0, n_crit=9.0,
                                          xtr_upper=xtr, xtr_lower=xtr, model_size=model_size,
                                          include_360_deg_effects=True)
        for k in keys:
            out[k][n] = np.asarray(res[k], dtype=float).reshape(a.shape)
    source = (f"NeuralFoil {neuralfoil.__version__} (model {model_size}) via AeroSandbox "
              f"{asb.__version__} Airfoil.get_aero_from_neuralfoil(include_360_deg_effects=True)")
    dims, one = ("airfoil", "reynolds", "alpha"), {"units": "1"}
    names = {"cl": "section lift coefficient", "cd": "section drag coefficient",
             "cm": "section pitching-moment coefficient about the quarter chord, nose-up positive",
             "analysis_confidence": "NeuralFoil analysis confidence, 0..1"}
    variables = {v: (dims, out[k], {"long_name": names[v], **one}) for v, k in zip(names, keys)}
    coords = {
        "airfoil": ("airfoil", np.array(codes, dtype=str), {"long_name": "NACA 4-digit designation"}),
        "reynolds": ("reynolds", reynolds, {"long_name": "chord Reynolds number, grid uniform in log10", **one}),
        "alpha": ("alpha", alpha_deg, {"long_name": "angle of attack from the chord line", "units": "degree"}),
    }
    attrs = {
        "title": "Viscous section polars of NACA 4-digit sections", "source": source,
        "neuralfoil_version": neuralfoil.__version__, "aerosandbox_version": asb.__version__,
        "model_size": model_size, "mach": 0.0, "n_crit": 9.0, "xtr_upper": xtr, "xtr_lower": xtr,
        "transition": transition,
        "moment_reference": "quarter chord (x/c = 0.25 on the chord line), nose-up positive",
        "geometry": f"tailglide Naca4.coordinates(n_per_side={N_PER_SIDE}), closed trailing edge, "
                    "CST-fitted by AeroSandbox",
        "post_stall": "AeroSandbox blend (about +-20 deg) to the 360-degree model of Truong (2020) with NACA 0012 "
                      "constants; when separated the centre of pressure moves to mid-chord",
        "note": "AeroSandbox divides cl and cm by a smoothed Prandtl-Glauert factor that is 1.0045 at Mach 0",
        "date": datetime.date.today().isoformat(),
    }
    return xr.Dataset(variables, coords=coords, attrs=attrs)


def write_polars(ds, path) -> None:
    """Write a polar dataset as compressed NetCDF-4 (float32 coefficients) with h5netcdf, atomically."""
    from tailglide.io import save_netcdf

    enc = {v: {"dtype": "float32", "zlib": True, "complevel": 9, "shuffle": True} for v in ds.data_vars}
    save_netcdf(ds, path, encoding=enc)

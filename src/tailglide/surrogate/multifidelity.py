"""Multi-fidelity surrogate of the tail's coefficients: many built-in-model samples (low fidelity)
and few CFD samples (high fidelity) combined by SMT's multi-fidelity co-Kriging ``MFK``.

Model. SMT's ``MFK`` is the recursive autoregressive co-Kriging of Le Gratiet & Garnier (2014,
after Kennedy & O'Hagan 2000): the high-fidelity response is y_H(x) = rho y_L(x) + delta(x), with
y_L a Gaussian process fitted to the low-fidelity samples, rho a constant (``rho_regr``) and delta
a Gaussian process with its own trend, fitted to the high-fidelity samples. One model per output
CL, CD, Cm, over the features of :class:`tailglide.surrogate.kriging.KrigingSurrogate`: (L1/c, L2/c,
alpha, log10 Re), scaled to the unit cube by the bounds (a fixed variable dropped).

Nested designs. The classical recursive formulation assumes the high-fidelity inputs are a subset
of the low-fidelity ones. SMT 2.15's ``MFK`` does not require it: it fits delta on the
low-fidelity process's *prediction* at the high-fidelity inputs (``_predict_intermediate_values``
in ``smt/applications/mfk.py``). The low-fidelity model is cheap, so :func:`low_fidelity_samples`
evaluates it at the CFD points too and adds them: the prediction is then the (near) exact
low-fidelity value there, as the formulation assumes.

Low fidelity: the built-in model of the high-fidelity samples' dimension
(:func:`tailglide.surrogate.doe.builtin_source`): ``span_model = "2d"`` (per unit span) for 2-D
CFD, ``"3d"`` (the finite duct with side plates, whole tail on S = b c) for 3-D CFD; the two are
different quantities, and a pairing of a 2-D with a 3-D set is refused. High fidelity: the samples
of a CFD campaign (:mod:`tailglide.cfd.campaign`, 2-D or ``--dimension 3``), of ``tailglide cfd
run`` polars or of shipped polar tables (:func:`tailglide.cfd.campaign_data.polar_samples`).

:func:`error_table` compares, by leave-one-shape-out over the CFD samples (each shape predicted by
models that have not seen it), (a) the built-in model alone, (b) Kriging on the CFD samples
alone, (c) MFK; hyper-parameters are those of the full fits (slightly optimistic for (b) and (c)
alike); ``holdout = "point"`` leaves out one CFD sample at a time instead (held-out angles, for a
set of few shapes such as the shipped 3-D polars). Files: NetCDF-4 with both sample sets, the
hyper-parameters and options (no pickle); :meth:`MultiFidelitySurrogate.load` refits SMT with the
hyper-parameters fixed.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass

import numpy as np

from tailglide.aero.table import AeroTable
from tailglide.aero.threads import single_threaded_blas
from tailglide.errors import AeroDataError
from tailglide.surrogate.doe import VARIABLES, DesignBounds, builtin_source, evaluate, latin_hypercube, reynolds_number
from tailglide.surrogate.stored import damaged_message, stored_options, stored_samples, stored_theta

OUTPUTS = ("CL", "CD", "Cm")
FEATURES = ("l1_c", "l2_c", "alpha_deg", "log10_reynolds")
FILE_FORMAT, FILE_VERSION = "tailglide-multifidelity-surrogate", 1
_SAMPLE_VARS = (*VARIABLES, "reynolds", *OUTPUTS)


def low_fidelity_samples(high, *, n_shapes: int = 40, flow_points: int = 8, seed: int = 0, span_model: str = "2d",
                         transition: str = "free", coupling: str = "none", section_data: str = "neuralfoil"):
    """Built-in-model samples over the bounds of ``high`` (a Latin hypercube of ``n_shapes`` x
    ``flow_points``) plus the built-in model at every point of ``high`` (nested designs);
    ``span_model`` "2d" or "3d" (:func:`check_dimensions`); ``transition``, ``coupling`` and
    ``section_data`` as in :func:`tailglide.aero.builtin.builtin_aero` (kept in the attributes)."""
    import xarray as xr

    check_dimensions(high, span_model)
    bounds = DesignBounds.from_json(high.attrs["bounds"])
    source = builtin_source(span_model, transition=transition, coupling=coupling, section_data=section_data)
    kw = dict(airfoil=str(high.attrs["airfoil"]), chord_m=float(high.attrs["chord_m"]),
              span_m=float(high.attrs["span_m"]))
    lhs = evaluate(latin_hypercube(bounds, n_shapes, flow_points=flow_points, seed=seed), source, **kw)
    at_high = evaluate(high[list(VARIABLES)].assign_attrs(high.attrs), source, **kw)
    out = xr.concat([lhs, at_high], dim="sample", combine_attrs="override")
    out.attrs.update(bounds=bounds.to_json(), **source.options,
                     design=f"{lhs.attrs['design']} + the {at_high.sizes['sample']} CFD points")
    return out


def span_model_of(low) -> str:
    """The built-in span mode of low-fidelity samples (files before it was stored: from the source name)."""
    mode = low.attrs.get("span_model")
    if mode is None:
        mode = "3d" if "(3d" in str(low.attrs.get("source", "")) else "2d"
    return str(mode)


def check_dimensions(high, span_model: str) -> None:
    """Refuse CFD samples whose dimension (attribute ``dimension``, 2 when absent) is not that of the
    built-in ``span_model``: 2-D CFD is per unit span, like ``"2d"``; 3-D CFD the whole tail, like ``"3d"``."""
    dimension = int(high.attrs.get("dimension", 2))
    wanted = {"2d": 2, "3d": 3}.get(str(span_model))
    if wanted is None:
        raise AeroDataError(f"span_model = {span_model!r}: allowed for the multi-fidelity surrogate: 2d, 3d")
    if dimension != wanted:
        raise AeroDataError(f"high-fidelity samples: {dimension}-D CFD with the built-in {span_model} model as low "
                            f"fidelity; allowed: span_model {'3d' if dimension == 3 else '2d'} for {dimension}-D CFD "
                            "samples (2-D: per unit span; 3-D: the whole tail on S = b c)")


def _check_distinct(x: np.ndarray, y: np.ndarray) -> None:
    """Two CFD samples at one input point with different coefficients (e.g. two mesh levels of a shape)
    make the Kriging interpolation ill-posed: refused."""
    _, first, inverse = np.unique(np.round(x, 9), axis=0, return_index=True, return_inverse=True)
    for j, k in enumerate(np.ravel(inverse)):
        i = first[k]
        if i != j and not np.allclose(y[i], y[j], rtol=1e-9, atol=1e-12):
            raise AeroDataError(f"high-fidelity samples {i} and {j} are at the same point with different "
                                f"coefficients (CL {y[i, 0]:.4g} and {y[j, 0]:.4g}); allowed: one sample per point "
                                "(e.g. one mesh level per shape)")


class _Features:
    """(L1/c, L2/c, alpha, log10 Re) scaled to the unit cube by the bounds; fixed ones dropped."""

    def __init__(self, bounds: DesignBounds, chord_m: float):
        self.bounds, self.chord_m = bounds, chord_m
        self.reynolds_range = bounds.reynolds_range(chord_m)
        limits = np.array([*bounds.as_array()[:3], np.log10(self.reynolds_range)])
        self.active = np.flatnonzero(limits[:, 1] > limits[:, 0])
        if self.active.size == 0:
            raise AeroDataError("bounds: every input is fixed; allowed: at least one range with lo < hi")
        self.lo, self.span = limits[self.active, 0], np.diff(limits[self.active], axis=1)[:, 0]
        self.names = tuple(FEATURES[i] for i in self.active)

    def __call__(self, l1_c, l2_c, alpha_deg, reynolds) -> np.ndarray:
        cols = [np.ravel(l1_c), np.ravel(l2_c), np.ravel(alpha_deg), np.log10(np.ravel(reynolds))]
        return (np.column_stack([cols[i] for i in self.active]) - self.lo) / self.span

    def of(self, samples) -> np.ndarray:
        return self(*(samples[n].values for n in ("l1_c", "l2_c", "alpha_deg", "reynolds")))


@dataclass(frozen=True)
class ErrorTable:
    """Leave-one-shape-out (or -point-out) errors over the CFD samples: ``rows[method][output] = (rmse, max)``."""

    rows: dict
    cfd_range: dict
    n_high: int
    n_shapes: int
    holdout: str = "shape"

    def lines(self) -> list[str]:
        head = (f"leave-one-{self.holdout}-out over {self.n_high} CFD samples ({self.n_shapes} shapes); "
                "error = prediction - CFD; "
                "% of the CFD range")
        out = [head, "| method | output | RMSE | max error | RMSE [% range] | max [% range] |",
               "|---|---|---|---|---|---|"]
        for method, per in self.rows.items():
            for k in OUTPUTS:
                r, m = per[k]
                rng = self.cfd_range[k]
                out.append(f"| {method} | {k} | {r:.4g} | {m:.4g} | {100 * r / rng:.2f} | {100 * m / rng:.2f} |")
        return out

    def __str__(self) -> str:
        return "\n".join(self.lines())

    def to_json(self) -> str:
        return json.dumps(self.__dict__)


class MultiFidelitySurrogate:
    """CL, CD, Cm from low- and high-fidelity samples; build with :meth:`fit` or :meth:`load`."""

    def __init__(self, low, high, options: dict, theta=None, errors: ErrorTable | None = None,
                 train_time_s: float = 0.0):
        """Fit (``theta`` None) or refit with fixed hyper-parameters ``theta[output][level]``; use :meth:`fit`."""
        for name, ds in (("low", low), ("high", high)):
            missing = ([k for k in _SAMPLE_VARS if k not in ds]
                       + [k for k in ("bounds", "chord_m", "airfoil") if k not in ds.attrs])
            if missing:
                raise AeroDataError(f"{name}-fidelity samples: missing {', '.join(missing)}; allowed: samples of "
                                    "tailglide.surrogate.doe.evaluate or of a CFD campaign")
        self.low, self.high, self.options = low, high, dict(options)
        self.errors, self.train_time_s = errors, float(train_time_s)
        self.bounds = DesignBounds.from_json(low.attrs["bounds"])
        self.chord_m, self.span_m = float(low.attrs["chord_m"]), float(low.attrs.get("span_m", 0.2))
        self.airfoil = str(low.attrs["airfoil"])
        if str(high.attrs["airfoil"]) != self.airfoil or float(high.attrs["chord_m"]) != self.chord_m:
            raise AeroDataError(f"high-fidelity samples: NACA {high.attrs['airfoil']}, "
                                f"chord {high.attrs['chord_m']} m; "
                                f"allowed: those of the low-fidelity samples (NACA {self.airfoil}, {self.chord_m} m)")
        self.span_model = span_model_of(low)
        check_dimensions(high, self.span_model)
        self.bounds.check(**{n: high[n].values for n in ("l1_c", "l2_c", "alpha_deg", "speed_m_s", "altitude_m")})
        self.features = _Features(self.bounds, self.chord_m)
        self._xl, self._xh = self.features.of(low), self.features.of(high)
        self._yl = np.column_stack([low[k].values for k in OUTPUTS])
        self._yh = np.column_stack([high[k].values for k in OUTPUTS])
        _check_distinct(self._xh, self._yh)
        with single_threaded_blas():
            self._models = [fit_mfk(self._xl, self._yl[:, k], self._xh, self._yh[:, k], self.options,
                                     None if theta is None else theta[k]) for k in range(3)]
        self.theta = [[np.asarray(t, dtype=float) for t in m.optimal_theta] for m in self._models]

    @classmethod
    def fit(cls, low, high, *, corr: str = "squar_exp", poly: str = "constant", rho_regr: str = "constant",
            nugget: float = 1e-6, n_start: int = 5, seed: int = 0, errors: bool = True,
            holdout: str = "shape", theta_min: float = 1e-6) -> "MultiFidelitySurrogate":
        """Fit one MFK per output to ``low`` (built-in) and ``high`` (CFD) samples; ``errors``
        computes :func:`error_table` with ``holdout`` "shape" or "point" (stored in :attr:`errors`).

        Defaults: squared-exponential kernel, constant trends (of the low level and of the
        discrepancy) and constant rho. With a linear trend the discrepancy's correlation lengths
        run to the upper bound (a trend-only fit) and the CFD points are missed by up to 6 % of
        the range (Cm; measured with the built-in 3-D model as high fidelity), with the constant
        trend by < 0.05 %, at the same cross-validated errors. ``theta_min`` is the lower bound of
        the hyper-parameters (the discrepancy's inverse squared correlation lengths on the unit
        cube): with the 8 shipped 3-D RANS samples the default 1e-6 lets them run to the bound (a
        trend-only discrepancy, the samples missed by 3.4 % of the CD range), 1e-4 reproduces them
        (< 0.01 %)."""
        if corr not in ("squar_exp", "matern52", "matern32", "abs_exp") or poly not in ("constant", "linear") \
                or rho_regr not in ("constant", "linear"):
            raise ValueError(f"corr = {corr!r}, poly = {poly!r}, rho_regr = {rho_regr!r}: allowed: corr squar_exp, "
                             "matern52, matern32 or abs_exp; poly and rho_regr 'constant' or 'linear'")
        if int(n_start) < 1 or not (0 <= nugget < 1):
            raise ValueError(f"n_start = {n_start!r}, nugget = {nugget!r}: allowed: n_start >= 1, 0 <= nugget < 1")
        if not (1e-9 <= theta_min <= 1.0):
            raise ValueError(f"theta_min = {theta_min!r}: allowed: 1e-9 to 1")
        options = dict(corr=corr, poly=poly, rho_regr=rho_regr, nugget=float(nugget), n_start=int(n_start),
                       seed=int(seed), theta_min=float(theta_min))
        t0 = time.perf_counter()
        model = cls(low, high, options)
        model.train_time_s = time.perf_counter() - t0
        if errors:
            model.errors = error_table(model, holdout)
        return model

    # -- prediction ----------------------------------------------------------------------------
    def predict(self, l1_c, l2_c, alpha_deg, speed_m_s, altitude_m) -> dict:
        """``{"CL", "CD", "Cm"}`` at the broadcast inputs (on S = b c and c, like the CFD: per unit
        span for 2-D samples, the whole tail for 3-D ones); outside the bounds: :class:`AeroDataError`."""
        arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (l1_c, l2_c, alpha_deg, speed_m_s,
                                                                            altitude_m)))
        self.bounds.check(**dict(zip(VARIABLES, arrays)))
        re = reynolds_number(arrays[3], arrays[4], self.chord_m)
        return self._predict(self.features(arrays[0], arrays[1], arrays[2], re), arrays[0].shape)

    def predict_reynolds(self, l1_c, l2_c, alpha_deg, reynolds) -> dict:
        """As :meth:`predict`, with the chord Reynolds number in place of (V, H)."""
        arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (l1_c, l2_c, alpha_deg, reynolds)))
        self.bounds.check(l1_c=arrays[0], l2_c=arrays[1], alpha_deg=arrays[2])
        lo, hi = self.features.reynolds_range
        if np.any(arrays[3] < lo * (1 - 1e-9)) or np.any(arrays[3] > hi * (1 + 1e-9)):
            raise AeroDataError(f"reynolds: {arrays[3].min():.6g}..{arrays[3].max():.6g}; allowed: inside the "
                                f"surrogate's range [{lo:.6g}, {hi:.6g}] (no extrapolation)")
        return self._predict(self.features(*arrays), arrays[0].shape)

    def _predict(self, x: np.ndarray, shape) -> dict:
        with single_threaded_blas():
            return {k: m.predict_values(x).reshape(shape) for k, m in zip(OUTPUTS, self._models)}

    def table(self, l1_c: float, l2_c: float, *, alpha_step_deg: float = 0.5, n_reynolds: int = 5) -> AeroTable:
        """The :class:`AeroTable` of one shape over the bounds' angles and Reynolds numbers. 2-D
        samples: per unit span, read on S = b c (the tail of span b in 2-D flow;
        :func:`tailglide.aero.span.finite_span_table` makes it a finite-span table); 3-D samples:
        the whole tail on S = b c, flyable as it is."""
        lo, hi = self.bounds.alpha_deg
        alpha = np.linspace(lo, hi, max(2, round((hi - lo) / alpha_step_deg) + 1))
        re_lo, re_hi = self.features.reynolds_range
        reynolds = (np.array([re_lo]) if re_hi <= re_lo * (1 + 1e-9)  # one flow condition (e.g. shipped polars)
                    else np.unique(np.geomspace(re_lo, re_hi, n_reynolds)))
        out = self.predict_reynolds(float(l1_c), float(l2_c), alpha[None, :], reynolds[:, None])
        return AeroTable(np.radians(alpha), np.log10(reynolds), out["CL"], out["CD"], out["Cm"], 0.0,
                         self.span_m * self.chord_m, self.chord_m, moment_reference_m=np.zeros(2),
                         source=f"multi-fidelity surrogate (MFK: built-in {self.span_model} + "
                                f"{self.high.attrs.get('source', 'CFD')}), "
                                f"NACA {self.airfoil}, L1 = {float(l1_c):.4g} c, L2 = {float(l2_c):.4g} c")

    # -- files ---------------------------------------------------------------------------------
    def save(self, path) -> None:
        """Both sample sets, the hyper-parameters and options as NetCDF-4 (no pickle), atomically."""
        import xarray as xr

        from tailglide.io import save_netcdf

        data = {}
        for prefix, ds in (("lf", self.low), ("hf", self.high)):
            for k in _SAMPLE_VARS:
                data[f"{prefix}_{k}"] = (f"{prefix}_sample", ds[k].values, dict(ds[k].attrs))
        theta = np.array([[np.asarray(t, dtype=float) for t in per] for per in self.theta])  # (output, level, n)
        data["theta"] = (("output", "level", "theta_index"), theta, {"long_name": "fitted MFK hyper-parameters"})
        attrs = {"surrogate_format": FILE_FORMAT, "surrogate_format_version": FILE_VERSION,
                 "options": json.dumps(self.options), "lf_attrs": json.dumps(_plain(self.low.attrs)),
                 "hf_attrs": json.dumps(_plain(self.high.attrs)), "train_time_s": self.train_time_s,
                 "errors": self.errors.to_json() if self.errors else "", "smt_version": _smt_version()}
        save_netcdf(xr.Dataset(data, coords={"output": list(OUTPUTS)}, attrs=attrs), path)

    @classmethod
    def load(cls, path) -> "MultiFidelitySurrogate":
        """Read a file of :meth:`save`; SMT is refitted with the stored hyper-parameters fixed.

        Raises :class:`AeroDataError` (one line naming the file) for a missing, damaged or foreign file.
        """
        import xarray as xr

        from tailglide.io import load_netcdf

        allowed = f"a {FILE_FORMAT} file written by MultiFidelitySurrogate.save ('tailglide cfd mfk')"
        ds = load_netcdf(path, error=AeroDataError, allowed=allowed)
        if ds.attrs.get("surrogate_format") != FILE_FORMAT:
            shown = str(ds.attrs.get("surrogate_format"))[:40]
            raise AeroDataError(f"{path}: not a multi-fidelity surrogate file (format {shown!r}); "
                                f"allowed: files written by MultiFidelitySurrogate.save")
        try:
            sets = []
            for prefix in ("lf", "hf"):
                vars_ = {k: ("sample", ds[f"{prefix}_{k}"].values, dict(ds[f"{prefix}_{k}"].attrs))
                         for k in _SAMPLE_VARS}
                attrs = json.loads(ds.attrs[f"{prefix}_attrs"])
                if not isinstance(attrs, dict):
                    raise TypeError(f"{prefix}_attrs is not a JSON object")
                sets.append(stored_samples(xr.Dataset(vars_, attrs=attrs), _SAMPLE_VARS))
            errors = ErrorTable(**json.loads(ds.attrs["errors"])) if ds.attrs.get("errors") else None
            stored = stored_theta(ds["theta"].values, (len(OUTPUTS), 2, None))
            theta = [[row for row in stored[k]] for k in range(len(OUTPUTS))]
            options = stored_options(ds.attrs["options"], ("corr", "poly", "rho_regr", "nugget", "n_start", "seed"))
            return cls(sets[0], sets[1], options, theta, errors, float(ds.attrs["train_time_s"]))
        except AeroDataError as exc:
            raise AeroDataError(f"{path}: {exc}") from None
        except Exception as exc:  # a damaged or hand-edited file: json, key, type, shape and SMT errors
            raise AeroDataError(damaged_message(path, exc, allowed)) from None


def error_table(model: MultiFidelitySurrogate, holdout: str = "shape") -> ErrorTable:
    """Leave-one-shape-out (``holdout = "shape"``) or leave-one-point-out (``"point"``) over the CFD
    samples for (a) the built-in model alone (its value at the CFD point: the nested low-fidelity
    samples), (b) Kriging on the CFD samples alone (SMT KRG, same features, kernel and trend,
    nugget), (c) MFK. Hyper-parameters of the full fits."""
    from tailglide.surrogate.kriging import _train

    if holdout not in ("shape", "point"):
        raise ValueError(f"holdout = {holdout!r}: allowed: shape, point")
    xh, yh, xl, yl = model._xh, model._yh, model._xl, model._yl
    shapes = np.unique(np.column_stack([model.high["l1_c"].values, model.high["l2_c"].values]), axis=0,
                       return_inverse=True)[1].ravel()
    groups = shapes if holdout == "shape" else np.arange(yh.shape[0])
    # (a): the low-fidelity sample at each CFD point (they are in the low set: nested)
    builtin = np.full_like(yh, np.nan)
    for j, row in enumerate(xh):
        hit = np.flatnonzero(np.all(np.isclose(xl, row, rtol=0, atol=1e-12), axis=1))
        if hit.size:
            builtin[j] = yl[hit[0]]
    o = model.options
    krg_opts = dict(method="KRG", corr=o["corr"], poly=o["poly"], nugget=o["nugget"], n_start=o["n_start"],
                    seed=o["seed"])
    kriging, mfk = np.empty_like(yh), np.empty_like(yh)
    with single_threaded_blas():
        krg_theta = [_train(xh, yh[:, k], krg_opts, None).optimal_theta for k in range(3)]
        for s in range(groups.max() + 1):
            test, train = groups == s, groups != s
            for k in range(3):
                kriging[test, k] = _train(xh[train], yh[train, k], krg_opts,
                                          krg_theta[k]).predict_values(xh[test]).ravel()
                m = fit_mfk(xl, yl[:, k], xh[train], yh[train, k], o, model.theta[k])
                mfk[test, k] = m.predict_values(xh[test]).ravel()
    rows = {}
    methods = [("Kriging on the CFD samples", kriging), ("multi-fidelity (MFK)", mfk)]
    if np.isfinite(builtin).all():  # the built-in row only where every CFD point has its low-fidelity twin
        methods.insert(0, (f"built-in {model.span_model[0]}-D model alone", builtin))
    for name, pred in methods:
        err = pred - yh
        rows[name] = {k: (float(np.sqrt(np.nanmean(err[:, i] ** 2))), float(np.nanmax(np.abs(err[:, i]))))
                      for i, k in enumerate(OUTPUTS)}
    return ErrorTable(rows, {k: float(np.ptp(yh[:, i])) for i, k in enumerate(OUTPUTS)}, int(yh.shape[0]),
                      int(shapes.max() + 1), holdout)


def _mfk_class():
    from smt.applications import MFK

    class FixedThetaMFK(MFK):
        """MFK whose hyper-parameters can be fixed per level (SMT's ``theta0`` option takes one
        row for every level; with ``hyper_opt = "NoOp"`` the rows set here are used as they are)."""

        fixed_theta = None

        def _check_param(self):
            super()._check_param()
            if self.fixed_theta is not None:
                self._theta0 = np.array(self.fixed_theta, dtype=float)

    return FixedThetaMFK


def fit_mfk(xl, yl, xh, yh, options: dict, theta=None):
    """One SMT MFK on low-fidelity ``(xl, yl)`` (level 0) and high-fidelity ``(xh, yh)`` (level 1),
    inputs scaled to the unit cube; ``options`` as :meth:`MultiFidelitySurrogate.fit` stores them;
    ``theta`` (levels x features) fixes the hyper-parameters."""
    n_min = ({"constant": 1, "linear": xh.shape[1] + 1}[options["poly"]]
             + {"constant": 1, "linear": xh.shape[1] + 1}[options["rho_regr"]])
    if xh.shape[0] <= n_min:
        raise AeroDataError(f"high-fidelity samples: {xh.shape[0]}; allowed: more than {n_min} (trend and rho "
                            f"parameters of poly = {options['poly']!r}, rho_regr = {options['rho_regr']!r})")
    theta_min = float(options.get("theta_min", 1e-6))
    kw = dict(theta0=[max(1e-2, theta_min)], theta_bounds=[theta_min, 100.0], corr=options["corr"],
              poly=options["poly"], rho_regr=options["rho_regr"], nugget=options["nugget"], print_global=False,
              hyper_opt="Cobyla", n_start=options["n_start"], seed=options["seed"])
    if theta is not None:
        theta = np.array([np.asarray(t, dtype=float) for t in theta])
        kw.update(hyper_opt="NoOp", n_start=1, theta_bounds=[min(1e-6, 0.5 * theta.min()),
                                                             max(100.0, 2.0 * theta.max())])
    model = _mfk_class()(**kw)
    model.fixed_theta = theta
    model.set_training_values(xl, yl, name=0)
    model.set_training_values(xh, yh)
    model.train()
    return model


def _plain(attrs: dict) -> dict:
    return {k: (v.item() if isinstance(v, np.generic) else v) for k, v in attrs.items()}


def _smt_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("smt")
    except PackageNotFoundError:  # pragma: no cover
        return "unknown"

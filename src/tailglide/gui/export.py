"""Writing a run's results in the command line's formats (:mod:`tailglide.io`, :mod:`tailglide.studies.sweep`)."""

from __future__ import annotations

from pathlib import Path

from tailglide.gui.runs import RunResult


def export_results(result: RunResult, path: str | Path) -> list[Path]:
    """A flight or a campaign to ``path`` (``.nc``: NetCDF-4, ``.csv``: one column per variable
    over time, or per flight for a campaign); a sweep to the directory ``path``, one folder per
    study with ``sweep.nc``, ``summary.csv`` and ``figure.png`` as ``tailglide sweep`` writes."""
    path = Path(path)
    if result.kind == "optimize":
        return _export_optimization(result, path)
    if result.kind == "parameter":
        ds = parameter_dataset(result)
        return _save(ds.drop_vars("refused") if path.suffix.lower() == ".csv" else ds, path, "value")  # CSV: numbers
    if result.kind == "sweep":
        from tailglide.studies.sweep import write_study

        return [p for name, ds in result.studies.items() for p in write_study(ds, path / name)]
    ds, dim = (result.flight, "time") if result.kind == "flight" else (result.campaign, "sample")
    return _save(ds, path, dim)


def _save(ds, path: Path, dim: str) -> list[Path]:
    from tailglide.io import save_csv, save_netcdf

    suffix = path.suffix.lower()
    if suffix == ".csv":
        return [save_csv(ds, path, dim=dim)]
    if suffix in (".nc", ".nc4", ""):
        return [save_netcdf(ds, path if suffix else path.with_suffix(".nc"))]
    raise ValueError(f"{path}: unknown result format {suffix!r}; allowed: .nc (NetCDF-4) or .csv")


def parameter_dataset(result: RunResult):
    """A parameter sweep as a Dataset over ``value``: range and height at T_b, constraints met (NaN
    and False where the value was refused, with its message in ``refused``)."""
    import numpy as np
    import xarray as xr

    p = result.parameter
    flights = p["flights"]

    def attr(name, missing):
        return np.array([ds.attrs[name] if ds is not None else missing for ds in flights])

    ds = xr.Dataset({"range_at_crossing_m": ("value", attr("range_at_crossing_m", np.nan).astype(float),
                                             {"units": "m"}),
                     "height_at_crossing_m": ("value", attr("height_at_crossing_m", np.nan).astype(float),
                                              {"units": "m"}),
                     "mission_success": ("value", attr("mission_success", False).astype(bool)),
                     "refused": ("value", np.array(p["errors"], dtype=str))},
                    coords={"value": ("value", np.asarray(p["values"], dtype=float), {"long_name": p["key"]})})
    ds.attrs.update(parameter=p["key"], scenario_json=result.scenario.model_dump_json())
    return ds


def _export_optimization(result: RunResult, directory: Path) -> list[Path]:
    """``optimization.json``, ``range_map.nc`` and ``optimum.toml`` as ``tailglide optimize`` writes them."""
    from tailglide.config import save_scenario
    from tailglide.io import save_json, save_netcdf

    o = result.optimization
    written = [save_json(directory / "optimization.json", o["summary"], indent=1),
               save_netcdf(o["map"], directory / "range_map.nc")]
    if o["optimum"] is not None:
        save_scenario(o["optimum"], directory / "optimum.toml")
        written.append(directory / "optimum.toml")
    return written

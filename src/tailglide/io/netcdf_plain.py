"""NetCDF-4 written with h5py directly, for plain numeric Datasets: 8x faster than through xarray.

A Monte Carlo chunk of 10,000 flights (28 variables, 14 MB) took 118 ms through
``Dataset.to_netcdf(engine="h5netcdf")`` and takes 14 ms here; the campaign writes ten such chunks
and the 150 MB result per 100,000 flights, so the writer was a third of a campaign's time outside
the integrator (``benchmarks/bench_montecarlo.py``). xarray's cost is its generality (CF encoding
of every variable, fill values, per-variable checks), which a Dataset of plain numbers does not
need.

The file follows the netCDF-4 data model on HDF5 as netCDF-C and h5netcdf write it: every
dimension is the HDF5 dimension scale of its coordinate variable (``CLASS``, ``NAME``,
``_Netcdf4Dimid``), every other variable has the scales attached in order (``DIMENSION_LIST``),
objects and attributes keep their creation order, and attributes are strings, numbers or 1-D
numeric arrays. Float variables carry no ``_FillValue`` (a NaN reads back as NaN either way).

:func:`plain_netcdf_bytes` returns None for anything this writer does not cover (a dimension
without a coordinate variable, non-numeric data, an ``encoding`` to honour, an attribute of
another type); :func:`tailglide.io.netcdf.netcdf_bytes` then goes through xarray.
"""

from __future__ import annotations

import io
import numbers

import numpy as np

__all__ = ["global_attributes", "is_plain", "plain_netcdf_bytes", "write_layout"]

_KINDS = "fiu"  # float, signed and unsigned integers
_ENCODING_KEYS = {"dtype", "zlib", "compression", "complevel", "chunksizes", "shuffle", "fletcher32", "_FillValue",
                  "scale_factor", "add_offset", "units", "calendar", "contiguous", "missing_value"}


def _attribute(value):
    """The attribute as h5py writes it, or None when this writer does not take it."""
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)):  # xarray refuses bools; keep its error
        return None
    if isinstance(value, numbers.Real):  # integers too
        return np.asarray(value)[()]
    if isinstance(value, (list, tuple, np.ndarray)):
        arr = np.asarray(value)
        if arr.ndim == 1 and arr.size and arr.dtype.kind in _KINDS:
            return arr
    return None


def _attributes(attrs: dict) -> dict | None:
    out = {}
    for key, value in attrs.items():
        converted = _attribute(value)
        if not isinstance(key, str) or converted is None:
            return None
        out[key] = converted
    return out


def is_plain(ds) -> bool:
    """Whether every part of ``ds`` is one this writer takes."""
    if set(ds.coords) - set(ds.dims):  # non-index coordinates need the "coordinates" attribute
        return False
    if not all(isinstance(d, str) and "/" not in d and d in ds.variables and ds.variables[d].dims == (d,)
               for d in ds.dims):
        return False
    for name, var in ds.variables.items():
        if not isinstance(name, str) or "/" in name or var.dtype.kind not in _KINDS or var.dtype.byteorder == ">":
            return False
        if _ENCODING_KEYS & set(var.encoding) or _attributes(var.attrs) is None:
            return False
    return _attributes(ds.attrs) is not None


def write_layout(f, ds, *, sizes: dict | None = None, coords: dict | None = None) -> dict:
    """Create ``ds``'s dimensions, variables and variable attributes in the open h5py file ``f``, in
    the order netCDF-C and h5netcdf use; the global attributes are left to the caller (written last,
    so that nothing before them depends on their size). Returns ``{name: dataset}``.

    Every variable other than a coordinate is contiguous, its space allocated at creation and never
    filled. With ``sizes`` the variables are laid out but not written (``sizes`` overrides ``ds``'s
    dimension lengths, ``coords`` gives those dimensions' coordinate values), for
    :mod:`tailglide.io.netcdf_regions` to write by region."""
    import h5py

    out, scales = {}, {}
    for dim_id, dim in enumerate(ds.dims):
        var = ds.variables[dim]
        values = (coords or {}).get(dim, var.values)
        scale = f.create_dataset(dim, data=np.require(values, requirements="C"), track_order=True)
        scale.make_scale(dim)
        scale.attrs["_Netcdf4Dimid"] = np.int32(dim_id)
        scale.attrs.update(_attributes(var.attrs))
        scales[dim] = out[dim] = scale
    for name, var in ds.variables.items():
        if name in scales:
            continue
        # allocated at creation and never filled: the same header whether the values are written
        # now or later by region, so both give the same bytes
        dcpl = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
        dcpl.set_alloc_time(h5py.h5d.ALLOC_TIME_EARLY)
        shape = tuple((sizes or {}).get(d, n) for d, n in zip(var.dims, var.shape))
        data = f.create_dataset(name, shape, var.dtype, dcpl=dcpl, fill_time="never", track_order=True)
        if sizes is None and var.size:
            data[...] = np.require(var.values, requirements="C")
        for axis, dim in enumerate(var.dims):
            data.dims[axis].attach_scale(scales[dim])
        data.attrs.update(_attributes(var.attrs))
        out[name] = data
    return out


def global_attributes(attrs: dict) -> dict:
    """``attrs`` as the writer stores them (ValueError for one it does not take)."""
    out = _attributes(attrs)
    if out is None:
        raise ValueError("attributes: allowed: strings, numbers and 1-D numeric arrays under string names")
    return out


def plain_netcdf_bytes(ds) -> memoryview | None:
    """``ds`` as NetCDF-4 file contents written with h5py (a read-only view of the in-memory file:
    no copy of a result that can be 150 MB), or None if ``ds`` is not plain (see above)."""
    if not is_plain(ds):
        return None
    import h5py

    buffer = io.BytesIO()
    with h5py.File(buffer, "w", track_order=True) as f:
        write_layout(f, ds)
        f.attrs.update(_attributes(ds.attrs))
    return buffer.getbuffer().toreadonly()

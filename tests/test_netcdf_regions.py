"""A NetCDF-4 file written by region (tailglide.io.netcdf_regions) against the in-memory writer it
stands in for (tailglide.io.netcdf_plain): the committed file must be the very bytes that writer
gives for the whole Dataset, whatever the order and size of the regions; netCDF-C must read it; an
unfinished or failed file must never reach the target."""

from __future__ import annotations

import errno
import os

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from tailglide.errors import OutputError
from tailglide.io import read_netcdf
from tailglide.io.netcdf_plain import plain_netcdf_bytes
from tailglide.io.netcdf_regions import RegionFile


def _whole(n=50, nt=7, seed=3):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, nt)).astype(np.float32)
    x[min(3, n - 1), min(2, nt - 1)] = np.nan
    return xr.Dataset(
        {"x": (("sample", "time"), x, {"units": "m", "long_name": "range"}),
         "h": (("sample", "time"), rng.normal(size=(n, nt)).astype(np.float32), {"units": "m"}),
         "range_at_crossing_m": ("sample", rng.normal(size=n), {"units": "m"}),
         "mission_success": ("sample", rng.integers(0, 2, n).astype(np.int8), {"units": "1"}),
         "noise_key": ("sample", rng.integers(0, 2**63, n).astype(np.uint64))},
        coords={"sample": ("sample", np.arange(n), {"long_name": "flight index"}),
                "time": ("time", np.linspace(0.0, 1.2, nt), {"units": "s"})},
        attrs={"title": "a campaign", "n_samples": n, "fingerprint": "ab" * 16, "scenario_json": '{"a": [1, 2]}'})


def _by_region(whole, path, bounds, stats=None):
    """``whole`` written through a RegionFile in the regions [a, b) of ``bounds`` (in that order),
    laid out from its first region as the template and committed with the attributes + ``stats``."""
    a0, b0 = bounds[0]
    template = whole.isel(sample=slice(a0, b0))
    n = whole.sizes["sample"]
    with RegionFile(path, template, {"sample": n}, {"sample": np.arange(n)}, whole.attrs) as f:
        for a, b in bounds:
            for name in whole.data_vars:
                f.write(name, a, whole[name].values[a:b])
        return f.commit({**whole.attrs, **(stats or {})})


def test_the_committed_file_is_the_in_memory_writers_bytes(tmp_path):
    whole = _whole()
    stats = {"p_success": 0.93, "range_at_crossing_m_mean": 486.2, "note": "statistics of the whole campaign"}
    path = _by_region(whole, tmp_path / "mc.nc", [(20, 35), (0, 20), (35, 50)], stats)
    expected = plain_netcdf_bytes(whole.assign_attrs(stats))
    assert path.read_bytes() == bytes(expected)
    xr.testing.assert_identical(read_netcdf(path), whole.assign_attrs(stats))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mc.nc"]  # no staging file left


@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 60), nt=st.integers(1, 9), cuts=st.lists(st.integers(0, 60), max_size=6),
       n_stats=st.integers(0, 40), seed=st.integers(0, 2**16))
def test_any_regions_and_any_attributes_give_the_same_bytes(tmp_path_factory, n, nt, cuts, n_stats, seed):
    whole = _whole(n, nt, seed)
    edges = sorted({0, n, *(c for c in cuts if c < n)})
    bounds = list(zip(edges[:-1], edges[1:]))[::-1]
    stats = {f"stat_{i}": float(i) * 1.5 for i in range(n_stats)}  # more attributes than the layout had
    path = _by_region(whole, tmp_path_factory.mktemp("r") / "mc.nc", bounds, stats)
    assert path.read_bytes() == bytes(plain_netcdf_bytes(whole.assign_attrs(stats)))


def test_netcdf_c_reads_a_file_written_by_region(tmp_path):
    netCDF4 = pytest.importorskip("netCDF4")
    whole = _whole()
    path = _by_region(whole, tmp_path / "mc.nc", [(0, 17), (17, 50)], {"p_success": 0.5})
    with netCDF4.Dataset(path) as nc:
        assert list(nc.dimensions) == ["sample", "time"]
        assert list(nc.variables)[:2] == ["sample", "time"]
        np.testing.assert_array_equal(nc["x"][:].filled(np.nan), whole["x"].values)
        np.testing.assert_array_equal(nc["noise_key"][:], whole["noise_key"].values)
        assert nc.getncattr("p_success") == 0.5 and nc["x"].units == "m"


def test_an_unfinished_file_is_refused_and_leaves_no_trace(tmp_path):
    whole = _whole()
    template = whole.isel(sample=slice(0, 10))
    target = tmp_path / "mc.nc"
    target.write_bytes(b"the previous result")
    with RegionFile(target, template, {"sample": 50}, {"sample": np.arange(50)}, whole.attrs) as f:
        for name in whole.data_vars:
            f.write(name, 0, whole[name].values[:40])
        assert not f.complete()
        with pytest.raises(ValueError, match=r"rows of x, h, .* not written"):
            f.commit(whole.attrs)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mc.nc"]
    assert target.read_bytes() == b"the previous result"


def test_rows_that_do_not_fit_the_layout_are_refused(tmp_path):
    whole = _whole()
    with RegionFile(tmp_path / "mc.nc", whole, {"sample": 50}, {"sample": np.arange(50)}, whole.attrs) as f:
        with pytest.raises(ValueError, match=r"x: rows float64 .* allowed: float32 rows of shape \(7,\)"):
            f.write("x", 0, whole["x"].values.astype(np.float64))
        with pytest.raises(ValueError, match="within the 50 of the file"):
            f.write("range_at_crossing_m", 45, whole["range_at_crossing_m"].values[:10])
    with pytest.raises(ValueError, match="sizes\\['sample'\\] = 60"):
        RegionFile(tmp_path / "mc.nc", whole, {"sample": 60}, {"sample": np.arange(50)}, whole.attrs)
    assert list(tmp_path.iterdir()) == []


def test_a_full_disk_is_an_output_error_and_removes_the_staging_file(tmp_path, monkeypatch):
    whole = _whole()
    f = RegionFile(tmp_path / "mc.nc", whole, {"sample": 50}, {"sample": np.arange(50)}, whole.attrs)
    real = os.pwrite

    def full(fd, data, offset):
        if offset > 0:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(fd, data, offset)

    monkeypatch.setattr(os, "pwrite", full)
    with pytest.raises(OutputError, match=f"no space left on device on {tmp_path} while writing mc.nc"):
        f.write("x", 10, whole["x"].values[10:20])
    assert list(tmp_path.iterdir()) == []


def test_save_plain_writes_the_in_memory_writers_bytes_atomically(tmp_path):
    from tailglide.io.netcdf_regions import save_plain

    whole = _whole()
    target = tmp_path / "chunk.nc"
    target.write_bytes(b"old")
    assert save_plain(whole, target) == target
    assert target.read_bytes() == bytes(plain_netcdf_bytes(whole))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chunk.nc"]


def test_a_dimension_of_length_zero_is_written_too(tmp_path):
    from tailglide.io.netcdf_regions import save_plain

    empty = _whole(5, 3).isel(time=slice(0, 0))
    assert save_plain(empty, tmp_path / "e.nc").read_bytes() == bytes(plain_netcdf_bytes(empty))
    xr.testing.assert_identical(read_netcdf(tmp_path / "e.nc"), empty)


def test_save_plain_writes_any_other_dataset_as_save_netcdf_does(tmp_path):
    from tailglide.io import save_netcdf
    from tailglide.io.netcdf_regions import save_plain

    other = _whole().assign(total=((), 4.5), label=("sample", np.array(["a"] * 50)))  # 0-d, strings
    save_plain(other, tmp_path / "a.nc")
    save_netcdf(other, tmp_path / "b.nc")
    xr.testing.assert_identical(read_netcdf(tmp_path / "a.nc"), read_netcdf(tmp_path / "b.nc"))

"""The chunk size chosen when none is given (:func:`tailglide.studies.montecarlo.auto_chunk_size`):
fewer, larger chunk files for large campaigns, never a chunk beyond its memory cap, and the same
numbers as any other chunking."""

from __future__ import annotations

import numpy as np

from tailglide import Scenario
from tailglide.studies.montecarlo import AUTO_CHUNK_BYTES, AUTO_CHUNK_RANGE, auto_chunk_size, run_campaign


def test_auto_chunk_size_bounds():
    lo, hi = AUTO_CHUNK_RANGE
    assert auto_chunk_size(6_000, 1, 10.0, 0.2) == lo  # a quarter is 1500: the lower bound
    assert auto_chunk_size(10_000, 1, 10.0, 0.2) == 2500
    assert auto_chunk_size(100_000, 1, 10.0, 0.2) == hi  # 25,000 -> 10 files of 10,000
    assert auto_chunk_size(100_000, 2, 10.0, 0.2) == hi  # 12,500 -> capped
    assert auto_chunk_size(60_000, 2, 10.0, 0.2) == 7500
    assert auto_chunk_size(50, 1, 10.0, 0.2) == lo
    # 0.1 ms output over 10 s: 100,002 stored times; the cap is what fits in AUTO_CHUNK_BYTES
    n = auto_chunk_size(100_000, 1, 10.0, 1e-4)
    assert n == AUTO_CHUNK_BYTES // (100_002 * 12 * 8) and n * 100_002 * 12 * 8 <= AUTO_CHUNK_BYTES


def test_default_chunking_gives_the_same_campaign(tmp_path):
    sc = Scenario(name="auto_chunk_test").replace(solver={"t_end_s": 3.0})
    auto = run_campaign(sc, 60, scheduler="inprocess", out_dir=tmp_path / "auto", keep_chunks=True)
    small = run_campaign(sc, 60, scheduler="inprocess", chunk_size=25)
    assert auto.attrs["chunk_size"] == AUTO_CHUNK_RANGE[0]
    assert [p.name for p in (tmp_path / "auto" / "chunks").iterdir()] == ["chunk_0_60.nc"]
    for name in auto.data_vars:
        np.testing.assert_array_equal(auto[name].values, small[name].values, err_msg=name)

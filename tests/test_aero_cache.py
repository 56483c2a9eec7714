"""The on-disk caches of the built-in model are an optimisation: a cache that cannot be created or
written (a full disk, a path below a file) warns once and the run goes on with the table built in
memory, equal to the one a writable cache gives."""

from __future__ import annotations

import errno

import numpy as np
import pytest

from tailglide.aero import builtin
from tailglide.aero.builtin import builtin_aero
from tailglide.geometry import DuctedTail


def test_cache_directory_below_a_file_warns_and_builds_in_memory(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv("TAILGLIDE_CACHE_DIR", str(blocker / "cache"))
    tail = DuctedTail(gap_m=0.1234)
    with pytest.warns(UserWarning, match="cannot create the cache directory"):
        aero = builtin_aero(tail)
    reference = builtin_aero(tail, use_cache=False)
    np.testing.assert_array_equal(aero.table.cl, reference.table.cl)
    np.testing.assert_array_equal(aero.table.cm, reference.table.cm)


def test_full_disk_on_writing_the_cache_warns_and_keeps_the_table(tmp_path, monkeypatch):
    monkeypatch.setenv("TAILGLIDE_CACHE_DIR", str(tmp_path / "cache"))

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(builtin, "_to_npz", full)
    tail = DuctedTail(gap_m=0.1235)
    with pytest.warns(UserWarning, match="No space left on device"):
        aero = builtin_aero(tail)
    assert np.isfinite(aero.table.cl).all()
    assert not list((tmp_path / "cache").rglob("*.npz"))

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


def test_a_table_written_by_other_code_is_never_served(tmp_path, monkeypatch):
    """The key holds a digest of the model's sources: a cached table from an edited package (here:
    a stand-in digest) is a different file, and the table served is the current code's, bit for bit
    (a stale table 7e-15 off once made a Monte Carlo worker fly other bits than its parent)."""
    monkeypatch.setenv("TAILGLIDE_CACHE_DIR", str(tmp_path / "cache"))
    tail = DuctedTail(gap_m=0.1236)
    key = builtin._cache_key(tail, "2d", "free")
    monkeypatch.setattr(builtin, "source_digest", lambda: "other code")
    assert builtin._cache_key(tail, "2d", "free") != key
    monkeypatch.undo()
    monkeypatch.setenv("TAILGLIDE_CACHE_DIR", str(tmp_path / "cache"))
    builtin._cached.cache_clear()
    written = builtin_aero(tail, span_model="2d")
    builtin._cached.cache_clear()
    read = builtin_aero(tail, span_model="2d")  # from the .npz just written
    fresh = builtin_aero(tail, span_model="2d", use_cache=False)
    assert len(list((tmp_path / "cache").rglob("*.npz"))) == 1
    for name in ("cl", "cd", "cm"):
        np.testing.assert_array_equal(getattr(read.table, name), getattr(fresh.table, name))
        np.testing.assert_array_equal(getattr(written.table, name), getattr(fresh.table, name))


def test_the_source_digest_follows_an_edit(tmp_path):
    module = tmp_path / "model.py"
    module.write_text("K = 1.0\n")
    stat = module.stat()
    before = builtin._digest(((str(module), stat.st_mtime_ns, stat.st_size),))
    module.write_text("K = 1.5\n")
    stat = module.stat()
    assert builtin._digest(((str(module), stat.st_mtime_ns, stat.st_size),)) != before
    assert len(builtin.source_digest()) == 64

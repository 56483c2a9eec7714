"""The one atomic writer: durable (file and directory flushed), unique staging names, ordinary
permissions, result sets complete or absent, a full disk as one clear error, and no direct writes
elsewhere in the package.

A real full disk is a 1 MiB tmpfs mounted for the test (skipped where mounting is not permitted);
it is always also simulated by making ``os.write`` fail with ENOSPC.
"""

from __future__ import annotations

import errno
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import xarray as xr  # noqa: E402
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st

from tailglide.errors import OutputError, TailglideError  # noqa: E402
from tailglide.io import (  # noqa: E402
    OutputSet,
    atomic_dir,
    load_netcdf,
    save_bytes,
    save_csv,
    save_figure,
    save_folder,
    save_netcdf,
    save_text,
    write_atomic,
)

SRC = Path(__file__).resolve().parents[1] / "src" / "tailglide"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _dataset(n: int = 50) -> xr.Dataset:
    t = np.linspace(0.0, 1.0, n)
    return xr.Dataset({"x": ("time", np.sin(t), {"units": "m"})}, coords={"time": ("time", t, {"units": "s"})})


def _figure():
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot([0, 1], [0, 1])
    return fig


# -- durability and permissions ---------------------------------------------------------------
def test_writer_flushes_file_then_renames_then_flushes_directory(tmp_path, monkeypatch):
    events = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd):
        events.append(("fsync", "dir" if os.path.isdir(os.readlink(f"/proc/self/fd/{fd}")) else "file"))
        return real_fsync(fd)

    def replace(a, b):
        events.append(("rename", Path(b).name))
        return real_replace(a, b)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    save_text(tmp_path / "a.txt", "hello")
    assert events == [("fsync", "file"), ("rename", "a.txt"), ("fsync", "dir")]
    assert (tmp_path / "a.txt").read_text() == "hello"


@pytest.mark.parametrize("mask", [0o022, 0o027, 0o077])
def test_permissions_follow_the_umask_for_every_writer(tmp_path, mask):
    old = os.umask(mask)
    try:
        paths = [save_text(tmp_path / "t.txt", "x"), save_bytes(tmp_path / "b.bin", b"x"),
                 save_netcdf(_dataset(), tmp_path / "d.nc"), save_csv(_dataset(), tmp_path / "d.csv"),
                 save_figure(_figure(), tmp_path / "f.png"),
                 write_atomic(tmp_path / "w.txt", lambda p: p.write_text("x")),
                 save_folder(tmp_path / "folder", {"inside": b"x"}) / "inside"]
    finally:
        os.umask(old)
    for path in paths:
        assert os.stat(path).st_mode & 0o777 == 0o666 & ~mask, path
    assert os.stat(tmp_path / "folder").st_mode & 0o777 == 0o777 & ~mask


def test_staging_names_are_unique_and_in_the_target_directory(tmp_path, monkeypatch):
    seen = []
    real_open = os.open

    def spy(path, flags, mode=0o777, **kw):
        if flags & os.O_CREAT:
            seen.append(Path(path))
            assert flags & os.O_EXCL
        return real_open(path, flags, mode, **kw)

    monkeypatch.setattr(os, "open", spy)
    for _ in range(5):
        save_text(tmp_path / "same.txt", "x")
    assert len(set(seen)) == 5 and all(p.parent == tmp_path and p.name.startswith(".same.txt.") for p in seen)


def test_failed_writer_keeps_the_old_file_and_leaves_nothing(tmp_path):
    save_text(tmp_path / "out.txt", "previous")

    def writer(tmp):
        tmp.write_text("half")
        raise RuntimeError("killed")

    with pytest.raises(RuntimeError):
        write_atomic(tmp_path / "out.txt", writer)
    assert (tmp_path / "out.txt").read_text() == "previous" and os.listdir(tmp_path) == ["out.txt"]


def test_folder_is_replaced_as_a_whole(tmp_path):
    save_folder(tmp_path / "polyMesh", {"points": b"old", "stale": b"x"})
    save_folder(tmp_path / "polyMesh", {"points": b"new"})
    assert sorted(os.listdir(tmp_path / "polyMesh")) == ["points"]
    assert (tmp_path / "polyMesh" / "points").read_bytes() == b"new"
    with pytest.raises(RuntimeError):
        with atomic_dir(tmp_path / "polyMesh") as tmp:
            (tmp / "points").write_bytes(b"half")
            raise RuntimeError("killed")
    assert (tmp_path / "polyMesh" / "points").read_bytes() == b"new" and os.listdir(tmp_path) == ["polyMesh"]


# -- full disks --------------------------------------------------------------------------------
def _fail_after(monkeypatch, budget: int) -> None:
    """``os.write`` raises ENOSPC once ``budget`` bytes have been written (a disk that fills up)."""
    real_write = os.write
    left = [budget]

    def write(fd, data):
        if left[0] <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        n = real_write(fd, bytes(memoryview(data)[:left[0]]))
        left[0] -= n
        return n

    monkeypatch.setattr(os, "write", write)


def test_full_disk_is_one_clear_output_error(tmp_path, monkeypatch):
    _fail_after(monkeypatch, 100)
    with pytest.raises(OutputError) as err:
        save_netcdf(_dataset(), tmp_path / "trajectory.nc")
    assert str(err.value) == f"no space left on device on {tmp_path} while writing trajectory.nc"
    assert isinstance(err.value, TailglideError) and isinstance(err.value, OSError) and err.value.errno == errno.ENOSPC
    assert os.listdir(tmp_path) == []


@settings(max_examples=25, deadline=None)
@given(budget=st.integers(min_value=0, max_value=40_000), previous=st.booleans())
def test_a_result_set_is_complete_or_absent(tmp_path_factory, budget, previous):
    """Property: whatever byte the disk fills at, the set is either all new or (all old / absent)."""
    d = tmp_path_factory.mktemp("set")
    names = ("trajectory.nc", "trajectory.csv", "trajectory.png")
    ds, fig = _dataset(), _figure()
    if previous:
        with OutputSet() as out:
            for name in names:
                out.text(d / name, "old")
    mp = pytest.MonkeyPatch()
    try:
        _fail_after(mp, budget)
        with OutputSet() as out:
            out.netcdf(d / names[0], ds)
            out.csv(d / names[1], ds)
            out.figure(d / names[2], fig, dpi=50)
        ok = True
    except OutputError as exc:
        ok = False
        assert "no space left on device on" in str(exc)
    finally:
        mp.undo()
        plt.close(fig)
    left = sorted(os.listdir(d))
    assert left == (sorted(names) if ok or previous else [])
    contents = {(d / n).read_bytes() == b"old" for n in names} if left else set()
    assert contents == ({False} if ok else {True} if previous else set())
    if ok:
        assert load_netcdf(d / names[0]).equals(ds)


def test_output_set_removes_folders_it_created(tmp_path, monkeypatch):
    _fail_after(monkeypatch, 10)
    with pytest.raises(OutputError):
        with OutputSet() as out:
            out.text(tmp_path / "new" / "deep" / "a.txt", "x" * 100)
    assert os.listdir(tmp_path) == []


def test_real_full_disk_is_an_exit_1_line_not_a_crash(tiny_disk):
    """The interpreter exits cleanly (no segfault in HDF5) with the one-line error; no staging file left."""
    code = textwrap.dedent(f"""
        import sys, numpy as np, xarray as xr
        from tailglide.errors import OutputError
        from tailglide.io import OutputSet
        ds = xr.Dataset({{"x": ("time", np.random.default_rng(0).random(400_000))}})
        try:
            with OutputSet() as out:
                out.text({str(tiny_disk / 'trajectory.csv')!r}, "a,b\\n")
                out.netcdf({str(tiny_disk / 'trajectory.nc')!r}, ds)
        except OutputError as exc:
            print(exc)
            sys.exit(1)
    """)
    env = {**os.environ, "PYTHONPATH": str(SRC.parent) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 1, (done.returncode, done.stderr[-2000:])
    assert done.stdout.strip() == f"no space left on device on {tiny_disk} while writing trajectory.nc"
    assert "Traceback" not in done.stderr and os.listdir(tiny_disk) == []


# -- no direct writes outside tailglide.io ----------------------------------------------------
DIRECT_WRITE = re.compile(r"\bopen\([^)]*['\"][wax]b?\+?['\"]|\.write_text\(|\.write_bytes\(|\.to_netcdf\(|\.savefig\("
                          r"|os\.replace\(|os\.rename\(|\btempfile\b|shutil\.(copy|copyfile|copytree|move)\("
                          r"|np\.save(z|txt)?\(|\.to_csv\(")
#: (file, text on the line): writes that must stay, with the reason.
ALLOWED = {
    ("cfd/run.py", 'open(case / "log.simpleFoam", "w")'): "the solver's stdout, streamed while it runs",
    ("cfd/foam.py", 'open(log, "w")'): "an OpenFOAM tool's stdout, streamed while it runs",
    ("aero/builtin.py", "np.savez(buf,"): "into memory (io.BytesIO); the bytes go through save_bytes",
}


def test_no_direct_writes_outside_io():
    found = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        if rel.startswith("io/"):
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if DIRECT_WRITE.search(line) and not line.lstrip().startswith("#"):
                if not any(rel == f and snippet in line for f, snippet in ALLOWED):
                    found.append(f"{rel}:{number}: {line.strip()}")
    assert not found, "write through tailglide.io instead:\n" + "\n".join(found)


def test_the_check_finds_a_direct_write():
    """The pattern is not vacuous: each kind of direct write is caught."""
    for line in ('open(p, "w")', "p.write_text(t)", "p.write_bytes(b)", 'ds.to_netcdf(p, engine="h5netcdf")',
                 "fig.savefig(p)", "os.replace(a, b)", "tempfile.mkstemp()", "shutil.copytree(a, b)",
                 "np.savez(fh, a=a)", 'open(p, "ab")'):
        assert DIRECT_WRITE.search(line), line
    assert not DIRECT_WRITE.search('open(p) as fh:') and not DIRECT_WRITE.search('open(p, "rb")')


def test_simulate_on_a_full_disk_is_one_line_and_leaves_no_partial_set(tiny_disk):
    """Before: HDF5 failed flushing, then crashed the interpreter (exit 139) freeing the half-written
    file, and a disk with a little room kept trajectory.nc without its .csv and .png."""
    filler = tiny_disk / "filler"
    filler.write_bytes(b"\0" * (1024 * 1024 - 40 * 1024))  # leaves about 40 kB: room for some files, not all
    env = {**os.environ, "PYTHONPATH": str(SRC.parent) + os.pathsep + os.environ.get("PYTHONPATH", ""),
           "MPLBACKEND": "Agg"}
    example = SRC.parents[1] / "examples" / "paper_baseline.toml"
    done = subprocess.run([sys.executable, "-c", "from tailglide.cli import app; app()", "simulate", str(example),
                           "--out", str(tiny_disk / "r")], capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 1, (done.returncode, done.stderr[-2000:])  # a run-time failure, not a user error
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert lines[-1].startswith(f"error: no space left on device on {tiny_disk / 'r'} while writing trajectory.")
    assert "Traceback" not in done.stderr
    assert sorted(os.listdir(tiny_disk)) == ["filler"]  # no partial result set, no staging file

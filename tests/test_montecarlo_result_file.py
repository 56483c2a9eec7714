"""``montecarlo.nc`` written by region while the campaign flies (studies.montecarlo_store.FinalByRegion
over io.netcdf_regions.RegionFile), against the reference of the whole Dataset written at once:
the file must be the very bytes ``plain_netcdf_bytes`` gives for the Dataset the campaign returns,
in process, on Dask and after a resume; a campaign that stops leaves no result and no staging file."""

from __future__ import annotations

import errno
import os
from pathlib import Path

import numpy as np
import pytest

from tailglide import Scenario
from tailglide.errors import OutputError
from tailglide.io.netcdf_plain import plain_netcdf_bytes
from tailglide.io.netcdf_regions import RegionFile
from tailglide.progress import Cancelled
from tailglide.studies import montecarlo_store
from tailglide.studies.montecarlo import run_campaign

N, CHUNK = 40, 20
SCENARIO = Scenario(name="mc_region_test")


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("TAILGLIDE_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))


def _commits(monkeypatch) -> list:
    """Spy on RegionFile.commit of the result: a campaign that wrote it by region calls it once (the
    chunk files are written through RegionFile too, each whole)."""
    calls, real = [], RegionFile.commit

    def spy(self, attrs):
        if self.path.name == "montecarlo.nc":
            calls.append(self.path.name)
        return real(self, attrs)

    monkeypatch.setattr(RegionFile, "commit", spy)
    return calls


def _files(out: Path) -> list[str]:
    return sorted(str(p.relative_to(out)) for p in out.rglob("*"))


@pytest.mark.parametrize("kw", [dict(scheduler="inprocess"), dict(scheduler="local", workers=2)],
                         ids=["inprocess", "dask"])
def test_the_result_is_the_bytes_of_the_returned_dataset(tmp_path, monkeypatch, kw):
    commits = _commits(monkeypatch)
    ds = run_campaign(SCENARIO, N, out_dir=tmp_path, chunk_size=CHUNK, **kw)
    assert commits == ["montecarlo.nc"]
    assert (tmp_path / "montecarlo.nc").read_bytes() == bytes(plain_netcdf_bytes(ds))
    assert _files(tmp_path) == ["campaign.json", "montecarlo.nc", "statistics.json"]


def test_a_resumed_campaign_writes_its_chunks_from_disk_into_the_result(tmp_path, monkeypatch):
    whole = run_campaign(SCENARIO, N, chunk_size=CHUNK, scheduler="inprocess")
    events = []
    with pytest.raises(Cancelled):
        run_campaign(SCENARIO, N, out_dir=tmp_path, chunk_size=CHUNK, scheduler="inprocess",
                     progress=events.append, cancelled=lambda: bool(events) and events[-1].done >= CHUNK)
    # stopped: the first chunk kept, no result and no staging file of it
    assert _files(tmp_path) == ["campaign.json", "chunks", "chunks/chunk_0_20.nc"]
    commits = _commits(monkeypatch)
    ds = run_campaign(SCENARIO, N, out_dir=tmp_path, chunk_size=CHUNK, scheduler="inprocess", resume=True)
    assert commits == ["montecarlo.nc"]
    for name in ds.data_vars:
        np.testing.assert_array_equal(ds[name].values, whole[name].values)
    assert (tmp_path / "montecarlo.nc").read_bytes() == bytes(plain_netcdf_bytes(ds))


def test_a_region_write_that_fails_stops_the_campaign_and_resume_finishes_it(tmp_path, monkeypatch):
    """A full disk under the result file (on the writer thread) stops the campaign with the
    one-line output error; the chunk files written before it stay, the staging file is removed."""
    real = os.pwrite
    result_files = set()  # descriptors of the result's staging file

    def full(fd, data, offset):
        if fd in result_files:
            raise OSError(errno.ENOSPC, "No space")
        return real(fd, data, offset)

    real_open = os.open

    def opening(path, *a, **k):
        fd = real_open(path, *a, **k)
        if Path(path).name.startswith(".montecarlo.nc."):
            result_files.add(fd)
        return fd

    with monkeypatch.context() as m:
        m.setattr(os, "pwrite", full)
        m.setattr(os, "open", opening)
        with pytest.raises(OutputError, match=f"no space on {tmp_path} while writing montecarlo.nc"):
            run_campaign(SCENARIO, N, out_dir=tmp_path, chunk_size=CHUNK, scheduler="inprocess")
    assert os.pwrite is real
    assert "montecarlo.nc" not in _files(tmp_path) and not list(tmp_path.glob(".montecarlo.nc.*"))
    assert "chunks/chunk_0_20.nc" in _files(tmp_path)
    ds = run_campaign(SCENARIO, N, out_dir=tmp_path, chunk_size=CHUNK, scheduler="inprocess", resume=True)
    assert (tmp_path / "montecarlo.nc").read_bytes() == bytes(plain_netcdf_bytes(ds))


def test_a_failed_last_step_leaves_no_staging_file(tmp_path, monkeypatch):
    """The statistics written after the result fail: the committed result stays (resume finishes
    the rest), nothing else is left; a result that fails to commit leaves no staging file."""
    def fail(*a, **k):
        raise OutputError("statistics.json: no space left on device")

    monkeypatch.setattr(montecarlo_store, "write_statistics", fail)
    with pytest.raises(OutputError):
        run_campaign(SCENARIO, N, out_dir=tmp_path, chunk_size=CHUNK, scheduler="inprocess")
    assert "montecarlo.nc" in _files(tmp_path) and not list(tmp_path.glob(".montecarlo.nc.*"))
    monkeypatch.undo()
    other = tmp_path / "other"
    real = RegionFile.commit

    def fail_result(self, attrs):
        if self.path.name == "montecarlo.nc":
            raise OutputError("full")
        return real(self, attrs)

    monkeypatch.setattr(RegionFile, "commit", fail_result)
    with pytest.raises(OutputError, match="full"):
        run_campaign(SCENARIO, N, out_dir=other, chunk_size=CHUNK, scheduler="inprocess")
    assert "montecarlo.nc" not in _files(other) and not list(other.glob(".montecarlo.nc.*"))


def test_a_real_full_disk_under_a_campaign_is_one_line_and_no_staging_file(tiny_disk):
    """On a 1 MiB tmpfs a 3000-flight campaign (4.4 MB of trajectories) runs out of space while
    writing a chunk file or the result by region: the one-line output error, exit 1, no crash in
    HDF5 at exit, and no staging file of either left behind."""
    import subprocess
    import sys
    import textwrap

    code = textwrap.dedent(f"""
        import sys
        from tailglide import Scenario
        from tailglide.errors import OutputError
        from tailglide.studies.montecarlo import run_campaign
        try:
            run_campaign(Scenario(name="full_disk"), 3000, out_dir={str(tiny_disk / 'mc')!r}, chunk_size=500,
                         scheduler="inprocess")
        except OutputError as exc:
            print(exc)
            sys.exit(1)
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert done.returncode == 1, (done.returncode, done.stderr[-2000:])
    assert done.stdout.startswith("no space left on device on ") and done.stdout.count("\n") == 1, done.stdout
    assert "Traceback" not in done.stderr
    left = sorted(p.name for p in tiny_disk.rglob("*"))
    assert not [name for name in left if name.startswith(".")], left
    assert "montecarlo.nc" not in left


def test_a_killed_campaign_leaves_its_staging_file_and_resume_removes_it(tmp_path):
    """SIGKILL in the middle (no clean-up can run): the result's staging file, which lives for the
    whole campaign, stays behind; --resume removes it (and any chunk file's) before it goes on, so
    kills do not pile up hidden 150 MB files."""
    import signal
    import time

    from test_montecarlo_resume import cli_process

    out = tmp_path / "mc"
    args = ["montecarlo", "-n", "40000", "--chunk-size", "500", "--out", str(out), "--no-plot",
            "--scheduler", "inprocess"]
    proc = cli_process(args)
    try:
        for _ in range(6000):
            if len(list((out / "chunks").glob("chunk_*.nc"))) >= 2 or proc.poll() is not None:
                break
            time.sleep(0.1)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert list(out.glob(".montecarlo.nc.*.part")), _files(out)  # what a kill leaves
    (out / "chunks" / ".chunk_0_500.nc.0123456789ab.part").write_bytes(b"half a chunk")
    resumed = cli_process([*args, "--resume", "--keep-chunks"])
    _, err = resumed.communicate(timeout=600)
    assert resumed.returncode == 0, err
    files = _files(out)
    assert [f for f in files if f.startswith(".") or "/." in f] == [], files
    assert {"campaign.json", "montecarlo.nc", "statistics.json", "chunks/chunk_0_500.nc"} <= set(files)

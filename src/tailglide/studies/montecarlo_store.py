"""The files of a Monte Carlo campaign in its output directory, and resuming from them.

``out_dir`` holds ``campaign.json`` (identity, fingerprint and status: running, interrupted,
incomplete, complete), ``chunks/chunk_<start>_<stop>.nc`` (each finished chunk, written at once),
``montecarlo.nc`` (written by region while the chunks fly, :class:`FinalByRegion`; put in place
only when complete) and ``statistics.json``. The last steps of a campaign are, in order: :func:`save_final`,
:func:`write_statistics`, :func:`remove_chunks` (unless ``keep_chunks``) and :func:`write_manifest`
("complete"); a run killed between any two of them is finished by ``resume``, which does every step
that is missing (:meth:`CampaignStore.finish`). The status "complete" comes last, so it means every
step is done: a complete campaign whose chunks were kept keeps them when it is resumed.

A damaged chunk (truncated, not NetCDF, variables missing) is removed and flown again with a note,
since a chunk's flights depend only on (seed, index); a damaged ``montecarlo.nc`` is rebuilt
from the chunks when they are still there, else it is an error, as is a damaged ``campaign.json``.
"""

from __future__ import annotations

import json
import re
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from tailglide.errors import CampaignError
from tailglide.io import save_json, save_netcdf, save_text
from tailglide.io.atomic import remove_stale_staging
from tailglide.io.netcdf_regions import RegionFile, save_plain
from tailglide.resume import DamagedFile, read_json_object, read_netcdf

IDENTITY_ATTRS = ("n_samples", "seed", "output_interval_s", "dt_s")
_CHUNK = re.compile(r"chunk_(\d+)_(\d+)\.nc")
Note = Callable[[str], None]


def _differences(ours: dict, theirs: dict, prefix: str = "") -> list[str]:
    out = []
    for key in sorted(set(ours) | set(theirs)):
        a, b = ours.get(key), theirs.get(key)
        b = b.item() if isinstance(b, np.generic) else b  # NetCDF attributes come back as NumPy scalars
        if isinstance(a, dict) and isinstance(b, dict):
            out += _differences(a, b, f"{prefix}{key}.")
        elif a != b:
            out.append(f"{prefix}{key}: on disk {b!r}, requested {a!r}")
    return out


def _scenario_of(d: dict) -> dict | None:
    try:
        return json.loads(d.get("scenario_json", "{}"))
    except (TypeError, ValueError):
        return None


def mismatch(what: str, ours: dict, attrs: dict) -> CampaignError:
    """The error for a file of another campaign, naming each differing item."""
    parsed = [{**{k: d.get(k) for k in IDENTITY_ATTRS}, "scenario": _scenario_of(d)} for d in (ours, attrs)]
    diff = _differences(*parsed) or ["fingerprint"]
    return CampaignError(f"{what} belongs to another campaign: {'; '.join(diff)} (use another --out, or remove it)")


# -- the writers of the last steps (module functions: a test can make one fail, as a kill would) -----
def save_chunk(ds, path: Path) -> None:
    """One finished chunk, atomically (its variables written from their arrays)."""
    save_plain(ds, path)


def save_final(ds, path: Path, regions: "FinalByRegion | None" = None) -> None:
    """``montecarlo.nc``, atomically: the file written by region during the campaign when it holds
    every flight (its attributes, with the statistics, written now), else ``ds`` written whole."""
    if regions is not None and regions.complete():
        regions.commit(ds.attrs)
    else:
        save_netcdf(ds, path)


def write_statistics(stats: dict, path: Path) -> None:
    """``statistics.json``, atomically."""
    save_json(path, stats, indent=1)  # strict JSON: a NaN statistic is null


def write_manifest(path: Path, status: str, fingerprint: str, identity: dict) -> None:
    """``campaign.json`` with ``status``, atomically."""
    save_text(path, json.dumps({"status": status, "fingerprint": fingerprint, **identity},
                                                         indent=1))


def remove_chunks(chunk_dir: Path) -> None:
    """The chunk files, once ``montecarlo.nc`` holds everything they did."""
    shutil.rmtree(chunk_dir, ignore_errors=True)


class FinalByRegion:
    """``montecarlo.nc`` written chunk by chunk while the campaign flies (a
    :class:`tailglide.io.netcdf_regions.RegionFile`, laid out from the first chunk), so that the
    result file is not written at the end; committed by :func:`save_final`. Discarded, and the
    target untouched, when the campaign stops before (use as a context manager)."""

    def __init__(self, path: Path, n_samples: int, attrs: dict) -> None:
        self.path, self.n_samples, self.attrs = path, int(n_samples), attrs
        self._file = None

    def write_chunk(self, ds, start: int) -> None:
        """The rows of chunk Dataset ``ds`` (flights ``start..``)."""
        if self._file is None:
            n = self.n_samples
            self._file = RegionFile(self.path, ds, {"sample": n}, {"sample": np.arange(n)}, self.attrs)
        for name in self._file.variables:
            self._file.write(name, start, ds[name].values)

    def complete(self) -> bool:
        return self._file is not None and self._file.complete()

    def commit(self, attrs: dict) -> None:
        self._file.commit(attrs)

    def __enter__(self) -> "FinalByRegion":
        return self

    def __exit__(self, *exc) -> None:
        if self._file is not None:
            self._file.discard()  # a no-op once committed


@dataclass
class CampaignStore:
    """The output directory of one campaign (its identity and fingerprint)."""

    out_dir: Path
    identity: dict
    fingerprint: str
    time_s: np.ndarray
    variables: tuple
    previous_status: str | None = None  # of the manifest on disk, set by :meth:`open`

    @property
    def manifest(self) -> Path:
        return self.out_dir / "campaign.json"

    @property
    def final(self) -> Path:
        return self.out_dir / "montecarlo.nc"

    @property
    def statistics(self) -> Path:
        return self.out_dir / "statistics.json"

    @property
    def chunk_dir(self) -> Path:
        return self.out_dir / "chunks"

    def open(self, resume: bool, note: Note):
        """``(done, final)``: the valid chunks on disk (start -> (stop, arrays)) and the finished
        ``montecarlo.nc`` (None when it is still to be assembled)."""
        if self.manifest.exists() or self.final.exists():
            if not resume:
                raise CampaignError(f"{self.out_dir} already holds a Monte Carlo campaign; pass --resume (resume=True) "
                                    "to continue it, or choose another output directory")
            self._check_manifest()
            final = self._load_final(note)
            if final is not None:
                return {}, final
        return self._load_chunks(note), None

    def _check_manifest(self) -> None:
        """Refuse a damaged ``campaign.json`` or another campaign's."""
        if not self.manifest.exists():
            return
        old = read_json_object(self.manifest, "campaign manifest", {"fingerprint": str})
        if old["fingerprint"] != self.fingerprint:
            raise mismatch(str(self.manifest), self.identity, old)
        self.previous_status = old.get("status")

    def _has_chunks(self) -> bool:
        return self.chunk_dir.is_dir() and any(_CHUNK.fullmatch(p.name) for p in self.chunk_dir.iterdir())

    def _load_final(self, note: Note):
        """The finished Dataset, None if absent; a damaged one is rebuilt from the chunks if they exist."""
        if not self.final.exists():
            return None
        try:
            ds = read_netcdf(self.final, "campaign result", ("sample", "time", *self.variables))
        except DamagedFile as exc:
            if not self._has_chunks():
                raise DamagedFile(f"{exc}; its chunks are gone, so it cannot be rebuilt: remove {self.out_dir} and run "
                                  "the campaign again") from None
            note(f"{exc}; rebuilding it from the chunks in {self.chunk_dir}")
            return None
        if ds.attrs.get("fingerprint") != self.fingerprint:
            raise mismatch(str(self.final), self.identity, ds.attrs)
        return ds

    def _load_chunks(self, note: Note) -> dict[int, tuple[int, dict]]:
        """Valid chunk files on disk, non-overlapping: start -> (stop, arrays); damaged ones are removed."""
        if not self.chunk_dir.is_dir():
            return {}
        remove_stale_staging(self.chunk_dir, _CHUNK.pattern)  # chunk files being written when a run was killed
        found = [(int(m[1]), int(m[2]), p) for p in self.chunk_dir.glob("chunk_*.nc")
                 if (m := _CHUNK.fullmatch(p.name))]
        done, covered = {}, np.zeros(self.identity["n_samples"], dtype=bool)
        for start, stop, path in sorted(found, key=lambda t: (t[0], t[0] - t[1])):
            ds = self._read_chunk(path, start, stop, note)
            if ds is not None and not covered[start:stop].any():  # an overlapping chunk holds the same numbers
                covered[start:stop] = True
                done[start] = (stop, {k: ds[k].values for k in ds.data_vars})
        return done

    def _read_chunk(self, path: Path, start: int, stop: int, note: Note):
        """One chunk file; None (after removing it, with a note) if it is damaged."""
        try:
            ds = read_netcdf(path, "chunk file", ("sample", "time", *self.variables))
            if ds.sizes["time"] != self.time_s.size:
                raise DamagedFile(f"chunk file {path}: damaged ({ds.sizes['time']} output times, the campaign has "
                                  f"{self.time_s.size})")
        except DamagedFile as exc:
            note(f"{exc}; removed, its flights [{start}, {stop}) are flown again")
            path.unlink(missing_ok=True)
            return None
        if ds.attrs.get("fingerprint") != self.fingerprint:
            raise mismatch(f"chunk file {path}", self.identity, ds.attrs)
        if stop > self.identity["n_samples"] or not np.array_equal(ds["sample"].values, np.arange(start, stop)):
            raise CampaignError(f"chunk file {path}: samples do not match its name; remove it and resume")
        return ds

    def mark(self, status: str) -> None:
        """Set the manifest's status."""
        write_manifest(self.manifest, status, self.fingerprint, self.identity)

    def store_chunk(self, ds, start: int, stop: int) -> None:
        save_chunk(ds, self.chunk_dir / f"chunk_{start}_{stop}.nc")

    def final_by_region(self, attrs: dict) -> FinalByRegion:
        """The result file, to be written chunk by chunk (see :class:`FinalByRegion`); the staging
        file of a run that was killed (it lives for the whole campaign) is removed first."""
        remove_stale_staging(self.out_dir, re.escape(self.final.name))
        return FinalByRegion(self.final, self.identity["n_samples"], attrs)

    def finish(self, ds, stats: dict, *, keep_chunks: bool, write_final: bool,
               regions: FinalByRegion | None = None) -> None:
        """Every last step that is missing: the result file (from ``regions`` when they hold every
        flight), the statistics, the clean-up, the status (a campaign found complete, whose chunks
        were kept, keeps them)."""
        if write_final:
            save_final(ds, self.final, regions)
        write_statistics(stats, self.statistics)
        done_before = not write_final and self.previous_status == "complete"
        if not keep_chunks and not done_before and self.chunk_dir.exists():
            remove_chunks(self.chunk_dir)
        self.mark("complete")

    def files(self) -> list[Path]:
        """The result files that exist."""
        return [p for p in (self.final, self.statistics) if p.exists()]

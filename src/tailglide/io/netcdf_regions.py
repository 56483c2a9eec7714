"""One NetCDF-4 file written by region: laid out first, filled as results arrive, committed last.

A Monte Carlo campaign's ``montecarlo.nc`` holds 150 MB per 100,000 flights. Written at the end it
was the largest cost of the campaign outside the integrator (0.55-0.65 s: the copy into the page
cache); written region by region while the flights fly, on the campaign's writer thread, it is off
the critical path. The layout is that of :func:`tailglide.io.netcdf_plain.plain_netcdf_bytes`
(the same calls in the same order), so the committed file holds what the in-memory writer would
have written -- the same bytes, checked by the tests.

How, without letting HDF5 write to the disk itself (it fails badly on a full disk, see
:mod:`tailglide.io.netcdf`): h5py lays the file out in memory on a file object that only records
what HDF5 writes (the metadata and the coordinate values, about 0.8 MB; every variable contiguous,
its space allocated at creation and never filled), which gives each variable's byte offset. The
staging file is then written with plain ``os.pwrite``: each region of rows at its offset as it
comes, and at :meth:`RegionFile.commit` the layout again with the global attributes (which may
hold statistics of the whole file), checked to place every variable where the first layout did,
its records written over the staging file, truncated to its end, flushed and renamed over the
target. A file that is not committed is removed (:meth:`RegionFile.discard`) and the target is
not touched; every row must have been written before a commit.
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tailglide.io.atomic import OutputSet, _remove, _staging_name, fsync_dir, output_error
from tailglide.io.netcdf_plain import global_attributes, is_plain, write_layout

__all__ = ["RegionFile", "save_plain", "writable_by_region"]


class _RecordingFile(io.RawIOBase):
    """A file object for h5py that keeps what is written as (offset, bytes) records, not a buffer."""

    def __init__(self) -> None:
        super().__init__()
        self.records: list[tuple[int, bytes]] = []
        self.pos = self.size = 0

    def readable(self) -> bool:
        return True

    def writable(self) -> bool:
        return True

    def seekable(self) -> bool:
        return True

    def seek(self, offset: int, whence: int = io.SEEK_SET) -> int:
        self.pos = {io.SEEK_SET: 0, io.SEEK_CUR: self.pos, io.SEEK_END: self.size}[whence] + offset
        return self.pos

    def tell(self) -> int:
        return self.pos

    def write(self, data) -> int:
        data = bytes(data)
        self.records.append((self.pos, data))
        self.pos += len(data)
        self.size = max(self.size, self.pos)
        return len(data)

    def readinto(self, buffer) -> int:
        n = max(0, min(len(buffer), self.size - self.pos))
        out = bytearray(n)  # never-written bytes read as zeros, as in a sparse file
        for offset, data in self.records:  # in write order: the last write of a byte wins
            lo, hi = max(offset, self.pos), min(offset + len(data), self.pos + n)
            if lo < hi:
                out[lo - self.pos:hi - self.pos] = data[lo - offset:hi - offset]
        buffer[:n] = out
        self.pos += n
        return n

    def truncate(self, size: int | None = None) -> int:
        self.size = self.pos if size is None else int(size)
        return self.size


@dataclass(frozen=True)
class _Layout:
    records: list            # (offset, bytes) that HDF5 wrote: metadata and coordinate values
    size: int                # the file's end
    places: dict             # variable -> (offset, shape, dtype)


def _lay_out(template, sizes: dict, coords: dict, attrs: dict) -> _Layout:
    import h5py

    target = _RecordingFile()
    with h5py.File(target, "w", track_order=True) as f:
        made = write_layout(f, template, sizes=sizes, coords=coords)
        places = {name: (d.id.get_offset(), d.shape, d.dtype) for name, d in made.items()
                  if name not in template.dims}
        f.attrs.update(global_attributes(attrs))
    for name, (offset, shape, dtype) in places.items():
        if offset is None:  # no data (a dimension of length 0): HDF5 allocated nothing
            continue
        end = offset + int(np.prod(shape)) * dtype.itemsize
        if any(o < end and offset < o + len(b) for o, b in target.records):  # cannot happen: HDF5 allocated it
            raise RuntimeError(f"variable {name}: metadata written inside its data")
    return _Layout(target.records, target.size, places)


def writable_by_region(ds) -> bool:
    """Whether :class:`RegionFile` takes ``ds`` as its template: plain, no 0-d variables."""
    return is_plain(ds) and all(var.ndim for var in ds.data_vars.values())


class RegionFile:
    """``path`` (NetCDF-4) laid out like ``template`` at the dimension lengths ``sizes``, written by
    region with :meth:`write` and put in place by :meth:`commit`.

    ``template`` is a plain Dataset (:func:`tailglide.io.netcdf_plain.is_plain`) with every variable
    of the file, its dtype and attributes, its dimensions in order (e.g. one chunk of a campaign);
    ``coords`` the coordinate values of the dimensions whose length ``sizes`` changes. Raises
    :class:`~tailglide.errors.OutputError` for an ``OSError`` of the disk."""

    def __init__(self, path, template, sizes: dict, coords: dict, attrs: dict) -> None:
        if not writable_by_region(template):
            raise ValueError("template: allowed: a plain numeric Dataset (see tailglide.io.netcdf_plain) "
                             "whose variables have at least one dimension")
        for dim, n in sizes.items():
            if dim not in template.dims or np.shape(coords.get(dim)) != (n,):
                raise ValueError(f"sizes[{dim!r}] = {n!r}: allowed: a dimension of the template with its "
                                 f"{n} coordinate values in coords")
        self.path = Path(path)
        self._template, self._sizes, self._coords = template, dict(sizes), dict(coords)
        self._attrs = attrs
        self._layout = _lay_out(template, self._sizes, self._coords, attrs)
        self._written = {name: np.zeros(shape[0], dtype=bool)
                         for name, (_, shape, _) in self._layout.places.items()}
        self._tmp = _staging_name(self.path)
        self._dirs = OutputSet()  # the missing folders of path, made now, removed again by discard
        try:
            self._dirs._parent(self.path)
            self._fd: int | None = os.open(self._tmp, os.O_RDWR | os.O_CREAT | os.O_EXCL
                                           | getattr(os, "O_CLOEXEC", 0), 0o666)
        except OSError as exc:
            self._dirs.discard()
            raise output_error(exc, self.path) from None

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(self._layout.places)

    def complete(self) -> bool:
        """Whether every row of every variable has been written."""
        return all(w.all() for w in self._written.values())

    def write(self, name: str, start: int, rows) -> None:
        """Rows ``start..start + len(rows)`` (along the first dimension) of variable ``name``."""
        offset, shape, dtype = self._layout.places[name]
        rows = np.asarray(rows)
        if rows.dtype != dtype or rows.shape[1:] != shape[1:] or not 0 <= start <= start + len(rows) <= shape[0]:
            raise ValueError(f"{name}: rows {rows.dtype} {rows.shape} at {start}: allowed: {dtype} rows of "
                             f"shape {shape[1:]} within the {shape[0]} of the file")
        if rows.size:
            row_bytes = int(np.prod(shape[1:], dtype=np.int64)) * dtype.itemsize
            self._pwrite(np.ascontiguousarray(rows), offset + start * row_bytes)
        self._written[name][start:start + len(rows)] = True

    def _pwrite(self, data, offset: int) -> None:
        if self._fd is None:
            raise ValueError(f"{self.path}: already committed or discarded")
        view = memoryview(data).cast("B")
        try:
            while view:
                n = os.pwrite(self._fd, view, offset)
                view, offset = view[n:], offset + n
        except OSError as exc:
            self.discard()
            raise output_error(exc, self.path) from None

    def commit(self, attrs: dict) -> Path:
        """Write the layout with the global ``attrs``, flush, and rename over the target."""
        missing = [name for name, w in self._written.items() if not w.all()]
        if missing:
            raise ValueError(f"{self.path}: rows of {', '.join(missing)} not written: a file by region is committed "
                             "only when complete")
        # the same attributes object as the layout's (a whole file, save_plain): that layout is final
        final = self._layout if attrs is self._attrs else _lay_out(self._template, self._sizes, self._coords, attrs)
        if final.places != self._layout.places:  # cannot happen: the attributes come after every variable
            raise RuntimeError(f"{self.path}: the variables moved when the attributes were written")
        for offset, data in final.records:
            self._pwrite(data, offset)
        fd, self._fd = self._fd, None
        try:
            try:
                os.ftruncate(fd, final.size)
                os.fsync(fd)
            finally:
                os.close(fd)
            os.replace(self._tmp, self.path)
            fsync_dir(self.path.parent)
        except OSError as exc:
            _remove(self._tmp)
            self._dirs.discard()
            raise output_error(exc, self.path) from None
        return self.path

    def discard(self) -> None:
        """Remove the staging file; the target is not touched."""
        fd, self._fd = self._fd, None
        if fd is not None:
            os.close(fd)
            _remove(self._tmp)
            self._dirs.discard()

    def __enter__(self) -> "RegionFile":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self._fd is not None:
            self.discard()



def save_plain(ds, path) -> Path:
    """``ds`` to ``path``, atomically and durably; a plain one (:func:`writable_by_region`) with each
    variable written from its own array (no serialised copy of the file in memory: the bytes of
    :func:`tailglide.io.netcdf_plain.plain_netcdf_bytes` with one copy of the data fewer), any other
    through :func:`tailglide.io.files.save_netcdf`."""
    if not writable_by_region(ds):
        from tailglide.io.files import save_netcdf

        return save_netcdf(ds, path)
    with RegionFile(path, ds, {}, {}, ds.attrs) as f:
        for name in f.variables:
            f.write(name, 0, ds[name].values)
        return f.commit(ds.attrs)

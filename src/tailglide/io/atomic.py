"""Durable, atomic writes of files, folders and sets of files: the one mechanism under every writer.

Every file is staged under a unique temporary name in its target directory
(``.NAME.<random>.part``, created with ``O_EXCL`` and mode 0o666, so the umask decides the
permissions like for any ordinary file), written with plain ``os.write``, flushed to disk
(``fsync``), renamed over the target and the directory is flushed (``fsync`` of the directory),
so after a crash the target is either the previous file or the complete new one. A folder (a
polyMesh directory) is staged the same way as a whole and renamed into place.

:class:`OutputSet` writes several files as one result set: all are staged first, then all are
renamed; if any staging fails (a full disk, a serialisation error) every staged file is removed and
no target is touched, so a result set is complete or absent.

An ``OSError`` while writing becomes :class:`~tailglide.errors.OutputError` (also an ``OSError``)
with one line naming the directory and the file, e.g. ``no space left on device on /data/out while
writing trajectory.png``.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import secrets
import shutil
from pathlib import Path
from typing import Callable, Iterator

from tailglide.errors import OutputError

__all__ = ["OutputSet", "atomic_dir", "atomic_path", "fsync_dir", "remove_stale_staging", "save_bytes", "save_folder",
           "save_text", "write_atomic"]


def output_error(exc: OSError, target: str | Path) -> OutputError:
    """The one-line :class:`OutputError` for ``exc`` raised while writing ``target``."""
    if isinstance(exc, OutputError):
        return exc
    target = Path(target)
    reason = exc.strerror or (str(exc.args[0]) if exc.args else "") or type(exc).__name__
    out = OutputError(f"{reason[:1].lower()}{reason[1:]} on {target.parent} while writing {target.name}")
    out.errno = exc.errno
    return out


def fsync_dir(directory: str | Path) -> None:
    """Flush a directory's entries (a rename in it) to disk; no-op where directories cannot be synced."""
    try:
        fd = os.open(directory, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:  # pragma: no cover - platforms that cannot open directories
        return
    try:
        os.fsync(fd)
    except OSError as exc:  # pragma: no cover - filesystems without directory fsync
        if exc.errno not in (errno.EINVAL, errno.ENOTSUP, errno.EBADF):
            raise
    finally:
        os.close(fd)


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _staging_name(path: Path, suffix: str = ".part") -> Path:
    return path.with_name(f".{path.name}.{secrets.token_hex(6)}{suffix}")


def remove_stale_staging(directory: str | Path, name: str) -> list[Path]:
    """Remove the staging files that a killed process left in ``directory`` for targets whose name
    matches the regular expression ``name`` (``.NAME.<12 hex>.part``, see the module's docstring);
    returns them. Only for targets that no other process writes now."""
    stale = [p for p in Path(directory).glob(".*.part") if re.fullmatch(rf"\.(?:{name})\.[0-9a-f]{{12}}\.part", p.name)]
    for p in stale:
        _remove(p)
    return stale


def _write_all(fd: int, data) -> None:
    view = memoryview(data).cast("B")
    while view:
        n = os.write(fd, view)
        view = view[n:]


def _remove(path: Path) -> None:
    with contextlib.suppress(OSError):
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        else:
            path.unlink()


class OutputSet:
    """Files (and folders) written as one set: staged beside their targets, renamed together.

    Use as a context manager; on a normal exit every staged file is renamed into place
    (:meth:`commit`), on an exception every staged file is removed and no target is changed
    (:meth:`discard`)::

        with OutputSet() as out:
            out.netcdf(d / "trajectory.nc", ds)
            out.csv(d / "trajectory.csv", ds)
            out.figure(d / "trajectory.png", fig, dpi=110)
        out.paths  # the targets, in the order given

    Each ``add`` method serialises in memory first and then stages the bytes, so a full disk or
    a failing serialiser is an ordinary exception before any target is touched. Raises
    :class:`~tailglide.errors.OutputError` for an ``OSError`` while writing.
    """

    def __init__(self) -> None:
        self._staged: list[tuple[Path, Path]] = []  # (staging path, target)
        self._made_dirs: list[Path] = []
        self.paths: list[Path] = []

    # -- staging ---------------------------------------------------------------------------------
    def _parent(self, path: Path) -> None:
        missing = []
        parent = path.parent
        while not parent.exists() and parent != parent.parent:
            missing.append(parent)
            parent = parent.parent
        for d in reversed(missing):
            try:
                d.mkdir()
            except FileExistsError:
                continue
            self._made_dirs.append(d)

    def _stage(self, path, stage: Callable[[Path], None], suffix: str = ".part") -> Path:
        path = Path(path)
        if any(t == path for _, t in self._staged):
            raise ValueError(f"{path}: given twice in one output set")
        tmp = _staging_name(path, suffix)
        try:
            self._parent(path)
            stage(tmp)
        except OSError as exc:
            _remove(tmp)
            raise output_error(exc, path) from None
        except BaseException:
            _remove(tmp)
            raise
        self._staged.append((tmp, path))
        return path

    def bytes(self, path, data) -> Path:
        """Stage ``data`` (bytes-like) as ``path``."""
        def stage(tmp: Path) -> None:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666)
            try:
                _write_all(fd, data)
                os.fsync(fd)
            finally:
                os.close(fd)
        return self._stage(path, stage)

    def text(self, path, text: str, encoding: str = "utf-8") -> Path:
        """Stage ``text`` as ``path`` (``\\n`` line ends)."""
        return self.bytes(path, text.encode(encoding))

    def netcdf(self, path, ds, **kwargs) -> Path:
        """Stage ``ds`` as NetCDF-4 (h5netcdf, serialised in memory); ``kwargs`` go to ``to_netcdf``."""
        from tailglide.io.netcdf import netcdf_bytes

        return self.bytes(path, netcdf_bytes(ds, **kwargs))

    def csv(self, path, ds, dim: str = "time") -> Path:
        """Stage the variables of ``ds`` along ``dim`` as CSV columns ``name [units]``."""
        from tailglide.io.text import csv_text

        return self.text(path, csv_text(ds, dim))

    def figure(self, path, fig, **kwargs) -> Path:
        """Stage a matplotlib figure (format from the suffix of ``path``, PNG without one)."""
        import io

        buf = io.BytesIO()
        fig.savefig(buf, format=Path(path).suffix.lstrip(".") or "png", **kwargs)
        return self.bytes(path, buf.getbuffer())

    def file(self, path, writer: Callable[[Path], None]) -> Path:
        """Stage what ``writer(tmp_path)`` writes to a new file (for tools that need a path)."""
        def stage(tmp: Path) -> None:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666))
            writer(tmp)
            _fsync_file(tmp)
        return self._stage(path, stage)

    def folder(self, path, writer: Callable[[Path], None]) -> Path:
        """Stage a folder: ``writer(tmp_dir)`` fills an empty staging folder, renamed to ``path``
        as a whole (an existing ``path`` is replaced)."""
        def stage(tmp: Path) -> None:
            tmp.mkdir(mode=0o777)
            writer(tmp)
            for root, _dirs, files in os.walk(tmp):
                for name in files:
                    _fsync_file(Path(root) / name)
                fsync_dir(root)
        return self._stage(path, stage, ".partdir")

    # -- committing ------------------------------------------------------------------------------
    def commit(self) -> list[Path]:
        """Rename every staged file into place and flush the directories; returns the targets."""
        staged, self._staged = self._staged, []
        dirs: dict[Path, None] = {}
        path = staged[0][1] if staged else Path(".")
        try:
            while staged:
                tmp, path = staged[0]
                if tmp.is_dir():
                    _replace_dir(tmp, path)
                else:
                    os.replace(tmp, path)
                staged.pop(0)
                self.paths.append(path)
                dirs[path.parent] = None
            for d in dirs:
                fsync_dir(d)
        except OSError as exc:
            for tmp, _ in staged:
                _remove(tmp)
            raise output_error(exc, path) from None
        self._made_dirs = []
        return list(self.paths)

    def discard(self) -> None:
        """Remove every staged file (and the folders this set created, when empty)."""
        for tmp, _ in self._staged:
            _remove(tmp)
        self._staged = []
        for d in reversed(self._made_dirs):
            with contextlib.suppress(OSError):
                d.rmdir()
        self._made_dirs = []

    def __enter__(self) -> "OutputSet":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.discard()


def _replace_dir(tmp: Path, path: Path) -> None:
    """Rename folder ``tmp`` to ``path``; an existing ``path`` is moved aside first, then removed."""
    old = None
    if path.is_symlink() or path.is_file():
        path.unlink()
    elif path.exists():
        old = _staging_name(path, ".old")
        os.replace(path, old)
    try:
        os.replace(tmp, path)
    except OSError:
        if old is not None:
            os.replace(old, path)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def save_bytes(path, data) -> Path:
    """Write ``data`` to ``path`` atomically and durably."""
    with OutputSet() as out:
        out.bytes(path, data)
    return Path(path)


def save_text(path, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically and durably."""
    with OutputSet() as out:
        out.text(path, text, encoding)
    return Path(path)


def save_folder(path, files: dict) -> Path:
    """Write folder ``path`` holding ``files`` (``{name: bytes}``) as a whole: staged, flushed and
    renamed into place (an existing folder is replaced)."""
    def fill(tmp: Path) -> None:
        for name, data in files.items():
            if Path(name).name != name or name in ("", ".", ".."):
                raise ValueError(f"{name!r}: allowed: a plain file name")
            fd = os.open(tmp / name, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666)
            try:
                _write_all(fd, data)
            finally:
                os.close(fd)

    with OutputSet() as out:
        out.folder(path, fill)
    return Path(path)


def write_atomic(path, writer: Callable[[Path], None]) -> Path:
    """Call ``writer(tmp_path)`` on a new staging file and move the result to ``path``."""
    with OutputSet() as out:
        out.file(path, writer)
    return Path(path)


@contextlib.contextmanager
def atomic_path(path) -> Iterator[Path]:
    """Yield a new staging file beside ``path``; on success it is flushed and renamed to ``path``."""
    path = Path(path)
    out = OutputSet()
    tmp = _staging_name(path)
    try:
        out._parent(path)
        os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666))
    except OSError as exc:
        out.discard()
        raise output_error(exc, path) from None
    try:
        yield tmp
        _fsync_file(tmp)
    except OSError as exc:
        _remove(tmp)
        out.discard()
        raise output_error(exc, path) from None
    except BaseException:
        _remove(tmp)
        out.discard()
        raise
    out._staged.append((tmp, path))
    out.commit()


@contextlib.contextmanager
def atomic_dir(path) -> Iterator[Path]:
    """Yield an empty staging folder beside ``path``; on success it replaces ``path`` as a whole."""
    holder: list[Path] = []
    out = OutputSet()
    try:
        out.folder(path, holder.append)
    except BaseException:
        out.discard()
        raise
    tmp = out._staged[0][0]
    try:
        yield tmp
        for root, _dirs, files in os.walk(tmp):
            for name in files:
                _fsync_file(Path(root) / name)
            fsync_dir(root)
    except OSError as exc:
        out.discard()
        raise output_error(exc, path) from None
    except BaseException:
        out.discard()
        raise
    out.commit()

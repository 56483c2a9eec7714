"""Fields of a finished case: the internal field of ``U`` at the last written iteration, read by a
small reader of OpenFOAM's ASCII field format (cases are written with ``writeFormat ascii``), and
the cell centres from ``postProcess -func writeCellCentres``. The maps are drawn by
:func:`tailglide.plots.cfd.velocity_map`.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from tailglide.cfd import foam
from tailglide.errors import AeroDataError


def latest_time_dir(case_dir: str | Path) -> Path:
    """The newest time folder other than ``0`` (fields of the converged iteration)."""
    times = []
    for child in Path(case_dir).iterdir():
        try:
            value = float(child.name)
        except ValueError:
            continue
        if child.is_dir() and value > 0 and (child / "U").exists():
            times.append((value, child))
    if not times:
        raise AeroDataError(f"{case_dir}: no written time folder with U (was the case run and, in parallel, "
                            "reconstructed?)")
    return max(times)[1]


def read_internal_field(path: str | Path) -> np.ndarray:
    """The internal field of an ASCII OpenFOAM field file: (n,) scalars or (n, 3) vectors.

    A ``uniform`` value is returned as one row. Raises :class:`AeroDataError` for binary files.
    """
    text = Path(path).read_text(errors="replace")
    if re.search(r"format\s+binary;", text):
        raise AeroDataError(f"{path}: binary field; allowed: writeFormat ascii")
    match = re.search(r"internalField\s+(uniform|nonuniform)\s+", text)
    if match is None:
        raise AeroDataError(f"{path}: no internalField")
    rest = text[match.end():]
    if match.group(1) == "uniform":
        value = rest.split(";", 1)[0].strip().strip("()")
        return np.array([[float(v) for v in value.split()]])
    head = re.match(r"List<(scalar|vector)>\s*(\d+)\s*\(", rest)
    if head is None:
        raise AeroDataError(f"{path}: unexpected internalField list header")
    kind, n = head.group(1), int(head.group(2))
    body = rest[head.end():]
    end = body.find(";")
    numbers = np.array(body[:end].replace("(", " ").replace(")", " ").split(), dtype=float)
    if kind == "vector":
        values = numbers[: 3 * n].reshape(n, 3)
    else:
        values = numbers[:n]
    if values.shape[0] != n:
        raise AeroDataError(f"{path}: expected {n} values, found {values.shape[0]}")
    return values


def cell_centres(case_dir: str | Path, time_dir: Path) -> np.ndarray:
    """Cell centres (n, 3): written by ``postProcess -func writeCellCentres`` on first use."""
    path = time_dir / "C"
    if not path.exists():
        foam.run_tool(["postProcess", "-func", "writeCellCentres", "-time", time_dir.name], Path(case_dir),
                      "log.writeCellCentres", timeout_s=600)
    return read_internal_field(path)


def read_surface_raw(case_dir: str | Path, field: str, surface: str) -> tuple[np.ndarray, np.ndarray]:
    """``(points (n, 3) [m], values (n,) or (n, 3))`` of a ``surfaces`` function object's raw
    output ``postProcessing/surfaces/<latest time>/<field>_<surface>.raw`` (face centres)."""
    root = Path(case_dir) / "postProcessing" / "surfaces"
    times = sorted((float(p.name), p) for p in root.iterdir() if p.is_dir() and _is_float(p.name)) \
        if root.is_dir() else []
    for _, tdir in reversed(times):
        path = tdir / f"{field}_{surface}.raw"
        if path.is_file():
            data = np.loadtxt(path, comments="#", ndmin=2)
            if data.shape[1] not in (4, 6):
                raise AeroDataError(f"{path}: {data.shape[1]} columns; allowed: x y z and 1 or 3 values")
            values = data[:, 3] if data.shape[1] == 4 else data[:, 3:6]
            return data[:, :3], values
    raise AeroDataError(f"{case_dir}: no {field}_{surface}.raw under postProcessing/surfaces (the 3-D cases write "
                        "it at their last iteration)")


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True

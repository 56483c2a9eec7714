"""Reading OpenFOAM's force output and writing CFD results in the simulator's table format.

Coefficients of one case (:class:`CaseResult`) are the means over the convergence window of the
``forceCoeffs`` output: per element on its own 2-D slab (A = c t, chord c) and their total on the
same area. ``Cm`` is nose-up positive about the tail reference point (``pitchAxis (0 0 -1)``: the
mesh's z axis points out of the x-y plane, so a nose-up moment is negative about +z).

**From per-unit-span 2-D data to the simulator's convention.** The simulator's tables are of the
whole tail on S = b c and chord c. For a 2-D slab of thickness t, each element's coefficient is
F_i / (q c t); the total on the same area is F / (q c t) = sum of the element coefficients. A slab
of span b carries F b / t, and on S = b c that is the same number: so the CSV's total, flown as
it is, is the tail of span b in 2-D flow (no tip losses, no side-plate friction) - the built-in
model's ``span_model = "2d"`` counterpart.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from tailglide.io import save_text

_COEFFS = ("Cl", "Cd", "CmPitch")


def _data_files(case_dir: Path, name: str, candidates: tuple[str, ...]) -> list[Path]:
    """The output files of a function object, one per start time (a resumed run adds one), oldest first."""
    root = Path(case_dir) / "postProcessing" / name
    if not root.is_dir():
        return []
    out = []
    for start in sorted(root.iterdir(), key=lambda p: float(p.name) if _is_number(p.name) else -1.0):
        for cand in candidates:
            if (start / cand).exists():
                out.append(start / cand)
                break
    return out


def _data_file(case_dir: Path, name: str, candidates: tuple[str, ...]) -> Path | None:
    files = _data_files(case_dir, name, candidates)
    return files[0] if files else None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def read_coefficients(case_dir: str | Path, name: str) -> dict | None:
    """Histories of a ``forceCoeffs`` object: ``iteration``, ``Cl``, ``Cd``, ``CmPitch`` arrays.

    Reads ``postProcessing/<name>/<start>/coefficient.dat`` (v1912; ``forceCoeffs.dat`` in older
    versions); columns are found by the header. A partly written last line is skipped. Returns None
    when the file does not exist yet.
    """
    paths = _data_files(Path(case_dir), name, ("coefficient.dat", "forceCoeffs.dat"))
    if not paths:
        return None
    header, rows = None, []
    for path in paths:  # a resumed run: a later start replaces the iterations from its start on
        file_header, file_rows = None, []
        for line in path.read_text(errors="replace").splitlines():
            if line.startswith("#"):
                cols = line[1:].split()
                if cols and cols[0] == "Time":
                    file_header = cols
                continue
            parts = line.split()
            if file_header is None or len(parts) != len(file_header):
                continue
            try:
                file_rows.append([float(v) for v in parts])
            except ValueError:
                continue
        if file_header is None or (header is not None and file_header != header):
            continue
        header = file_header
        if file_rows:
            rows = [r for r in rows if r[0] < file_rows[0][0]] + file_rows
    if header is None:
        return None
    data = np.array(rows, dtype=float).reshape(-1, len(header))
    out = {"iteration": data[:, 0]}
    for key in _COEFFS:
        out[key] = data[:, header.index(key)] if key in header else np.full(len(data), np.nan)
    return out


def read_moments(case_dir: str | Path, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """``(iteration, total force (n, 3), total moment (n, 3))`` of a ``forces`` object [N, N m]."""
    f_path = _data_file(Path(case_dir), name, ("force.dat",))
    m_path = _data_file(Path(case_dir), name, ("moment.dat",))
    if f_path is None or m_path is None:
        return None

    def parse(path: Path):
        it, vec = [], []
        for line in path.read_text().splitlines():
            if line.startswith("#") or not line.strip():
                continue
            nums = line.replace("(", " ").replace(")", " ").split()
            if len(nums) >= 4:
                it.append(float(nums[0]))
                vec.append([float(v) for v in nums[1:4]])
        return np.array(it), np.array(vec).reshape(-1, 3)

    it, force = parse(f_path)
    it_m, moment = parse(m_path)
    n = min(len(it), len(it_m))
    return it[:n], force[:n], moment[:n]


def read_yplus(case_dir: str | Path) -> dict:
    """Last y+ statistics per wall patch: ``{patch: {"min", "max", "mean"}}`` (may be empty)."""
    path = _data_file(Path(case_dir), "yPlus", ("yPlus.dat",))
    out: dict = {}
    if path is None:
        return out
    for line in path.read_text().splitlines():
        parts = line.split()
        if line.startswith("#") or len(parts) != 5:
            continue
        try:
            out[parts[1]] = {"min": float(parts[2]), "max": float(parts[3]), "mean": float(parts[4])}
        except ValueError:
            continue
    return out


_RESIDUAL = re.compile(r"Solving for (\w+), Initial residual = ([-+0-9.eE]+)")


def last_residuals(log_path: str | Path) -> dict[str, float]:
    """Initial residuals of the last complete iteration in a ``simpleFoam`` log (``{}`` if none);
    only the log's last 64 kB are read."""
    path = Path(log_path)
    try:
        with open(path, "rb") as fh:
            fh.seek(0, 2)
            size = fh.tell()
            fh.seek(max(0, size - 65536))
            text = fh.read().decode(errors="replace")
    except OSError:
        return {}
    blocks = _TIME.split(text)
    for block in reversed(blocks[1:-1] if len(blocks) > 2 else blocks[1:]):
        found = _RESIDUAL.findall(block)
        if found:
            out: dict[str, float] = {}
            for name, value in found:
                out.setdefault(name, float(value))
            return out
    return {}


_TIME = re.compile(r"^Time = ", re.MULTILINE)
_BOUNDING = re.compile(r"^bounding (\w+),", re.MULTILINE)


def bounded_iterations(log_text: str) -> dict[str, int]:
    """Per field, the number of solver iterations whose log block reports ``bounding <field>``
    (OpenFOAM clips a negative k or omega and says so once per iteration and field).

    Parameters
    ----------
    log_text : str
        The ``simpleFoam`` log (``Time = N`` opens each iteration's block).

    Returns
    -------
    dict
        ``{"k": 403, "omega": 7}``; fields never bounded are absent.
    """
    counts: dict[str, int] = {}
    for block in _TIME.split(log_text)[1:]:
        for name in set(_BOUNDING.findall(block)):
            counts[name] = counts.get(name, 0) + 1
    return dict(sorted(counts.items()))


@dataclass
class CaseResult:
    """One angle of attack. ``CL, CD, Cm`` are the total on c t (NaN unless ``status`` is
    ``"converged"``); ``elements`` maps an element name to its own ``{"CL", "CD", "Cm"}``."""

    alpha_deg: float
    status: str
    message: str
    iterations: int
    CL: float = math.nan
    CD: float = math.nan
    Cm: float = math.nan
    elements: dict = field(default_factory=dict)
    spread: dict = field(default_factory=dict)
    y_plus: dict = field(default_factory=dict)
    wall_time_s: float = math.nan
    reynolds: float = math.nan
    case_dir: str = ""
    bounded: dict = field(default_factory=dict)
    """Iterations in which the solver had to bound a turbulence field (negative k or omega clipped),
    per field: ``{"k": 403, "omega": 7}`` (:func:`bounded_iterations`)."""

    @property
    def ok(self) -> bool:
        return self.status == "converged"

    def to_json(self, path: str | Path) -> Path:
        data = json.dumps(asdict(self), indent=2, default=float, allow_nan=True)
        return save_text(path, data + "\n")

    @classmethod
    def from_json(cls, path: str | Path) -> "CaseResult":
        return cls(**json.loads(Path(path).read_text()))


def window_means(case_dir: str | Path, names: dict[str, str], window: int) -> tuple[dict, dict]:
    """Means and absolute spreads over the last ``window`` iterations, per forceCoeffs object.

    ``names`` maps a label (``"total"``, an element) to the function-object name.
    """
    means, spreads = {}, {}
    for label, name in names.items():
        hist = read_coefficients(case_dir, name)
        if hist is None or not len(hist["iteration"]):
            raise FileNotFoundError(f"{case_dir}: no output of {name}")
        w = slice(-min(window, len(hist["iteration"])), None)
        means[label] = {"CL": float(np.mean(hist["Cl"][w])), "CD": float(np.mean(hist["Cd"][w])),
                        "Cm": float(np.mean(hist["CmPitch"][w]))}
        spreads[label] = {"CL": float(np.ptp(hist["Cl"][w])), "CD": float(np.ptp(hist["Cd"][w]))}
    return means, spreads


def write_table_csv(results: list[CaseResult], path: str | Path, *, source: str, chord_m: float,
                    slab_m: float, moment_reference_m=(0.0, 0.0), dimension: int = 2,
                    span_m: float | None = None) -> Path:
    """The converged points as a table the simulator loads (``alpha_deg, CL, CD, Cm``).

    Failed points are left out and listed in a comment. Coefficients: total of the elements per
    unit span on the chord (see the module docstring for the S = b c reading); for
    ``dimension = 3`` the full tail of span ``span_m`` (both sections and both plates) on S = b c.
    """
    good = sorted((r for r in results if r.ok), key=lambda r: r.alpha_deg)
    bad = [r for r in results if not r.ok]
    x, z = (float(v) for v in moment_reference_m)
    if dimension == 3:
        meaning = (f"# coefficients: the whole tail (both sections, both side plates) of span b = {span_m!r} m on "
                   f"S = b c (the half model's forces on S / 2)")
    else:
        meaning = (f"# coefficients: total of all elements per unit span, on the chord c = {chord_m!r} m and the slab "
                   f"c * t (t = {slab_m!r} m); read on S = b c they are the tail of span b in 2-D flow")
    lines = [f"# aerodynamic table from {dimension}-D RANS (tailglide.cfd: OpenFOAM simpleFoam, k-omega SST)",
             f"# source: {' '.join(source.split())}",
             meaning,
             f"# reference values (not read from CSV, pass them to load_table): reference_chord_m = {chord_m!r}, "
             f"moment_reference_m = ({x!r}, {z!r}); Cm nose-up positive",
             *(f"# left out: alpha_deg = {r.alpha_deg:g}: {r.status}: {' '.join(r.message.split())}" for r in bad),
             "alpha_deg,CL,CD,Cm"]
    lines += [",".join(repr(float(v)) for v in (r.alpha_deg, r.CL, r.CD, r.Cm)) for r in good]
    text = "\n".join(lines) + "\n"
    return save_text(path, text)


def write_points_csv(results: list[CaseResult], path: str | Path) -> Path:
    """Every point (failed ones too) with status, per-element coefficients, y+ and run time."""
    names = sorted({n for r in results for n in r.elements})
    head = ["alpha_deg", "status", "iterations", "CL", "CD", "Cm"]
    head += [f"{k}_{n}" for n in names for k in ("CL", "CD", "Cm")]
    head += ["y_plus_max", "y_plus_mean", "wall_time_s", "reynolds"]
    lines = [",".join(head)]
    for r in sorted(results, key=lambda r: r.alpha_deg):
        yp = list(r.y_plus.values())
        cells = [r.alpha_deg, r.status, r.iterations, r.CL, r.CD, r.Cm]
        cells += [r.elements.get(n, {}).get(k, math.nan) for n in names for k in ("CL", "CD", "Cm")]
        cells += [max((v["max"] for v in yp), default=math.nan),
                  float(np.mean([v["mean"] for v in yp])) if yp else math.nan, r.wall_time_s, r.reynolds]
        lines.append(",".join(c if isinstance(c, str) else repr(float(c)) if isinstance(c, float) else str(c)
                              for c in cells))
    text = "\n".join(lines) + "\n"
    return save_text(path, text)

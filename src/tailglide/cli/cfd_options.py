"""What the CFD commands accept: the numeric option ranges and the parsers of their list options
(angles, speed lists, ``lo,hi`` pairs, shape lists), each refusing a bad value with a
:class:`ScenarioError` that names the option, the value and what is allowed."""

from __future__ import annotations

import math

from tailglide.cli.app import Number, count
from tailglide.errors import ScenarioError

MAX_POINTS = 1000  #: most angles (or speeds) one list option may give
FARFIELD = Number(5.0, 1e5, "chords")
PROCS = count(1, 1024)
SPEED = Number(0.0, 340.0, "m/s", low_open=True)
ALTITUDE = Number(0.0, 20000.0, "m")
ITERATIONS = count(2, 10**7)
TOLERANCE = Number(0.0, 1.0, low_open=True, high_open=True)
SEED = Number(0, 2**32 - 1, integer=True)
DIMENSION = Number(2, 3, integer=True)  #: --dimension: 2 (sections in 2-D flow) or 3 (the duct)


def finite_number(item: str, option: str, text: str, allowed: str) -> float:
    """``item`` (one entry of the option's value ``text``) as a finite float."""
    try:
        value = float(item)
    except ValueError:
        value = float("nan")
    if not math.isfinite(value):
        raise ScenarioError(f"{option} = {text!r}: {item.strip()!r} is not a finite number; allowed: {allowed}")
    return value


def angle_list(text: str, option: str = "--alpha", unit: str = "deg") -> list[float]:
    """``"0,2,4"`` or a range ``"0:10:2"`` (start:stop:step, stop included), at most :data:`MAX_POINTS`."""
    text = text.strip()
    allowed = f"finite numbers [{unit}] as 'a,b,c' or start:stop:step with step > 0 and stop >= start"
    if ":" in text:
        parts = [finite_number(p, option, text, allowed) for p in text.split(":")]
        if len(parts) != 3 or parts[2] <= 0 or parts[1] < parts[0]:
            raise ScenarioError(f"{option} = {text!r}: allowed: {allowed}")
        n = int(round((parts[1] - parts[0]) / parts[2]))
        if n + 1 > MAX_POINTS:
            raise ScenarioError(f"{option} = {text!r} gives {n + 1} values; allowed: at most {MAX_POINTS}")
        return [parts[0] + i * parts[2] for i in range(n + 1)]
    values = [finite_number(p, option, text, allowed) for p in text.split(",") if p.strip()]
    if not values or len(values) > MAX_POINTS:
        raise ScenarioError(f"{option} = {text!r} gives {len(values)} values; allowed: 1 to {MAX_POINTS} {allowed}")
    return values


def mesh_level(level: str, dimension: int = 2) -> str:
    """``level``, if it is one of the levels of the ``dimension``'s mesher
    (:data:`tailglide.cfd.mesh.LEVELS` in 2-D, :data:`tailglide.cfd.snappy.LEVELS` in 3-D)."""
    if dimension == 3:
        from tailglide.cfd.snappy import LEVELS
    else:
        from tailglide.cfd.mesh import LEVELS

    if level not in LEVELS:
        scope = " for --dimension 3" if dimension == 3 else ""
        raise ScenarioError(f"--level = {level!r}: allowed{scope}: {', '.join(LEVELS)}")
    return level


def number_pair(text: str, name: str) -> tuple[float, float]:
    """``"lo,hi"`` as two finite floats."""
    allowed = "two finite numbers lo,hi"
    parts = [finite_number(p, name, text, allowed) for p in text.split(",") if p.strip()]
    if len(parts) != 2:
        raise ScenarioError(f"{name} = {text!r}: allowed: {allowed}")
    return parts[0], parts[1]


def shape_list(text: str) -> list[tuple[float, float]]:
    """``"L1,L2;L1,L2"`` [chords] as (L1, L2) pairs."""
    shapes = []
    for item in (s for s in text.split(";") if s.strip()):
        shapes.append(number_pair(item, "--shapes item"))
    if not shapes:
        raise ValueError(f"--shapes {text!r}: allowed: 'L1,L2;L1,L2;...' in chords")
    return shapes

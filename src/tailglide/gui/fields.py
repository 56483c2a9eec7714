"""What a form needs to know about a scenario field, read from the pydantic models themselves:
kind of value, bounds (from the ``Field`` constraints), unit (from the key's suffix), a label and
the field's docstring (for the tooltip). No Qt here.
"""

from __future__ import annotations

import ast
import functools
import inspect
import math
import re
import textwrap
import typing
from dataclasses import dataclass

from pydantic import BaseModel

from tailglide.config.bounds import UNITS, field_bounds, field_type
from tailglide.config.bounds import unit_of as config_unit_of

#: How a unit of :data:`tailglide.config.bounds.UNITS` (the one table of key suffixes) is shown
#: beside a field: typeset, and lengths in chords as "c" (0.389 c, 1 c; not "1 chords").
DISPLAY_UNITS = {"m/s/sqrt(s)": "m/s/√s", "kg m^2": "kg m²", "m/s^2": "m/s²", "chords": "c"}

#: Labels for keys whose name does not read well once the unit is taken off.
LABELS = {
    "l1_c": "L1 (vertical gap)", "l2_c": "L2 (stagger)", "iy_kg_m2": "I_y", "cg_x_m": "cg x", "cg_z_m": "cg z",
    "cmq_per_rad": "Cm_q", "moment_reference_x_m": "Cm reference x", "moment_reference_z_m": "Cm reference z",
    "dt_s": "time step", "t_end_s": "end time", "uav_altitude_m": "UAV altitude", "uav_speed_m_s": "UAV speed",
    "sigma_u_m_s_sqrt_s": "σ_u", "sigma_w_m_s_sqrt_s": "σ_w", "sigma": "σ (relative)", "scale": "σ_ρ scale",
    "gravity_m_s2": "gravity", "airfoil": "NACA airfoil", "span_model": "span model",
    "static_margin_c": "static margin",
    "cl": "CL deviation", "cd": "CD deviation", "cm": "Cm deviation", "density": "density deviation",
    "process_noise": "process noise", "posture_deg": "posture angle", "speed_m_s": "release speed",
    "altitude_m": "release altitude", "flight_path_deg": "flight-path angle",
}

#: Range given to a spin box whose field has no bound on that side.
UNBOUNDED = 1.0e6


@dataclass(frozen=True)
class FieldSpec:
    """One key of a section."""

    name: str
    kind: str  # "float", "int", "bool", "str", "choice", "list" (of numbers) or "model"
    optional: bool  # None allowed (means: the default the physics computes)
    default: object
    minimum: float | None = None
    maximum: float | None = None
    min_exclusive: bool = False
    max_exclusive: bool = False
    choices: tuple = ()
    model: type | None = None
    doc: str = ""

    @property
    def unit(self) -> str:
        return unit_of(self.name)

    @property
    def label(self) -> str:
        if self.name in LABELS:
            return LABELS[self.name]
        base = self.name
        for suffix, _ in UNITS:  # the config's table
            if base.endswith(suffix):
                base = base[: -len(suffix)]
                break
        return base.replace("_", " ")

    def allowed(self) -> str:
        """The bounds in words, e.g. "> 0 and ≤ 10"."""
        parts = []
        if self.minimum is not None:
            parts.append(f"{'>' if self.min_exclusive else '≥'} {self.minimum:g}")
        if self.maximum is not None:
            parts.append(f"{'<' if self.max_exclusive else '≤'} {self.maximum:g}")
        return " and ".join(parts)

    def spin_range(self) -> tuple[float, float]:
        lo = self.minimum if self.minimum is not None else -UNBOUNDED
        hi = self.maximum if self.maximum is not None else UNBOUNDED
        return float(lo), float(min(hi, 2.0**63 - 1))


def unit_of(name: str) -> str:
    """The unit of key ``name`` as the window shows it."""
    unit = config_unit_of(name)
    return DISPLAY_UNITS.get(unit, unit)


def field_specs(model: type[BaseModel]) -> list[FieldSpec]:
    """The fields of ``model`` in declaration order (``base_dir`` left out)."""
    docs = field_docs(model)
    specs = []
    for name, info in model.model_fields.items():
        if name == "base_dir":
            continue
        base, optional, _ = field_type(info)
        spec = dict(name=name, optional=optional, default=info.default, doc=docs.get(name, ""))
        bounds = field_bounds(model, name)
        if bounds is not None:
            if bounds.lower is not None and math.isfinite(bounds.lower):
                spec.update(minimum=bounds.lower, min_exclusive=not bounds.lower_inclusive)
            if bounds.upper is not None and math.isfinite(bounds.upper):
                spec.update(maximum=bounds.upper, max_exclusive=not bounds.upper_inclusive)
        if typing.get_origin(base) is typing.Literal:
            specs.append(FieldSpec(kind="choice", choices=typing.get_args(base), **spec))
        elif typing.get_origin(base) in (list, tuple):
            specs.append(FieldSpec(kind="list", **spec))
        elif isinstance(base, type) and issubclass(base, BaseModel):
            specs.append(FieldSpec(kind="model", model=base, **spec))
        else:
            kind = {float: "float", int: "int", bool: "bool", str: "str"}.get(base, "str")
            specs.append(FieldSpec(kind=kind, **spec))
    return specs


@functools.lru_cache(maxsize=None)
def field_docs(model: type) -> dict[str, str]:
    """Attribute docstrings (a string literal right after a field) of a model class."""
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(model)))
    except (OSError, TypeError, SyntaxError):
        return {}
    body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.ClassDef) else []
    docs = {}
    for node, after in zip(body, body[1:]):
        if (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and isinstance(after, ast.Expr)
                and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str)):
            text = re.sub(r":\w+:`~?([^`]+)`", r"\1", " ".join(after.value.value.split()))  # :func:`x` -> x
            docs[node.target.id] = text.replace("``", "")
    return docs

"""The 3-D simpleFoam case of the half model: what differs from the 2-D case of
:mod:`tailglide.cfd.case` (same flow model, schemes, solvers, freestream and far field).

* Frame: x aft, y span, z up; the freestream at alpha is V (cos alpha, 0, sin alpha).
* Patches: ``farfield`` (freestream conditions as in 2-D), ``symmetry`` (``symmetryPlane``, the
  mid-span plane) and the walls ``upper``, ``lower``, ``plate``.
* Walls with wall functions: ``nutkWallFunction``, ``omegaWallFunction``, ``kqRWallFunction``
  (the first cell in the log layer, y+ ~ 30-100; see :mod:`tailglide.cfd.snappy`).
* Force coefficients on the **full tail**: the half model carries half the lift and drag of the
  whole tail (two half sections of span b / 2, one plate), so the reference area is
  ``Aref = S / 2 = b c / 2``, which makes CL = F_half / (q b c / 2) = F_full / (q b c): the
  coefficients of the full span b on S = b c, the simulator's convention and the paper's Table 4.
  ``lRef = c``; the moment about the reference point (mid-span origin), nose-up positive: about
  +y, ``pitchAxis (0 1 0)`` = liftDir x dragDir. Per element: the same reference values, so the
  elements add up to the total.
* Field output for maps: ``surfaces`` cutting planes (mid-span, near the plate, a cross-flow plane
  behind the tail) and the wall pressure, raw format, at the final write.
"""

from __future__ import annotations

import math
from pathlib import Path

from tailglide.cfd.case import (
    Freestream,
    Numerics,
    _forces,
    _vec,
    check_words,
    write_case_files,
)
from tailglide.geometry import DuctedTail


def velocity3d(fs: Freestream, beta_deg: float = 0.0) -> tuple[float, float, float]:
    """V (cos alpha cos beta, -sin beta, sin alpha cos beta): beta > 0 with the wind from the right
    (+y), the convention of :mod:`tailglide.aero.lateral`."""
    a, b = math.radians(fs.alpha_deg), math.radians(beta_deg)
    return (fs.speed_m_s * math.cos(a) * math.cos(b), -fs.speed_m_s * math.sin(b) + 0.0,  # no "-0" in files
            fs.speed_m_s * math.sin(a) * math.cos(b))


def lift_dir3d(fs: Freestream) -> tuple[float, float, float]:
    a = math.radians(fs.alpha_deg)
    return (-math.sin(a), 0.0, math.cos(a))


def drag_dir3d(fs: Freestream, beta_deg: float = 0.0) -> tuple[float, float, float]:
    """Along the freestream (wind axes); lift stays normal to it in the x-z plane."""
    return tuple(v / fs.speed_m_s for v in velocity3d(fs, beta_deg))


#: Moments about the tail reference point, the origin of the 3-D case (CofR of the force objects).
ORIGIN = (0.0, 0.0)


def _coeffs(name: str, patches: list[str], fs: Freestream, area_m2: float, beta_deg: float = 0.0) -> str:
    extra = f"""        liftDir         {_vec(lift_dir3d(fs))};
        dragDir         {_vec(drag_dir3d(fs, beta_deg))};
        pitchAxis       (0 1 0);
        magUInf         {fs.speed_m_s:.10g};
        lRef            {fs.chord_m:.10g};
        Aref            {area_m2:.10g};
"""
    return _forces(name, patches, fs, ORIGIN, extra, kind="forceCoeffs")


def field_planes(tail: DuctedTail) -> dict[str, tuple[tuple, tuple]]:
    """Cutting planes (point, normal) [m]: mid-span (just off the symmetry plane), 0.1 c inside
    the plate, and a cross-flow plane half a chord behind the rearmost trailing edge."""
    c, b = tail.chord_m, tail.span_m
    x_te = float(max(tail.leading_edges_m()[:, 0])) + c
    return {"midspan": ((0.0, 1e-3 * c, 0.0), (0, 1, 0)), "nearplate": ((0.0, 0.5 * b - 0.1 * c, 0.0), (0, 1, 0)),
            "crossflow": ((x_te + 0.5 * c, 0.0, 0.0), (1, 0, 0))}


def function_objects3d(walls: list[str], fs: Freestream, tail: DuctedTail, *, beta_deg: float = 0.0,
                       full: bool = False) -> str:
    """forceCoeffs per wall and total (on S / 2, see the module docstring; the full model on S),
    forces, y+, fields."""
    area = (1.0 if full else 0.5) * tail.span_m * tail.chord_m
    text = "".join(_coeffs(f"coeffs_{w}", [w], fs, area, beta_deg) for w in walls)
    text += _coeffs("coeffs_total", walls, fs, area, beta_deg)
    text += "".join(_forces(f"forces_{w}", [w], fs, ORIGIN) for w in walls)
    planes = "".join(f"""            {name}
            {{
                type            cuttingPlane;
                planeType       pointAndNormal;
                pointAndNormalDict {{ point {_vec(p)}; normal {_vec(n)}; }}
                interpolate     false;
            }}
""" for name, (p, n) in field_planes(tail).items())
    text += f"""    yPlus
    {{
        type            yPlus;
        libs            ("libfieldFunctionObjects.so");
        writeControl    writeTime;
        log             false;
    }}
    surfaces
    {{
        type            surfaces;
        libs            ("libsampling.so");
        writeControl    writeTime;
        surfaceFormat   raw;
        fields          (p U);
        interpolationScheme cellPoint;
        surfaces
        {{
{planes}            walls
            {{
                type            patch;
                patches         ({' '.join(walls)});
                interpolate     false;
            }}
        }}
    }}
"""
    return text


def write_case3d(case_dir: str | Path, walls: list[str], fs: Freestream, tail: DuctedTail, *,
                 numerics: Numerics = Numerics(), beta_deg: float = 0.0, full: bool = False) -> Path:
    """Write ``0/``, ``constant/`` (not the mesh) and ``system/`` of the half-model case (the
    mid-span plane a ``symmetryPlane``; wall functions: the first cell in the log layer), or with
    ``full`` of the whole duct (no symmetry plane) in a freestream of sideslip ``beta_deg``."""
    check_words("walls", walls)  # before anything is built from them
    if beta_deg and not full:
        raise ValueError(f"beta = {beta_deg:g} deg: allowed only on the full model (the half model is symmetric)")
    return write_case_files(case_dir, walls, fs, function_objects3d(walls, fs, tail, beta_deg=beta_deg, full=full),
                            numerics=numerics, velocity=velocity3d(fs, beta_deg),
                            side_patch="" if full else SYMMETRY_PATCH, walls_resolved=False)


#: The mid-span plane of the half model.
SYMMETRY_PATCH = "    symmetry\n    {\n        type            symmetryPlane;\n    }\n"

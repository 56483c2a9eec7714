"""OpenFOAM case set-up: freestream, boundary conditions, k-omega SST, schemes, function objects.

Flow model: steady incompressible RANS (``simpleFoam``, SIMPLEC), Menter's k-omega SST (2003 form
as in OpenFOAM v1912), fully turbulent (no transition model), walls resolved down to y+ ~ 1
(``nutLowReWallFunction``, ``omegaWallFunction`` in its viscous-sublayer limit, k = 0 on walls).

Freestream: speed V, air at height H from the ICAO standard atmosphere (density, dynamic
viscosity; kinematic viscosity nu = mu / rho), angle of attack alpha applied by rotating the inflow
(the mesh stays put): U = V (cos alpha, sin alpha, 0) in the tail frame (x aft, y = tail z up).
The far field is one patch with ``freestreamVelocity`` / ``freestreamPressure`` (inflow where the
flow enters, zero-gradient outflow where it leaves) and ``inletOutlet`` for k and omega.
Freestream turbulence at the far field: intensity Tu (default 0.1 %) and eddy-viscosity ratio
nu_t / nu (default 1): k = 1.5 (Tu V)^2, omega = k / (nu_t). Both decay on the way in (no ambient
source terms in v1912's SST), which is one reason the far-field radius matters for drag.

Force coefficients (``forceCoeffs``, one per element and one for the total) are on the 2-D slab:
reference area A = c * t (t the slab thickness), length c, so they are per unit span on the chord.
Lift is normal to the freestream, drag along it, the moment about the tail reference point (the
origin, midway between the quarter-chord points; the quarter chord for a single section), nose-up
positive: ``pitchAxis (0 0 -1)``, which is also liftDir x dragDir, the axis v1912's forceCoeffs
uses whatever pitchAxis says; a test checks CmPitch against the ``forces`` moment vector.
"""

from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass
from pathlib import Path

from tailglide.atmosphere import standard_atmosphere
from tailglide.errors import AeroDataError
from tailglide.io import save_text


@dataclass(frozen=True)
class Freestream:
    """Flow conditions of one case (SI units; angles in degrees only here, at the edge)."""

    speed_m_s: float
    density_kg_m3: float
    kinematic_viscosity_m2_s: float
    alpha_deg: float
    chord_m: float
    turbulence_intensity: float = 0.001
    viscosity_ratio: float = 1.0
    altitude_m: float | None = None

    @classmethod
    def from_flight(cls, speed_m_s: float, altitude_m: float, alpha_deg: float, chord_m: float,
                    **kwargs) -> "Freestream":
        """Air at ``altitude_m`` of the ICAO standard atmosphere."""
        air = standard_atmosphere(altitude_m)
        rho, mu = float(air.density_kg_m3), float(air.dynamic_viscosity_pa_s)
        return cls(float(speed_m_s), rho, mu / rho, float(alpha_deg), float(chord_m), altitude_m=float(altitude_m),
                   **kwargs)

    @classmethod
    def from_reynolds(cls, reynolds: float, alpha_deg: float, chord_m: float, speed_m_s: float = 60.0,
                      **kwargs) -> "Freestream":
        """Sea-level density with the viscosity that gives ``reynolds`` at ``speed_m_s``."""
        air = standard_atmosphere(0.0)
        return cls(float(speed_m_s), float(air.density_kg_m3), speed_m_s * chord_m / reynolds, float(alpha_deg),
                   float(chord_m), altitude_m=None, **kwargs)

    def __post_init__(self) -> None:
        for name in ("speed_m_s", "density_kg_m3", "kinematic_viscosity_m2_s", "chord_m", "turbulence_intensity",
                     "viscosity_ratio"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: allowed: a finite value > 0")
        if not (math.isfinite(self.alpha_deg) and -30.0 <= self.alpha_deg <= 30.0):
            raise ValueError(f"alpha_deg = {self.alpha_deg!r}: allowed: -30..30 deg (steady RANS)")

    @property
    def reynolds(self) -> float:
        return self.speed_m_s * self.chord_m / self.kinematic_viscosity_m2_s

    @property
    def velocity(self) -> tuple[float, float, float]:
        a = math.radians(self.alpha_deg)
        return (self.speed_m_s * math.cos(a), self.speed_m_s * math.sin(a), 0.0)

    @property
    def lift_dir(self) -> tuple[float, float, float]:
        a = math.radians(self.alpha_deg)
        return (-math.sin(a), math.cos(a), 0.0)

    @property
    def drag_dir(self) -> tuple[float, float, float]:
        a = math.radians(self.alpha_deg)
        return (math.cos(a), math.sin(a), 0.0)

    @property
    def k_m2_s2(self) -> float:
        return 1.5 * (self.turbulence_intensity * self.speed_m_s) ** 2

    @property
    def omega_1_s(self) -> float:
        return self.k_m2_s2 / (self.viscosity_ratio * self.kinematic_viscosity_m2_s)

    def as_dict(self) -> dict:
        return {**asdict(self), "reynolds": self.reynolds, "k_m2_s2": self.k_m2_s2, "omega_1_s": self.omega_1_s}


@dataclass(frozen=True)
class Numerics:
    """Solver settings written to ``system/``. ``max_iterations`` is controlDict's endTime."""

    max_iterations: int = 3000
    n_procs: int = 1
    relax_u: float = 0.9
    relax_turb: float = 0.8
    relax_p: float = 1.0  # SIMPLEC (consistent) takes no pressure under-relaxation


_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,63}")


def check_words(field: str, names) -> list[str]:
    """``names`` as a list of OpenFOAM patch names; :class:`AeroDataError` for anything else."""
    names = list(names) if isinstance(names, (list, tuple)) else [names]
    for name in names:
        if not isinstance(name, str) or not _WORD.fullmatch(name):
            shown = repr(name)[:40]
            raise AeroDataError(f"{field}: {shown} is not a patch name; allowed: letters, digits and '_', "
                                "starting with a letter or '_' (at most 64 characters)")
    if not names:
        raise AeroDataError(f"{field}: no patch names; allowed: at least one wall patch")
    return names


def _foam_header(cls: str, obj: str, location: str) -> str:
    return ("FoamFile\n{\n    version     2.0;\n    format      ascii;\n"
            f"    class       {cls};\n    location    \"{location}\";\n    object      {obj};\n}}\n\n")


def _vec(v) -> str:
    return "(" + " ".join(f"{x:.12g}" for x in v) + ")"


def write_control_dict(case_dir: Path, max_iterations: int = 1, functions: str = "") -> None:
    """``system/controlDict`` (also the minimal one that checkMesh needs)."""
    (case_dir / "system").mkdir(parents=True, exist_ok=True)
    text = _foam_header("dictionary", "controlDict", "system") + f"""application     simpleFoam;
startFrom       latestTime;
startTime       0;
stopAt          endTime;
endTime         {int(max_iterations)};
deltaT          1;
writeControl    timeStep;
writeInterval   {int(max_iterations)};
purgeWrite      1;
writeFormat     ascii;
writePrecision  10;
writeCompression off;
timeFormat      general;
timePrecision   8;
runTimeModifiable true;

functions
{{
{functions}}}
"""
    save_text(case_dir / "system" / "controlDict", text)


def write_mesh_case(case_dir: str | Path) -> None:
    """The ``system/`` files that mesh utilities (checkMesh, postProcess) need, for a mesh folder."""
    case = Path(case_dir)
    write_control_dict(case)
    save_text(case / "system" / "fvSchemes", _foam_header("dictionary", "fvSchemes", "system") + FV_SCHEMES)
    save_text(case / "system" / "fvSolution",
              _foam_header("dictionary", "fvSolution", "system") + _fv_solution(Numerics()))


def _forces(name: str, patches: list[str], fs: Freestream, ref_point, extra: str = "", kind: str = "forces") -> str:
    """A ``forces`` function object (or ``forceCoeffs`` with its ``extra`` entries)."""
    return f"""    {name}
    {{
        type            {kind};
        libs            ("libforces.so");
        writeControl    timeStep;
        writeInterval   1;
        log             false;
        patches         ({' '.join(patches)});
        rho             rhoInf;
        rhoInf          {fs.density_kg_m3:.10g};
        CofR            {_vec((ref_point[0], ref_point[1], 0.0))};
{extra}    }}
"""


def _force_coeffs(name: str, patches: list[str], fs: Freestream, ref_point, thickness_m: float) -> str:
    extra = f"""        liftDir         {_vec(fs.lift_dir)};
        dragDir         {_vec(fs.drag_dir)};
        pitchAxis       (0 0 -1);
        magUInf         {fs.speed_m_s:.10g};
        lRef            {fs.chord_m:.10g};
        Aref            {fs.chord_m * thickness_m:.10g};
"""
    return _forces(name, patches, fs, ref_point, extra, kind="forceCoeffs")


def function_objects(walls: list[str], fs: Freestream, ref_point, thickness_m: float) -> str:
    """forceCoeffs per wall patch and total, forces (vectors, for the moment), y+ at write time."""
    text = "".join(_force_coeffs(f"coeffs_{w}", [w], fs, ref_point, thickness_m) for w in walls)
    text += _force_coeffs("coeffs_total", walls, fs, ref_point, thickness_m)
    text += "".join(_forces(f"forces_{w}", [w], fs, ref_point) for w in walls)
    text += """    yPlus
    {
        type            yPlus;
        libs            ("libfieldFunctionObjects.so");
        writeControl    writeTime;
        log             false;
    }
"""
    return text


def write_case(case_dir: str | Path, walls: list[str], fs: Freestream, *, ref_point=(0.0, 0.0),
               thickness_m: float, numerics: Numerics = Numerics()) -> Path:
    """Write ``0/``, ``constant/`` (not the mesh) and ``system/`` of a simpleFoam case.

    ``walls`` (patch names, which may come from a campaign folder on resume) must be plain OpenFOAM
    words, so that nothing read from disk can add an entry or a directive to the dictionaries.
    """
    check_words("walls", walls)  # before anything is built from them
    return write_case_files(case_dir, walls, fs, function_objects(walls, fs, ref_point, thickness_m),
                            numerics=numerics, velocity=fs.velocity, side_patch=SIDE_PATCH_2D, walls_resolved=True)


#: The 2-D slab's front and back faces (one cell thick: no flow normal to them).
SIDE_PATCH_2D = "    frontAndBack\n    {\n        type            empty;\n    }\n"


def write_case_files(case_dir: str | Path, walls: list[str], fs: Freestream, function_objects_text: str, *,
                     numerics: Numerics, velocity, side_patch: str, walls_resolved: bool) -> Path:
    """The case files of the 2-D and the 3-D case: they differ in the function objects, the inflow
    vector, the patch besides the walls and the far field (``side_patch``, an OpenFOAM boundary
    entry), and the wall treatment: ``walls_resolved`` (y+ ~ 1: k = 0 on the walls,
    ``nutLowReWallFunction``) or wall functions in the log layer (``kqRWallFunction``,
    ``nutkWallFunction``); omega has ``omegaWallFunction`` in both (it blends the two limits)."""
    case = Path(case_dir)
    check_words("walls", walls)
    for sub in ("0", "constant", "system"):
        (case / sub).mkdir(parents=True, exist_ok=True)
    write_control_dict(case, numerics.max_iterations, function_objects_text)
    _write_fields(case, walls, fs, velocity, side_patch, walls_resolved)
    save_text(case / "constant" / "transportProperties",
              _foam_header("dictionary", "transportProperties", "constant")
              + f"transportModel  Newtonian;\nnu              {fs.kinematic_viscosity_m2_s:.10g};\n")
    save_text(case / "constant" / "turbulenceProperties",
              _foam_header("dictionary", "turbulenceProperties", "constant")
              + "simulationType  RAS;\n\nRAS\n{\n    RASModel        kOmegaSST;\n    turbulence      on;\n"
              "    printCoeffs     on;\n}\n")
    save_text(case / "system" / "fvSchemes", _foam_header("dictionary", "fvSchemes", "system") + FV_SCHEMES)
    save_text(case / "system" / "fvSolution",
              _foam_header("dictionary", "fvSolution", "system") + _fv_solution(numerics))
    n = max(1, numerics.n_procs)
    save_text(case / "system" / "decomposeParDict",
              _foam_header("dictionary", "decomposeParDict", "system")
              + f"numberOfSubdomains {n};\nmethod          hierarchical;\n\n"
              f"coeffs\n{{\n    n               ({n} 1 1);\n    order           xyz;\n}}\n")  # Debian: no scotch
    return case


def _write_fields(case: Path, walls: list[str], fs: Freestream, velocity, side_patch: str,
                  walls_resolved: bool) -> None:
    k, omega = fs.k_m2_s2, fs.omega_1_s
    nut = fs.viscosity_ratio * fs.kinematic_viscosity_m2_s

    def field(name: str, cls: str, dims: str, internal: str, wall_bc: str, far_bc: str) -> None:
        walls_text = "".join(f"    {w}\n    {{\n{wall_bc}    }}\n" for w in walls)
        text = (_foam_header(cls, name, "0") + f"dimensions      {dims};\n\ninternalField   uniform {internal};\n\n"
                f"boundaryField\n{{\n{walls_text}    farfield\n    {{\n{far_bc}    }}\n{side_patch}}}\n")
        save_text(case / "0" / name, text)

    u = _vec(velocity)
    if walls_resolved:
        k_wall = "        type            fixedValue;\n        value           uniform 1e-14;\n"
        nut_wall = "        type            nutLowReWallFunction;\n        value           uniform 0;\n"
    else:
        k_wall = f"        type            kqRWallFunction;\n        value           uniform {k:.10g};\n"
        nut_wall = "        type            nutkWallFunction;\n        value           uniform 0;\n"
    field("U", "volVectorField", "[0 1 -1 0 0 0 0]", u, "        type            noSlip;\n",
          f"        type            freestreamVelocity;\n        freestreamValue uniform {u};\n"
          f"        value           uniform {u};\n")
    field("p", "volScalarField", "[0 2 -2 0 0 0 0]", "0", "        type            zeroGradient;\n",
          "        type            freestreamPressure;\n        freestreamValue uniform 0;\n"
          "        value           uniform 0;\n")
    field("k", "volScalarField", "[0 2 -2 0 0 0 0]", f"{k:.10g}", k_wall,
          f"        type            inletOutlet;\n        inletValue      uniform {k:.10g};\n"
          f"        value           uniform {k:.10g};\n")
    field("omega", "volScalarField", "[0 0 -1 0 0 0 0]", f"{omega:.10g}",
          f"        type            omegaWallFunction;\n        value           uniform {omega:.10g};\n",
          f"        type            inletOutlet;\n        inletValue      uniform {omega:.10g};\n"
          f"        value           uniform {omega:.10g};\n")
    field("nut", "volScalarField", "[0 2 -1 0 0 0 0]", f"{nut:.10g}", nut_wall,
          "        type            calculated;\n        value           uniform 0;\n")


FV_SCHEMES = """ddtSchemes      { default steadyState; }

gradSchemes
{
    default         Gauss linear;
    grad(U)         cellLimited Gauss linear 1;
    grad(k)         cellLimited Gauss linear 1;
    grad(omega)     cellLimited Gauss linear 1;
}

divSchemes
{
    default         none;
    div(phi,U)      bounded Gauss linearUpwind grad(U);
    div(phi,k)      bounded Gauss limitedLinear 1;
    div(phi,omega)  bounded Gauss limitedLinear 1;
    div((nuEff*dev2(T(grad(U))))) Gauss linear;
}

laplacianSchemes { default Gauss linear limited corrected 0.5; }
interpolationSchemes { default linear; }
snGradSchemes   { default limited corrected 0.5; }
wallDist        { method meshWave; }
"""


def _fv_solution(n: Numerics) -> str:
    return f"""solvers
{{
    p
    {{
        solver          GAMG;
        smoother        GaussSeidel;
        tolerance       1e-8;
        relTol          0.05;
    }}
    "(U|k|omega)"
    {{
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-10;
        relTol          0.1;
    }}
}}

SIMPLE
{{
    consistent      yes;
    nNonOrthogonalCorrectors 0;
    pRefCell        0;
    pRefValue       0;
}}

relaxationFactors
{{
    fields          {{ p {n.relax_p}; }}
    equations       {{ U {n.relax_u}; "(k|omega)" {n.relax_turb}; }}
}}
"""

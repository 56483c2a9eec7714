"""3-D meshes of the ducted tail with OpenFOAM's own tools: blockMesh background box, surface
features, snappyHexMesh (castellation, snapping, prism layers), checkMesh.

Why this route: snappyHexMesh comes with the Debian ``openfoam`` package a user already has for the
2-D runs, takes the STL that gmsh writes (:mod:`tailglide.cfd.geometry3d`), refines by surface,
feature edge and box, and adds prism layers; it runs in minutes at these sizes. A gmsh tetrahedral
mesh with its own boundary layer was the alternative; gmsh's 3-D boundary layers around two
sections fused to a plate are fragile, and tetrahedra need several times the cells of the hex-
dominant mesh for the same wake resolution.

Domain (half model, tail frame x aft, y span, z up, origin the reference point at mid-span):
x in [-5 c, 10 c], y in [0, 5 c], z in [-5 c, 5 c]; y = 0 is the ``symmetry`` patch, the other
five faces are one ``farfield`` patch (freestream conditions as in 2-D).

Levels: every length of the mesh is the background cell size h0 divided by a power of two, so
one refinement ratio between levels (``LEVELS``: h0 / c = 0.5 x 1.3^-k) keeps every refinement
level, box and layer count the same and scales all in-mesh sizes by 1.3 (cells by ~2.2). 1.3 is
the smallest ratio Celik et al. (2008) accept for a GCI; it was chosen over 1.5 (cells x 3.4)
from the measured cost: 1.6 s per iteration for the 26k-cell coarse mesh with ``-np 2`` on the
shared 2-core machine, so that coarse + medium + fine (about 26k / 57k / 125k cells) finish in
about an hour and a half.

* surfaces (upper, lower, plate) at refinement level 4 (h0 / 16: 6.25 mm on the coarse level);
* the feature edges (the plate's rim, the section-plate junctions, trailing edges) at level 4;
* a box around the tail (0.5 c out) at level 2, the wake box (to 4 c behind) at level 1, a
  tip/plate-vortex box around the plate and its wake (to 1.5 c behind) at level 2.

Wall treatment: wall functions (``nutkWallFunction``, ``omegaWallFunction``, ``kqRWallFunction``),
first cell height for y+ ~ ``y_plus`` (default 50) from the flat-plate estimate of
:func:`tailglide.cfd.mesh.first_cell_height_m`; 3 layers, expansion 1.25. A wall-resolved 3-D mesh
(y+ ~ 1 as in 2-D) would need ~30 layers over every surface: millions of cells, out of reach on 2
cores.
"""

from __future__ import annotations

import json
import math
import re
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from tailglide.cfd import foam
from tailglide.cfd.case import _foam_header, write_mesh_case
from tailglide.cfd.geometry3d import REGIONS, Plate, build_surface, default_plate, write_stl
from tailglide.cfd.mesh import first_cell_height_m
from tailglide.errors import AeroDataError
from tailglide.geometry import DuctedTail
from tailglide.io import save_text

#: Background cell size per level [chords] (refinement ratio 1.3 between coarse, medium, fine).
LEVELS = {"smoke": 0.9, "coarse": 0.5, "medium": 0.5 / 1.3, "fine": 0.5 / 1.3**2}
DOMAIN_C = ((-5.0, 10.0), (0.0, 4.0), (-4.0, 4.0))
SURFACE_LEVEL, FEATURE_LEVEL = 4, 4
#: Largest skewness snappyHexMesh may leave on a wall face: checkMesh's own limit (4, for internal
#: and boundary faces alike). snappy's usual 20 let the snapping of the optimum's upper trailing edge
#: (0.5 mm blunt base, 4.8 mm surface cells on the medium level) leave a row of wall faces at 4.8,
#: which checkMesh then failed; at 4 snappy relaxes those few points instead. The baseline's
#: coarse and medium meshes and the optimum's coarse one come out byte-identical either way.
BOUNDARY_SKEWNESS = 4
WALLS = REGIONS


@dataclass(frozen=True)
class SnappySpec:
    """Parameters of a 3-D mesh (lengths in chords unless the name says otherwise)."""

    reynolds: float
    level: str = "coarse"
    y_plus: float = 50.0
    layers: int = 3
    expansion: float = 1.3
    surface_level: int = SURFACE_LEVEL
    feature_level: int = FEATURE_LEVEL
    full: bool = False
    """The whole duct (both plates, y from -4 c to 4 c, no symmetry plane), for sideslip."""

    def __post_init__(self) -> None:
        if self.level not in LEVELS:
            raise ValueError(f"level = {self.level!r}: allowed: {', '.join(LEVELS)}")
        if not (self.reynolds > 0 and 1.0 <= self.y_plus <= 300.0 and 0 <= self.layers <= 20
                and 1.0 < self.expansion <= 2.0):
            raise ValueError(f"{self}: allowed: reynolds > 0, 1 <= y_plus <= 300, 0 <= layers <= 20, "
                             "1 < expansion <= 2")

    def background_m(self, chord_m: float) -> float:
        return LEVELS[self.level] * chord_m


@dataclass
class Mesh3DReport:
    """What was meshed, what checkMesh said, and the layers snappyHexMesh added."""

    mesh_dir: str
    walls: list
    info: dict
    quality: dict
    layers: dict
    mesh_time_s: float
    check_time_s: float
    half_span_m: float

    def summary(self) -> str:
        q = self.quality
        verdict = "Mesh OK" if q.get("ok") else f"{q.get('failed_checks')} failed check(s)"
        cover = ", ".join(f"{k} {v['coverage_pct']:.0f} %" for k, v in self.layers.items())
        return (f"{q.get('cells')} cells, level {self.info['level']} (background {self.info['background_m']:.4g} m, "
                f"surface {self.info['surface_cell_m']:.3g} m), first layer {self.info['first_layer_m']:.3g} m, "
                f"layer coverage {cover}; non-orthogonality max {q.get('max_non_orthogonality_deg', math.nan):.1f} "
                f"deg, skewness max {q.get('max_skewness', math.nan):.3g}: {verdict}; meshed in "
                f"{self.mesh_time_s:.0f} s")


def _vec(v) -> str:
    return "(" + " ".join(f"{x:.9g}" for x in v) + ")"


def domain_m(chord_m: float, h0: float, full: bool = False) -> tuple[tuple[float, float], ...]:
    """The box [m], each side a whole number of background cells (``full``: mirrored in y)."""
    out = []
    for k, (lo, hi) in enumerate(DOMAIN_C):
        lo = -hi if full and k == 1 else lo
        n = max(1, round((hi - lo) * chord_m / h0))
        lo_m = lo * chord_m
        out.append((lo_m, lo_m + n * h0))
    return tuple(out)


def block_mesh_dict(chord_m: float, h0: float, full: bool = False) -> str:
    (x0, x1), (y0, y1), (z0, z1) = domain_m(chord_m, h0, full)
    n = [max(1, round((b - a) / h0)) for a, b in ((x0, x1), (y0, y1), (z0, z1))]
    verts = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1),
             (x0, y1, z1)]
    return _foam_header("dictionary", "blockMeshDict", "system") + f"""convertToMeters 1;

vertices
(
{chr(10).join('    ' + _vec(v) for v in verts)}
);

blocks ( hex (0 1 2 3 4 5 6 7) ({n[0]} {n[1]} {n[2]}) simpleGrading (1 1 1) );

boundary
(
{'' if full else '    symmetry { type symmetryPlane; faces ( (0 1 5 4) ); }' + chr(10)}    farfield
    {{
        type patch;
        faces ( {'(0 1 5 4) ' if full else ''}(0 4 7 3) (1 2 6 5) (3 7 6 2) (0 3 2 1) (4 5 6 7) );
    }}
);
"""


FEATURE_DICT = """tail.stl
{
    extractionMethod    extractFromSurface;
    extractFromSurfaceCoeffs { includedAngle 150; }
    subsetFeatures { nonManifoldEdges no; openEdges yes; }
    writeObj            no;
}
"""


def _boxes(tail: DuctedTail, plate: Plate, h0: float, full: bool = False) -> list[tuple[str, tuple, tuple, int]]:
    """Refinement boxes (name, min, max, level) [m]: around the tail, its wake, the plate vortex
    (``full``: the boxes reach to the other plate, which gets its own vortex box)."""
    c, b, t = tail.chord_m, tail.span_m, plate.thickness_m
    (xu, zu), (xl, zl) = tail.leading_edges_m()
    x0, x1 = min(xu, xl), max(xu, xl) + c
    z0, z1 = min(zu, zl) - 0.15 * c, max(zu, zl) + 0.15 * c
    tip = 0.5 * b + t
    y0 = -tip - 0.5 * c if full else 0.0
    boxes = [("near", (x0 - 0.5 * c, y0, z0 - 0.5 * c), (x1 + 0.5 * c, tip + 0.5 * c, z1 + 0.5 * c), 2),
             ("wake", (x1, y0, z0 - 0.5 * c), (x1 + 4.0 * c, tip + 0.5 * c, z1 + 0.8 * c), 1),
             ("vortex", (x0 - 0.1 * c, 0.5 * b - 0.2 * c, z0 - 0.2 * c),
              (x1 + 1.5 * c, tip + 0.25 * c, z1 + 0.3 * c), 2)]
    if full:
        boxes.append(("vortex2", (x0 - 0.1 * c, -tip - 0.25 * c, z0 - 0.2 * c),
                      (x1 + 1.5 * c, -0.5 * b + 0.2 * c, z1 + 0.3 * c), 2))
    return boxes


def snappy_dict(tail: DuctedTail, plate: Plate, spec: SnappySpec) -> str:
    c = tail.chord_m
    h0 = spec.background_m(c)
    boxes = _boxes(tail, plate, h0, spec.full)
    geometry = "".join(f"    {n} {{ type searchableBox; min {_vec(lo)}; max {_vec(hi)}; }}\n" for n, lo, hi, _ in boxes)
    regions = "".join(f"            {r} {{ name {r}; }}\n" for r in REGIONS)
    boxes_ref = "".join(f"        {n} {{ mode inside; levels ((1e15 {lv})); }}\n" for n, _, _, lv in boxes)
    first = 2.0 * first_cell_height_m(spec.reynolds, c, spec.y_plus)  # y+ at the first cell's centre
    (_, _), (_, y1), (_, z1) = domain_m(c, h0, spec.full)
    inside = (DOMAIN_C[0][0] * c + 0.37 * h0, y1 - 0.41 * h0, z1 - 0.43 * h0)
    lv = spec.surface_level
    return _foam_header("dictionary", "snappyHexMeshDict", "system") + f"""castellatedMesh true;
snap            true;
addLayers       {'true' if spec.layers > 0 else 'false'};

geometry
{{
    tail.stl
    {{
        type triSurfaceMesh;
        name tail;
        regions
        {{
{regions}        }}
    }}
{geometry}}}

castellatedMeshControls
{{
    maxLocalCells       2000000;
    maxGlobalCells      8000000;
    minRefinementCells  0;
    maxLoadUnbalance    0.10;
    nCellsBetweenLevels 2;
    features ( {{ file "tail.eMesh"; level {spec.feature_level}; }} );
    refinementSurfaces
    {{
        tail
        {{
            level ({lv} {lv});
            regions {{ plate {{ level ({lv} {lv}); patchInfo {{ type wall; }} }} }}
            patchInfo {{ type wall; }}
        }}
    }}
    resolveFeatureAngle 30;
    refinementRegions
    {{
{boxes_ref}    }}
    locationInMesh {_vec(inside)};
    allowFreeStandingZoneFaces true;
}}

snapControls
{{
    nSmoothPatch    3;
    tolerance       2.0;
    nSolveIter      50;
    nRelaxIter      5;
    nFeatureSnapIter 10;
    implicitFeatureSnap false;
    explicitFeatureSnap true;
    multiRegionFeatureSnap true;
}}

addLayersControls
{{
    relativeSizes   false;
    layers
    {{
{''.join(f'        {r} {{ nSurfaceLayers {spec.layers}; }}{chr(10)}' for r in REGIONS)}    }}
    expansionRatio  {spec.expansion};
    firstLayerThickness {first:.6g};
    minThickness    {0.3 * first:.6g};
    nGrow           0;
    featureAngle    130;
    slipFeatureAngle 30;
    nRelaxIter      3;
    nSmoothSurfaceNormals 1;
    nSmoothNormals  3;
    nSmoothThickness 10;
    maxFaceThicknessRatio 0.5;
    maxThicknessToMedialRatio 0.3;
    minMedialAxisAngle 90;
    nBufferCellsNoExtrude 0;
    nLayerIter      50;
}}

meshQualityControls
{{
    maxNonOrtho     65;
    maxBoundarySkewness {BOUNDARY_SKEWNESS};
    maxInternalSkewness 4;
    maxConcave      80;
    minVol          1e-13;
    minTetQuality   1e-15;
    minArea         -1;
    minTwist        0.02;
    minDeterminant  0.001;
    minFaceWeight   0.05;
    minVolRatio     0.01;
    minTriangleTwist -1;
    nSmoothScale    4;
    errorReduction  0.75;
    relaxed {{ maxNonOrtho 75; }}
}}

mergeTolerance 1e-6;
"""


_LAYER_ROW = re.compile(r"^(\w+)\s+(\d+)\s+([\d.eE+-]+)\s+([\d.eE+-]+)\s+([\d.eE+-]+)\s*$", re.MULTILINE)


def parse_layers(log_text: str, walls=WALLS) -> dict:
    """Per wall patch, the layer table snappyHexMesh prints at the end of layer addition:
    ``{patch: {"faces", "layers", "thickness_m", "coverage_pct"}}``; ``coverage_pct`` is snappy's
    "overall thickness [%]" (the layer height reached against the height asked for) and
    ``layers`` the mean number of layers on the patch's faces."""
    head = log_text.rsplit("Layer mesh :", 1)[0]
    part = head.rsplit("overall thickness", 1)[-1]
    out = {}
    for name, faces, layers, thick, pct in _LAYER_ROW.findall(part):
        if name in walls:
            out[name] = {"faces": int(faces), "layers": float(layers), "thickness_m": float(thick),
                         "coverage_pct": float(pct)}
    return out


def build_mesh3d(out_dir: str | Path, tail: DuctedTail, spec: SnappySpec, plate: Plate | None = None, *,
                 check: bool = True) -> Mesh3DReport:
    """STL, blockMesh, surfaceFeatureExtract, snappyHexMesh -overwrite, checkMesh in ``out_dir``;
    writes ``mesh.json``. Raises :class:`AeroDataError` when a tool fails or checkMesh fails the mesh."""
    plate = plate or default_plate(tail)
    out = Path(out_dir)
    c = tail.chord_m
    h0 = spec.background_m(c)
    surface_cell = h0 / 2**spec.surface_level
    t0 = time.monotonic()
    surface = build_surface(tail, plate, size_m=min(surface_cell, c / 40.0), n_per_side=120, full=spec.full)
    write_mesh_case(out)
    write_stl(surface, out / "constant" / "triSurface" / "tail.stl")
    save_text(out / "system" / "blockMeshDict", block_mesh_dict(c, h0, spec.full))
    save_text(out / "system" / "surfaceFeatureExtractDict",
              _foam_header("dictionary", "surfaceFeatureExtractDict", "system") + FEATURE_DICT)
    save_text(out / "system" / "snappyHexMeshDict", snappy_dict(tail, plate, spec))
    foam.run_tool(["blockMesh"], out, "log.blockMesh", timeout_s=600)
    foam.run_tool(["surfaceFeatureExtract"], out, "log.surfaceFeatureExtract", timeout_s=600)
    text = foam.run_tool(["snappyHexMesh", "-overwrite"], out, "log.snappyHexMesh", timeout_s=4 * 3600)
    t1 = time.monotonic()
    layers = parse_layers(text)
    quality = {}
    if check:
        q = foam.check_mesh(out)
        quality = asdict(q)
        if not q.ok:
            raise AeroDataError(f"checkMesh failed the mesh in {out}: {q.summary()}; see {out / 'log.checkMesh'}")
    t2 = time.monotonic()
    info = {"level": spec.level, "background_m": h0, "surface_cell_m": surface_cell,
            "feature_cell_m": h0 / 2**spec.feature_level, "first_layer_m": 2.0 * first_cell_height_m(
                spec.reynolds, c, spec.y_plus), "y_plus_target": spec.y_plus, "layers": spec.layers,
            "expansion": spec.expansion, "domain_m": domain_m(c, h0, spec.full), "plate": asdict(plate),
            "full": spec.full,
            "stl_triangles": {k: len(v) for k, v in surface.triangles.items()}, "n_cells": quality.get("cells", 0)}
    report = Mesh3DReport(str(out), list(WALLS), info, quality, layers, t1 - t0, t2 - t1, 0.5 * tail.span_m)
    save_text(out / "mesh.json", json.dumps(asdict(report), indent=2, default=float) + "\n")
    return report


def load_report(mesh_dir: str | Path) -> Mesh3DReport:
    data = json.loads((Path(mesh_dir) / "mesh.json").read_text())
    return Mesh3DReport(**data)




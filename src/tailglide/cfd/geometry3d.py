"""The 3-D ducted tail as a closed surface for snappyHexMesh: both sections spanning b between two
side plates, half model, one STL region per element.

Frame (3-D tail frame, metres): x aft, y along the span, z up; the 2-D tail frame of
:mod:`tailglide.geometry.tail` is its x-z plane. The origin is the tail reference point at
mid-span. The half model keeps y >= 0: the mid-span plane y = 0 is a symmetry plane.

Side plate (the paper gives no thickness or shape): a flat plate of thickness ``thickness_m``
(default 5 mm = 0.025 c of the paper's 0.2 m chord) whose inner face lies at y = b / 2, so the
sections span b between the plates. Its outline in the x-z plane is the convex hull of the two
tip sections' bounding boxes (leading edge to trailing edge, lowest to highest surface point)
grown by ``margin_m`` (default t / 2, so that the sections meet the flat face inside the rounded
rim): the plate covers both chords and the gap between them, with
straight edges and sharp corners in plan view. Its rim is rounded (``edge = "round"``, the
default: a fillet of radius 0.45 t on both faces, nearly a half-round edge) or square
(``edge = "square"``). A square 5 mm rim costs a blunt-edge pressure drag of about 0.05 in CD
(measured on a first 59k-cell mesh: the plate alone CD 0.049), which no real side plate would
carry; hence round. 5 mm rather than a 1-2 mm sheet: snappyHexMesh keeps a plate only when its
thickness is not far below the surface cell size (7.5 mm on the coarse level).

The solid is built with gmsh's OpenCASCADE kernel: each section's contour (the built-in model's
own points, :meth:`~tailglide.geometry.DuctedTail.element_coordinates_m`) as a closed polyline
face, extruded from y = -``overlap`` (through the symmetry plane, so that snappyHexMesh cuts it
cleanly there) to y = b / 2 + t / 2 (into the plate), fused with the plate prism. The union's faces
are sorted into the regions ``upper``, ``lower`` and ``plate`` and triangulated; :func:`write_stl`
writes one ASCII STL with a ``solid`` per region.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tailglide.errors import AeroDataError
from tailglide.geometry import DuctedTail

#: Default side-plate thickness as a fraction of chord (5 mm on the paper's 0.2 m chord).
PLATE_THICKNESS_CHORDS = 0.025
REGIONS = ("upper", "lower", "plate")


@dataclass(frozen=True)
class Plate:
    """Side plate: ``thickness_m`` (y); outline = hull of the tip sections' boxes grown by
    ``margin_m``; ``edge`` "round" (fillet radius :data:`ROUND_EDGE_FRACTION` t) or "square"."""

    thickness_m: float
    margin_m: float = 0.0
    edge: str = "round"

    @property
    def edge_radius_m(self) -> float:
        return ROUND_EDGE_FRACTION * self.thickness_m if self.edge == "round" else 0.0


#: Fillet radius of a round plate rim, as a fraction of the plate thickness.
ROUND_EDGE_FRACTION = 0.45
EDGES = ("round", "square")


def check_plate(tail: DuctedTail, plate: Plate) -> None:
    """Refuse a plate that is not a thin plate of this tail (:class:`ValueError` naming the value).

    Allowed: 0 < thickness < the smallest clearance between the two sections (a plate thicker
    than the gap it closes is a block, not a plate) and < b / 2; 0 <= margin <= c; edge round or square.
    """
    t, c = plate.thickness_m, tail.chord_m
    clearance = tail.min_clearance_m()
    limit = min(clearance, 0.5 * tail.span_m)
    if not (math.isfinite(t) and 0.0 < t < limit):
        raise ValueError(f"plate thickness = {t * 1e3:.4g} mm: allowed: > 0 and below the sections' clearance "
                         f"({clearance * 1e3:.4g} mm) and half the span ({0.5e3 * tail.span_m:.4g} mm)")
    if not (math.isfinite(plate.margin_m) and 0.0 <= plate.margin_m <= c):
        raise ValueError(f"plate margin = {plate.margin_m * 1e3:.4g} mm: allowed: 0 to one chord ({c * 1e3:.4g} mm)")
    if plate.edge not in EDGES:
        raise ValueError(f"plate edge = {plate.edge!r}: allowed: {', '.join(EDGES)}")


def default_plate(tail: DuctedTail, thickness_m: float | None = None, edge: str = "round") -> Plate:
    """The default plate: 0.025 c thick, round rim, grown by half its thickness (so that the
    sections meet the plate's flat face, inside its rounded rim)."""
    t = PLATE_THICKNESS_CHORDS * tail.chord_m if thickness_m is None else float(thickness_m)
    return Plate(t, 0.5 * t, edge)


def plate_outline_m(tail: DuctedTail, plate: Plate, n_per_side: int = 80) -> np.ndarray:
    """Counter-clockwise outline (x, z) of the side plate [m]: the convex hull of both tip sections'
    bounding boxes, offset by the margin (each vertex moved out along its bisector)."""
    corners = []
    for contour in tail.element_coordinates_m(n_per_side):
        (x0, z0), (x1, z1) = contour.min(axis=0), contour.max(axis=0)
        corners += [(x0, z0), (x1, z0), (x1, z1), (x0, z1)]
    hull = _convex_hull(np.array(corners))
    if plate.margin_m > 0.0:
        hull = _offset_polygon(hull, plate.margin_m)
    return hull


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain; counter-clockwise, no repeated point."""
    pts = sorted({(round(float(x), 12), round(float(z), 12)) for x, z in points})

    def half(seq):
        out: list = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1])


def _offset_polygon(poly: np.ndarray, d: float) -> np.ndarray:
    n = len(poly)
    out = []
    for i in range(n):
        a, b, c = poly[i - 1], poly[i], poly[(i + 1) % n]
        n1 = np.array([(b - a)[1], -(b - a)[0]]) / np.linalg.norm(b - a)
        n2 = np.array([(c - b)[1], -(c - b)[0]]) / np.linalg.norm(c - b)
        bis = n1 + n2
        bis /= np.linalg.norm(bis)
        out.append(b + bis * d / max(float(np.dot(bis, n1)), 0.2))
    return np.array(out)


def section_area_m2(tail: DuctedTail, n_per_side: int) -> float:
    """Area of one section's polyline contour [m^2] (shoelace)."""
    x, z = tail.element_coordinates_m(n_per_side)[0].T
    return 0.5 * abs(float(np.dot(x[:-1], z[1:]) - np.dot(x[1:], z[:-1])))


@dataclass(frozen=True, eq=False)
class Surface:
    """A triangulated surface: ``points`` (N, 3) [m], ``triangles`` {region: (M, 3) indices}."""

    points: np.ndarray
    triangles: dict
    overlap_m: float
    plate: Plate

    def volume_m3(self) -> float:
        """Enclosed volume (divergence theorem over all regions; outward normals)."""
        tri = np.vstack(list(self.triangles.values()))
        a, b, c = (self.points[tri[:, i]] for i in range(3))
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)

    def open_edges(self) -> int:
        """Edges used by other than exactly two triangles (0 for a closed surface)."""
        tri = np.vstack(list(self.triangles.values()))
        edges = np.sort(np.vstack([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
        _, counts = np.unique(edges, axis=0, return_counts=True)
        return int(np.count_nonzero(counts != 2))

    def bounds(self, region: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        tri = self.triangles[region] if region else np.vstack(list(self.triangles.values()))
        pts = self.points[np.unique(tri)]
        return pts.min(axis=0), pts.max(axis=0)


def build_surface(tail: DuctedTail, plate: Plate | None = None, *, n_per_side: int = 100,
                  size_m: float | None = None, overlap_m: float | None = None, full: bool = False) -> Surface:
    """The fused half-model solid as a triangulated surface (see the module docstring).

    ``size_m`` is the largest triangle edge (default c / 20); ``overlap_m`` how far the sections
    reach through the symmetry plane (default c / 20). ``full``: the whole duct instead, both
    sections from plate to plate and both plates (the plate region holds the two), for a flow that
    is not symmetric about mid-span (sideslip). Raises :class:`ValueError` for a bad plate.
    """
    import gmsh

    plate = plate or default_plate(tail)
    tail.check_clearance()
    check_plate(tail, plate)
    c, b, t = tail.chord_m, tail.span_m, plate.thickness_m
    size = size_m or c / 20.0
    overlap = 0.5 * b + 0.5 * t if full else (overlap_m if overlap_m is not None else c / 20.0)
    # not interruptible: a Dask worker meshes in a worker thread (see tailglide.cfd.mesh.generate)
    gmsh.initialize(["-noenv"], readConfigFiles=False, interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add("tail3d")
    try:
        occ = gmsh.model.occ
        vols = []
        for contour in tail.element_coordinates_m(n_per_side):
            face = _polygon_face(occ, contour[:-1], -overlap)
            out = occ.extrude([(2, face)], 0.0, overlap + 0.5 * b + 0.5 * t, 0.0)
            vols += [d for d in out if d[0] == 3]
        outline = plate_outline_m(tail, plate, n_per_side)
        vols.append(_plate_solid(gmsh, outline, 0.5 * b, plate))
        if full:
            vols.append(_plate_solid(gmsh, outline, -0.5 * b - t, plate))
        fused, _ = occ.fuse([vols[0]], vols[1:])
        occ.synchronize()
        if len([d for d in fused if d[0] == 3]) != 1:
            raise AeroDataError("3-D geometry: the sections and the plate did not fuse into one solid")
        regions = _classify(gmsh, b, t)
        gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        gmsh.option.setNumber("Mesh.MeshSizeMin", min(size / 10.0, 0.25 * t))
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 8)
        gmsh.model.mesh.generate(2)
        return _collect(gmsh, regions, 0.0 if full else overlap, plate)
    except Exception as exc:  # gmsh raises plain Exceptions
        if isinstance(exc, (AeroDataError, ValueError)):
            raise
        raise AeroDataError(f"gmsh failed to build the 3-D tail: {exc}") from exc
    finally:
        gmsh.finalize()


def _plate_solid(gmsh, outline: np.ndarray, y0: float, plate: Plate) -> tuple[int, int]:
    """The plate prism from y0 to y0 + t, its rim filleted when the edge is round."""
    occ = gmsh.model.occ
    face = _polygon_face(occ, outline, y0)
    vol = [d for d in occ.extrude([(2, face)], 0.0, plate.thickness_m, 0.0) if d[0] == 3][0]
    if plate.edge_radius_m <= 0.0:
        return vol
    occ.synchronize()
    big = [tag for _, tag in gmsh.model.getBoundary([vol], combined=False, oriented=False)
           if _extent(gmsh, tag, 1) < 0.5 * plate.thickness_m]  # the two faces normal to y
    edges = sorted({abs(e) for f in big for _, e in gmsh.model.getBoundary([(2, f)], oriented=False)})
    out = occ.fillet([vol[1]], edges, [plate.edge_radius_m])
    return out[0]


def _extent(gmsh, tag: int, axis: int) -> float:
    box = gmsh.model.getBoundingBox(2, tag)
    return box[3 + axis] - box[axis]


def _polygon_face(occ, xz: np.ndarray, y: float) -> int:
    pts = [occ.addPoint(float(x), y, float(z)) for x, z in xz]
    lines = [occ.addLine(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
    return occ.addPlaneSurface([occ.addCurveLoop(lines)])


def _classify(gmsh, span_m: float, thickness_m: float) -> dict[str, list[int]]:
    """Faces of the union by element: wholly at |y| >= b/2 is a plate, else by the sign of z
    (OpenCASCADE's bounding boxes are padded by its tolerance: compare with t / 4)."""
    regions: dict[str, list[int]] = {name: [] for name in REGIONS}
    eps = 0.25 * thickness_m
    for _, tag in gmsh.model.getEntities(2):
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(2, tag)
        if y0 >= 0.5 * span_m - eps or y1 <= -0.5 * span_m + eps:
            regions["plate"].append(tag)
        else:
            regions["upper" if 0.5 * (z0 + z1) > 0 else "lower"].append(tag)
    if not all(regions.values()):
        raise AeroDataError(f"3-D geometry: a region has no faces ({ {k: len(v) for k, v in regions.items()} })")
    return regions


def _collect(gmsh, regions: dict, overlap: float, plate: Plate) -> Surface:
    tags, coords, _ = gmsh.model.mesh.getNodes()
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[tags.astype(np.int64)] = np.arange(len(tags))
    points = coords.reshape(-1, 3)
    triangles = {}
    for name, faces in regions.items():
        tris = []
        for face in faces:
            types, _, nodes = gmsh.model.mesh.getElements(2, face)
            for etype, enodes in zip(types, nodes):
                if etype != 2:
                    raise AeroDataError(f"3-D geometry: unexpected element type {etype} on face {face}")
                tris.append(index[enodes.astype(np.int64)].reshape(-1, 3))
        triangles[name] = np.vstack(tris)
    surface = Surface(points, triangles, overlap, plate)
    if surface.volume_m3() < 0:  # gmsh orients faces consistently; make the normals point out
        surface = Surface(points, {k: v[:, ::-1] for k, v in triangles.items()}, overlap, plate)
    return surface


def stl_text(surface: Surface) -> str:
    """ASCII STL, one ``solid <region>`` per element."""
    out = []
    p = surface.points
    for name, tri in surface.triangles.items():
        out.append(f"solid {name}")
        a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
        n = np.cross(b - a, c - a)
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        for k in range(len(tri)):
            out.append(f" facet normal {n[k, 0]:.6e} {n[k, 1]:.6e} {n[k, 2]:.6e}\n  outer loop")
            for v in (a[k], b[k], c[k]):
                out.append(f"   vertex {v[0]:.9e} {v[1]:.9e} {v[2]:.9e}")
            out.append("  endloop\n endfacet")
        out.append(f"endsolid {name}")
    return "\n".join(out) + "\n"


def write_stl(surface: Surface, path) -> None:
    from tailglide.io import save_text

    save_text(path, stl_text(surface))

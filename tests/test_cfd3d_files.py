"""3-D CFD set-up without OpenFOAM: the solid (gmsh), the dictionaries, the layer report, the
input checks of ``tailglide cfd ... --dimension 3`` and the 3-D GCI.

References: the closed surface's volume against the closed form of its pieces (section area by
the shoelace formula of the same contour, and the exact integral of the NACA thickness
distribution, Abbott & von Doenhoff eq. 6.2); the rounded plate rim against the area a fillet of
radius r removes, 2 r^2 (1 - pi / 4) per unit rim length; the 3-D GCI against Celik et al. (2008)
with h = N^(-1/3).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tailglide.cfd import geometry3d as g3
from tailglide.geometry import DuctedTail

gmsh = pytest.importorskip("gmsh")

OPTIMUM = DuctedTail(gap_m=0.389 * 0.2, stagger_m=-0.848 * 0.2)


def _polygon_area(xz: np.ndarray) -> float:
    x, z = xz.T
    return 0.5 * abs(float(np.dot(x, np.roll(z, -1)) - np.dot(np.roll(x, -1), z)))


def _perimeter(xz: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.roll(xz, -1, axis=0) - xz, axis=1)))


@pytest.fixture(scope="module", params=["baseline", "optimum"])
def solid(request):
    tail = DuctedTail() if request.param == "baseline" else OPTIMUM
    return tail, g3.build_surface(tail, n_per_side=100)


def test_surface_is_closed_and_has_the_volume_of_its_pieces(solid):
    tail, s = solid
    assert s.open_edges() == 0
    plate = s.plate
    outline = g3.plate_outline_m(tail, plate, 100)
    r = plate.edge_radius_m
    # sections from y = -overlap to the plate's inner face (b/2), plus the plate with its rim rounded
    expected = (2 * g3.section_area_m2(tail, 100) * (s.overlap_m + 0.5 * tail.span_m)
                + _polygon_area(outline) * plate.thickness_m - _perimeter(outline) * 2 * r * r * (1 - math.pi / 4))
    # the triangulated rim (about 8 facets per turn of the fillet) lies inside the true fillet: -0.06 %
    assert s.volume_m3() == pytest.approx(expected, rel=1e-3)
    assert s.volume_m3() < expected


def test_section_area_against_the_naca_integral():
    # integral of 2 y_t over the unit chord: 10 t (0.2969 * 2/3 - 0.1260/2 - 0.3516/3 + 0.2843/4 - 0.1036/5)
    t = 0.12
    exact = 10 * t * (0.2969 * 2 / 3 - 0.1260 / 2 - 0.3516 / 3 + 0.2843 / 4 - 0.1036 / 5) * 0.2**2
    assert g3.section_area_m2(DuctedTail(), 200) == pytest.approx(exact, rel=2e-3)


def test_regions_sit_where_the_elements_are(solid):
    tail, s = solid
    b, t = tail.span_m, s.plate.thickness_m
    lo, hi = s.bounds("plate")
    assert lo[1] == pytest.approx(0.5 * b, abs=1e-9) and hi[1] == pytest.approx(0.5 * b + t, abs=1e-9)
    (xu, zu), (xl, zl) = tail.leading_edges_m()
    for name, z_le, x_le in (("upper", zu, xu), ("lower", zl, xl)):
        lo, hi = s.bounds(name)
        assert lo[1] == pytest.approx(-s.overlap_m) and hi[1] == pytest.approx(0.5 * b, abs=1e-9)
        assert lo[0] == pytest.approx(x_le, abs=1e-9) and hi[0] == pytest.approx(x_le + tail.chord_m, abs=1e-9)
        assert lo[2] < z_le < hi[2]
    # the plate covers both sections' tips with half its thickness to spare
    plo, phi = s.bounds("plate")
    for name in ("upper", "lower"):
        lo, hi = s.bounds(name)
        assert plo[0] <= lo[0] - 0.4 * t and phi[0] >= hi[0] + 0.4 * t
        assert plo[2] <= lo[2] - 0.4 * t and phi[2] >= hi[2] + 0.4 * t


def test_stl_has_one_solid_per_element(tmp_path):
    s = g3.build_surface(DuctedTail(), n_per_side=40, size_m=0.02)
    text = g3.stl_text(s)
    assert [line.split()[1] for line in text.splitlines() if line.startswith("solid")] == list(g3.REGIONS)
    assert text.count("facet normal") == sum(len(v) for v in s.triangles.values())


@pytest.mark.parametrize("plate, words", [
    (g3.Plate(0.2), "clearance"),
    (g3.Plate(0.0), "allowed: > 0"),
    (g3.Plate(float("nan")), "allowed: > 0"),
    (g3.Plate(0.005, margin_m=-1e-3), "margin"),
    (g3.Plate(0.005, edge="bevel"), "edge"),
])
def test_bad_plates_are_refused(plate, words):
    with pytest.raises(ValueError, match=words):
        g3.check_plate(OPTIMUM, plate)


def test_plate_thicker_than_the_gap_is_refused_for_the_baseline():
    clearance = DuctedTail().min_clearance_m()  # 0.2 m gap minus a 24 mm thick section: 176 mm
    g3.check_plate(DuctedTail(), g3.Plate(0.5 * clearance))
    with pytest.raises(ValueError, match="clearance"):
        g3.check_plate(DuctedTail(), g3.Plate(1.01 * clearance))


def test_gci_in_3d_uses_the_cube_root():
    from tailglide.cfd.study import grid_convergence

    # phi = 1 + h^2 exactly on N = 1000, 3375, 11390.625 (h = 0.1, 1/15 ... ratio 1.5): p = 2, phi_ext = 1
    n = [1000.0, 3375.0, 11390.625]
    h = [x ** (-1 / 3) for x in n]
    phi = [1 + x**2 for x in h]
    res = grid_convergence(phi[2], phi[1], phi[0], int(n[2]), int(n[1]), int(n[0]), dimension=3)
    assert res.r21 == pytest.approx(1.5, rel=1e-4) and res.order == pytest.approx(2.0, rel=1e-3)
    assert res.extrapolated == pytest.approx(1.0, abs=1e-5)
    with pytest.raises(ValueError, match="dimension"):
        grid_convergence(1, 1, 1, 3, 2, 1, dimension=4)


# -- dictionaries and logs ------------------------------------------------------------------------
LAYER_LOG = """Doing final balancing
patch faces    layers   overall thickness
                        [m]       [%]
----- -----    ------   ---       ---
upper 1056     1.81     0.00131   55.9
lower 1056     1.81     0.00131   55.9
plate 2262     0        0         0

Layer mesh : cells:25840  faces:84742  points:33222
"""


def test_layer_table_is_read_per_wall():
    from tailglide.cfd.snappy import parse_layers

    got = parse_layers(LAYER_LOG)
    assert got["upper"] == {"faces": 1056, "layers": 1.81, "thickness_m": 0.00131, "coverage_pct": 55.9}
    assert got["plate"]["coverage_pct"] == 0.0 and set(got) == {"upper", "lower", "plate"}


def test_mesh_dictionaries_place_the_box_and_the_point_outside_the_body():
    from tailglide.cfd.snappy import DOMAIN_C, LEVELS, SnappySpec, block_mesh_dict, domain_m, snappy_dict

    tail = DuctedTail()
    plate = g3.default_plate(tail)
    spec = SnappySpec(reynolds=8e5, level="medium")
    h0 = spec.background_m(tail.chord_m)
    assert LEVELS["coarse"] / LEVELS["medium"] == pytest.approx(LEVELS["medium"] / LEVELS["fine"])
    box = domain_m(tail.chord_m, h0)
    for (lo, hi), (lo_c, hi_c) in zip(box, DOMAIN_C):
        n = (hi - lo) / h0
        assert n == pytest.approx(round(n)) and lo == pytest.approx(lo_c * tail.chord_m)
        assert abs(hi - hi_c * tail.chord_m) <= 0.5 * h0
    text = snappy_dict(tail, plate, spec)
    loc = [float(v) for v in text.split("locationInMesh (")[1].split(")")[0].split()]
    assert box[0][0] < loc[0] < -tail.chord_m and 0 < loc[1] < box[1][1] and 0.5 * tail.gap_m < loc[2] < box[2][1]
    for name in g3.REGIONS:
        assert f"{name} {{ name {name}; }}" in text and f"{name} {{ nSurfaceLayers 3; }}" in text
    assert "symmetry { type symmetryPlane; faces ( (0 1 5 4) ); }" in block_mesh_dict(tail.chord_m, h0)


def test_snappy_keeps_every_face_within_checkmesh_skewness_limit():
    """checkMesh fails a mesh with any face, internal or boundary, of skewness > 4 (OpenFOAM's
    primitiveMesh::skewThreshold_); snappyHexMesh must be held to the same limit on both, or its
    snapping leaves wall faces that checkMesh then refuses (the optimum's medium mesh did, at 4.81)."""
    import re

    from tailglide.cfd.snappy import SnappySpec, snappy_dict

    for tail in (DuctedTail(), OPTIMUM):
        text = snappy_dict(tail, g3.default_plate(tail), SnappySpec(reynolds=8e5, level="medium"))
        got = {k: float(v) for k, v in re.findall(r"max(Boundary|Internal)Skewness\s+([\d.]+);", text)}
        assert set(got) == {"Boundary", "Internal"} and max(got.values()) <= 4.0


def test_case3d_reference_values_give_full_span_coefficients():
    from tailglide.cfd.case import Freestream
    from tailglide.cfd.case3d import drag_dir3d, function_objects3d, lift_dir3d, velocity3d

    tail = DuctedTail()
    fs = Freestream.from_flight(60.0, 500.0, 8.0, tail.chord_m)
    lift, drag, u = np.array(lift_dir3d(fs)), np.array(drag_dir3d(fs)), np.array(velocity3d(fs))
    assert np.dot(lift, drag) == pytest.approx(0, abs=1e-15) and np.allclose(u / 60.0, drag)
    assert np.allclose(np.cross(lift, drag), [0, 1, 0])  # pitchAxis (0 1 0): nose-up positive
    text = function_objects3d(["upper", "lower", "plate"], fs, tail)
    # half model: A_ref = S / 2, so C = F_half / (q S / 2) = F_full / (q S)
    assert text.count(f"Aref            {0.5 * tail.span_m * tail.chord_m:.10g};") == 4
    assert "pitchAxis       (0 1 0);" in text and "cuttingPlane" in text


def test_write_interval_divides_the_iteration_limit():
    from tailglide.cfd.polar3d import write_interval

    assert [write_interval(n) for n in (1500, 3000, 40, 60, 250, 97)] == [100, 100, 40, 60, 50, 97]


def test_resumed_force_histories_are_read_as_one(tmp_path):
    from tailglide.cfd.results import read_coefficients

    head = "# Time Cd Cs Cl CmRoll CmPitch CmYaw Cd(f) Cd(r) Cs(f) Cs(r) Cl(f) Cl(r)\n"
    for start, its in (("0", range(1, 106)), ("100", range(101, 151))):
        d = tmp_path / "postProcessing" / "coeffs_total" / start
        d.mkdir(parents=True)
        rows = "".join(f"{i} {0.1 + (start == '100') * 1e-3} 0 0.5 0 0.01 0 0 0 0 0 0 0\n" for i in its)
        (d / "coefficient.dat").write_text(head + rows)
    h = read_coefficients(tmp_path, "coeffs_total")
    assert np.array_equal(h["iteration"], np.arange(1, 151))
    assert np.all(h["Cd"][100:] == 0.101) and np.all(h["Cd"][:100] == 0.1)  # the restart replaces 101..105


def test_last_residuals_reads_the_last_complete_iteration(tmp_path):
    from tailglide.cfd.results import last_residuals

    log = tmp_path / "log.simpleFoam"
    block = ("Time = {n}\n\nsmoothSolver:  Solving for Ux, Initial residual = {r}, Final residual = 1e-9, "
             "No Iterations 3\nGAMG:  Solving for p, Initial residual = {q}, Final residual = 1e-9, No Iterations 9\n"
             "GAMG:  Solving for p, Initial residual = 0.5, Final residual = 1e-9, No Iterations 2\n")
    log.write_text(block.format(n=1, r=0.1, q=0.2) + block.format(n=2, r=0.01, q=0.02) + "Time = 3\n\nsmooth")
    assert last_residuals(log) == {"Ux": 0.01, "p": 0.02}
    assert last_residuals(tmp_path / "missing") == {}

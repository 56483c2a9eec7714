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

"""The full 3-D model in sideslip, without OpenFOAM: the solid (gmsh), the dictionaries, the case
files, the body-axis coefficients from the force files, the derivatives, and the CLI's checks.

References: the full solid's volume against twice the half model's minus the part of its sections
that reaches through the symmetry plane (a second construction of the same body); the freestream
and body axes against :mod:`tailglide.aero.lateral`'s ``onset_velocity`` (the same convention
written independently there); coefficients of a hand-made force and moment in closed form; the
central difference of a linear C(beta) exact.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from tailglide.cfd import geometry3d as g3
from tailglide.cfd.case import Freestream
from tailglide.cli.app import app
from tailglide.geometry import DuctedTail

WALLS = ["upper", "lower", "plate"]
runner = CliRunner()


def test_full_solid_is_two_halves():
    pytest.importorskip("gmsh")
    tail = DuctedTail()
    half = g3.build_surface(tail, size_m=0.01)
    full = g3.build_surface(tail, size_m=0.01, full=True)
    assert full.open_edges() == 0 and full.overlap_m == 0.0
    through = 2 * g3.section_area_m2(tail, 100) * half.overlap_m  # both sections, y in [-overlap, 0]
    assert full.volume_m3() == pytest.approx(2 * (half.volume_m3() - through), rel=1e-9)
    lo, hi = full.bounds("plate")
    t = g3.default_plate(tail).thickness_m
    assert lo[1] == pytest.approx(-0.5 * tail.span_m - t) and hi[1] == pytest.approx(0.5 * tail.span_m + t)


def test_full_mesh_dictionaries_have_no_symmetry_plane():
    from tailglide.cfd.snappy import SnappySpec, block_mesh_dict, domain_m, snappy_dict

    tail = DuctedTail()
    spec = SnappySpec(reynolds=8e5, level="coarse", full=True)
    h0 = spec.background_m(tail.chord_m)
    (_, _), (y0, y1), (_, _) = domain_m(tail.chord_m, h0, full=True)
    assert y0 == pytest.approx(-y1) and y1 >= 3.5 * tail.chord_m
    text = block_mesh_dict(tail.chord_m, h0, full=True)
    assert "symmetry" not in text and "faces ( (0 1 5 4) (0 4 7 3)" in text
    snappy = snappy_dict(tail, g3.default_plate(tail), spec)
    assert "vortex2" in snappy and "vortex " in snappy  # a plate-vortex box at each plate


def test_full_case_files_carry_the_sideslip(tmp_path):
    from tailglide.aero.lateral import onset_velocity
    from tailglide.cfd.case3d import write_case3d

    tail = DuctedTail()
    fs = Freestream.from_flight(60.0, 500.0, 2.0, tail.chord_m)
    write_case3d(tmp_path, WALLS, fs, tail, beta_deg=4.0, full=True)
    u = onset_velocity(np.zeros((1, 3)), np.zeros(3), math.radians(2.0), math.radians(4.0), 0, 0, 0, 0.2, 0.2)[0]
    text = (tmp_path / "0" / "U").read_text()
    assert "symmetry" not in text
    far = [float(v) for v in re.search(r"freestreamValue uniform \(([^)]*)\)", text).group(1).split()]
    assert np.allclose(far, 60.0 * u, rtol=1e-9)
    fo = (tmp_path / "system" / "controlDict").read_text()
    assert fo.count(f"Aref            {tail.span_m * tail.chord_m:.10g};") == 4  # the whole S = b c
    drag = [float(v) for v in re.search(r"dragDir\s+\(([^)]*)\)", fo).group(1).split()]
    assert np.allclose(drag, u, rtol=1e-9)
    with pytest.raises(ValueError, match="allowed only on the full model"):
        write_case3d(tmp_path / "half", WALLS, fs, tail, beta_deg=4.0)


def test_body_coefficients_in_closed_form():
    from tailglide.cfd.sideslip3d import body_coefficients

    tail = DuctedTail()
    fs = Freestream.from_flight(60.0, 500.0, 0.0, tail.chord_m)
    qs = 0.5 * fs.density_kg_m3 * 60.0**2 * tail.span_m * tail.chord_m
    # side force to the left (-y, tail frame = body frame in y) and a tail-frame moment about +z
    # (nose, at -x, swung to +y: to the right, a positive yawing moment N = -M_z_tail ... negative here)
    c = body_coefficients([3.0, -2.0, 5.0], [0.4, 0.1, 0.3], fs, tail)
    assert c["CX"] == pytest.approx(-3.0 / qs) and c["CZ"] == pytest.approx(-5.0 / qs)
    assert c["CY"] == pytest.approx(-2.0 / qs)
    assert c["Cl"] == pytest.approx(-0.4 / (qs * tail.span_m)) and c["Cn"] == pytest.approx(-0.3 / (qs * tail.span_m))
    assert c["Cm"] == pytest.approx(0.1 / (qs * tail.chord_m))


def _force_files(case, name, forces, moments):
    d = case / "postProcessing" / name / "0"
    d.mkdir(parents=True)
    head = "# Time (total_x total_y total_z) (pressure_x ...) (viscous_x ...)\n"
    for fname, rows in (("force.dat", forces), ("moment.dat", moments)):
        (d / fname).write_text(head + "".join(f"{i + 1}\t({r[0]} {r[1]} {r[2]})\t(0 0 0)\t(0 0 0)\n"
                                              for i, r in enumerate(rows)))


def test_lateral_coefficients_sum_the_walls_over_the_window(tmp_path):
    from tailglide.cfd.sideslip3d import body_coefficients, lateral_coefficients

    tail = DuctedTail()
    fs = Freestream.from_flight(60.0, 500.0, 0.0, tail.chord_m)
    n = 50
    for k, w in enumerate(WALLS):  # the side force of each wall ramps; the last 10 iterations are averaged
        _force_files(tmp_path, f"forces_{w}", [(0.0, -(k + 1) * (1 + i / n), 0.0) for i in range(n)],
                     [(0.0, 0.0, 0.1 * (k + 1)) for _ in range(n)])
    got = lateral_coefficients(tmp_path, WALLS, fs, tail, window=10)
    fy = -6.0 * np.mean([1 + i / n for i in range(n - 10, n)])
    ref = body_coefficients([0.0, fy, 0.0], [0.0, 0.0, 0.6], fs, tail)
    assert got["CY"] == pytest.approx(ref["CY"], rel=1e-12) and got["Cn"] == pytest.approx(ref["Cn"], rel=1e-12)
    assert got["CY_spread"] == pytest.approx(abs(body_coefficients([0, 6.0 * 9 / n, 0], [0, 0, 0], fs, tail)["CY"]))


def test_derivatives_central_and_one_sided():
    from tailglide.cfd.sideslip3d import derivatives

    def point(beta, status="converged"):
        b = math.radians(beta)
        return {"alpha_deg": 0.0, "beta_deg": beta, "status": status, "CY": -3.9 * b, "Cl": 0.01 * b,
                "Cn": -0.25 * b + 0.002}

    d = derivatives([point(4.0), point(-4.0), point(2.0)])[0]
    assert (d["beta_low_deg"], d["beta_high_deg"]) == (-4.0, 4.0)
    assert d["CY_beta"] == pytest.approx(-3.9) and d["Cn_beta"] == pytest.approx(-0.25)
    d = derivatives([point(4.0), point(0.0), point(-4.0, "not converged")])[0]
    assert (d["beta_low_deg"], d["beta_high_deg"]) == (0.0, 4.0) and d["Cl_beta"] == pytest.approx(0.01)
    d = derivatives([point(4.0)])[0]  # with its mirror image, C(-beta) = -C(beta): exact for this odd C
    assert d["mirrored"] and (d["beta_low_deg"], d["beta_high_deg"]) == (-4.0, 4.0)
    assert d["CY_beta"] == pytest.approx(-3.9) and d["Cn_beta"] == pytest.approx(-0.25 + 0.002 / math.radians(4.0))
    assert derivatives([point(4.0)], mirror=False) == [] and derivatives([point(0.0)]) == []


@pytest.mark.parametrize("extra, words", [
    (["--dimension", "3", "--beta", "20"], "--beta: 20 deg: allowed for a steady 3-D RANS: -15 to 15 deg"),
    (["--beta", "4"], "--beta: allowed only with --dimension 3"),
    (["--dimension", "3", "--beta", "4,x"], "--beta"),
])
def test_beta_is_checked_before_writing(tmp_path, extra, words):
    out = tmp_path / "run"
    result = runner.invoke(app, ["cfd", "run", "--alpha", "0", "--out", str(out), *extra])
    assert result.exit_code == 2, result.output
    assert words in result.output and result.output.count("error:") == 1
    assert not out.exists()


@pytest.mark.parametrize("alpha_deg", [0.0, 6.0])
def test_moving_the_derivatives_to_the_cg_matches_the_lattice_there(alpha_deg):
    """The lattice solved about another point (its own moment sums) against the origin's
    derivatives moved there by about_point (M_P = M_O - P x F)."""
    from tailglide.aero.lateral import duct_lateral_derivatives
    from tailglide.cfd.sideslip3d import about_point

    tail = DuctedTail()
    cg = (-0.0328, 0.015)
    at_origin = duct_lateral_derivatives(tail, (0.0, 0.0), math.radians(alpha_deg))
    at_cg = duct_lateral_derivatives(tail, cg, math.radians(alpha_deg))
    moved = about_point({k: at_origin[k] for k in ("CY_beta", "Cl_beta", "Cn_beta")}, cg, tail)
    for key in ("CY_beta", "Cl_beta", "Cn_beta"):
        assert moved[key] == pytest.approx(at_cg[key], abs=1e-6 + 1e-6 * abs(at_cg[key]))


def test_progress_measures_this_runs_iterations():
    """A resumed case at iteration 1600 whose run has taken 30 s for its first 60 iterations: 0.5 s
    per iteration, not 30 s over 1600 (the estimate the history's first iteration would give)."""
    from tailglide.cli.cfd3d import Progress

    p = Progress(2000)
    assert p.seconds_per_iteration(12.0, 1540, 2.0) == pytest.approx(2.0 / 1540)  # first poll: no rate yet
    assert p.seconds_per_iteration(12.0, 1600, 32.0) == pytest.approx(0.5)

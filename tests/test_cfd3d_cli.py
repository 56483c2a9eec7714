"""``tailglide cfd ... --dimension 3``: bad input gets one ``error:`` line and exit code 2 before
anything is written (no OpenFOAM needed: the checks come before the tools), and the study's
``--summary`` reads finished levels back into the shipped tables."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from tailglide.cli.app import app

runner = CliRunner()


@pytest.mark.parametrize("extra, words", [
    (["--plate-thickness", "300"], "plate thickness = 300 mm: allowed: > 0 and below the sections' clearance"),
    (["--plate-thickness", "0"], "--plate-thickness"),
    (["--plate-edge", "bevel"], "plate edge = 'bevel': allowed: round, square"),
    (["--alpha", "0,25"], "25 deg: allowed for a steady 3-D RANS: -20 to 20 deg"),
    (["--level", "rough"], "--level = 'rough': allowed for --dimension 3: smoke, coarse, medium, fine"),
    (["--single", "0012"], "allowed only with --dimension 2"),
])
def test_run_refuses_bad_input_before_writing(tmp_path, extra, words):
    out = tmp_path / "run"
    result = runner.invoke(app, ["cfd", "run", "--dimension", "3", "--out", str(out), *extra])
    assert result.exit_code == 2, result.output
    assert words in result.output and result.output.count("error:") == 1
    assert not out.exists()


def test_dimension_must_be_2_or_3(tmp_path):
    result = runner.invoke(app, ["cfd", "mesh", "--dimension", "4", "--out", str(tmp_path / "m")])
    assert result.exit_code == 2 and "--dimension = 4: allowed: a whole number in [2, 3]" in result.output
    assert not (tmp_path / "m").exists()


def test_study_refuses_an_unknown_level(tmp_path):
    out = tmp_path / "study"
    result = runner.invoke(app, ["cfd", "mesh-study", "--dimension", "3", "--levels", "coarse,huge", "--out", str(out)])
    assert result.exit_code == 2 and "--level = 'huge'" in result.output and not out.exists()


def _level(out, level, cells, cl, cd, status="converged"):
    point = {"alpha_deg": 8.0, "status": status, "message": "", "iterations": 300, "CL": cl, "CD": cd, "Cm": 0.03,
             "elements": {"upper": {"CL": 0.3 * cl, "CD": 0.3 * cd, "Cm": 0.0},
                          "lower": {"CL": 0.7 * cl, "CD": 0.5 * cd, "Cm": 0.0},
                          "plate": {"CL": 0.0, "CD": 0.2 * cd, "Cm": 0.0}},
             "y_plus": {"upper": {"min": 1.0, "max": 300.0, "mean": 60.0}}, "wall_time_s": 150.0}
    mesh = {"quality": {"ok": True, "cells": cells, "max_non_orthogonality_deg": 61.0},
            "layers": {"upper": {"coverage_pct": 56.0}}, "mesh_time_s": 50.0}
    (out / level).mkdir(parents=True)
    (out / level / "summary.json").write_text(json.dumps({"mesh": mesh, "points": [point]}))


def test_summary_writes_levels_and_gci_tables(tmp_path):
    from tailglide.cfd.study import grid_convergence

    out, data = tmp_path / "study", tmp_path / "data"
    # CL = 0.5 + 40 h^2 with h = N^(-1/3): second order, extrapolated 0.5
    values = {lvl: (n, 0.5 + 40 * n ** (-2 / 3)) for lvl, n in (("coarse", 26000), ("medium", 57000), ("fine", 125000))}
    _level(out, "coarse", values["coarse"][0], values["coarse"][1], 0.134)
    result = runner.invoke(app, ["cfd", "mesh-study", "--dimension", "3", "--out", str(out), "--summary",
                                 "--data-dir", str(data)])
    assert result.exit_code == 0, result.output
    assert (data / "mesh_levels.csv").is_file() and not (data / "mesh_study.csv").exists()
    assert "needs all three levels converged" in result.output
    for lvl in ("medium", "fine"):
        _level(out, lvl, values[lvl][0], values[lvl][1], 0.130)
    result = runner.invoke(app, ["cfd", "mesh-study", "--dimension", "3", "--out", str(out), "--summary",
                                 "--data-dir", str(data)])
    assert result.exit_code == 0, result.output
    rows = (data / "mesh_study.csv").read_text().splitlines()
    assert rows[0] == "mesh,cells,CL,CD,paper CL,paper CD" and rows[1].startswith("coarse,26000,")
    ref = grid_convergence(values["fine"][1], values["medium"][1], values["coarse"][1], 125000, 57000, 26000,
                           dimension=3)
    assert ref.order == pytest.approx(2.0, rel=1e-6) and ref.extrapolated == pytest.approx(0.5, abs=1e-9)
    assert f"extrapolated,,{ref.extrapolated:.4f}" in rows[4]
    gci = json.loads((data / "mesh_study_gci.json").read_text())
    assert gci["gci"]["CL"]["order"] == pytest.approx(2.0, rel=1e-6)
    levels = (data / "mesh_levels.csv").read_text().splitlines()
    assert len(levels) == 4 and ",OK," in levels[1] and ",0.5," in levels[1]  # 150 s / 300 iterations


def test_summary_without_levels_is_an_error(tmp_path):
    result = runner.invoke(app, ["cfd", "mesh-study", "--dimension", "3", "--out", str(tmp_path), "--summary"])
    assert result.exit_code == 2 and "no finished level" in result.output


def test_readme_3d_numbers_are_the_shipped_data():
    """README, "3-D RANS of the duct": the mesh study's table (cells, CL, CD to four decimals, the
    extrapolated lift and its GCI) and the plate's drag are those of the shipped
    docs/data/cfd3d/mesh_levels.csv and mesh_study.csv (written by ``mesh-study --dimension 3 --summary``)."""
    import csv
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    with open(root / "docs" / "data" / "cfd3d" / "mesh_levels.csv") as fh:
        rows = {r["mesh"]: r for r in csv.DictReader(fh)}
    with open(root / "docs" / "data" / "cfd3d" / "mesh_study.csv") as fh:
        study = {r["mesh"]: r for r in csv.DictReader(fh)}
    readme = (root / "README.md").read_text()
    for level in ("coarse", "medium", "fine"):
        r = rows[level]
        assert r["checkMesh"] == "OK"
        assert (f"| {level} | {int(r['cells']):,} | {float(r['CL']):.4f} | {float(r['CD']):.4f} |") in readme
    ext, gci = study["extrapolated"], study["GCI fine"]
    assert f"| {float(ext['CL']):.4f}, {gci['CL'].replace(' ', ' ')} |" in readme
    assert f"not converged (GCI {float(gci['CD'].split()[0]):.0f} %)" in readme
    assert f"the 5 mm plates carry {float(rows['fine']['CD plate']):.3f}" in " ".join(readme.split())
    # the reference-area table of "Built-in aerodynamics, and the 2-D / 3-D question": the fine level
    fine = rows["fine"]
    assert f"drag not mesh-converged) | {float(fine['CL']):.4f} | {float(fine['CD']):.4f} |" in readme
    assert f"settles the lift: {float(fine['CL']):.3f} at 8°" in " ".join(readme.split())


def test_campaign_with_an_unreachable_cluster_writes_nothing(tmp_path):
    import socket

    with socket.socket() as s:  # a free port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    out = tmp_path / "c"
    result = runner.invoke(app, ["cfd", "campaign", "--dimension", "3", "--out", str(out), "--shapes", "1,0",
                                 "--alpha", "8", "--scheduler", f"tcp://127.0.0.1:{port}"])
    assert result.exit_code == 2, result.output
    assert "cannot reach a Dask scheduler" in result.output
    assert not (out / "campaign.json").exists()


def test_mfk_keeps_2d_and_3d_samples_apart(tmp_path):
    """3-D samples (whole tail on S = b c) and 2-D ones (per unit span) are different quantities:
    ``cfd mfk`` takes 3-D polars only with --dimension 3 (low fidelity: the built-in 3-D model)."""
    from tailglide.cfd.campaign_data import polar_samples

    polar = tmp_path / "polar3d"
    polar.mkdir()
    points = [{"alpha_deg": a, "status": "converged", "reynolds": 7.9e5, "CL": 0.06 * a, "CD": 0.06, "Cm": 0.0}
              for a in (0.0, 4.0, 8.0)]
    summary = {"dimension": 3, "source": "3-D RANS test", "points": points,
               "geometry": {"tail": {"airfoil": "0012", "chord_m": 0.2, "span_m": 0.2, "gap_m": 0.2, "stagger_m": 0.0}},
               "freestream": {"speed_m_s": 60.0, "altitude_m": 500.0}}
    (polar / "summary.json").write_text(json.dumps(summary))
    assert polar_samples(polar).attrs["dimension"] == 3
    out = tmp_path / "mfk.nc"
    result = runner.invoke(app, ["cfd", "mfk", str(polar), "--out", str(out)])
    assert result.exit_code == 2 and "3-D CFD samples; allowed with --dimension 2: 2-D ones" in result.output
    assert not out.exists()


def _fake_case(case, tail):
    """The surfaces output a finished 3-D case writes (raw, face centres), with a made-up flow."""
    d = case / "postProcessing" / "surfaces" / "211"
    d.mkdir(parents=True)
    g = np.linspace(-0.3, 0.6, 25)
    a, b = np.meshgrid(g, g)
    a, b = a.ravel(), b.ravel()
    u = np.column_stack([60 + 5 * np.exp(-b**2 / 0.01), 0 * a, 8.4 + 0 * a])
    for name, xyz in (("midspan", np.column_stack([a, 0 * a, b])), ("nearplate", np.column_stack([a, 0.08 + 0 * a, b])),
                      ("crossflow", np.column_stack([0.25 + 0 * a, a + 0.3, b]))):
        np.savetxt(d / f"U_{name}.raw", np.column_stack([xyz, u]), header="x y z U_x U_y U_z")
    top = np.column_stack([np.linspace(-0.05, 0.15, 50), np.linspace(0, 0.1, 50), np.full(50, 0.105)])
    np.savetxt(d / "p_walls.raw", np.column_stack([top, -300 * np.ones(50)]), header="x y z p")





def test_report_script_ships_tables_and_figures(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    from tailglide.geometry import DuctedTail

    root = Path(__file__).resolve().parents[1]
    runs, out = tmp_path / "runs", tmp_path / "docs"
    study = runs / "study"
    _level(study, "coarse", 26000, 0.50, 0.134)
    summary = json.loads((study / "coarse" / "summary.json").read_text())
    case = study / "coarse" / "alpha_+08.00"
    _fake_case(case, DuctedTail())
    tail = {"airfoil": "0012", "chord_m": 0.2, "span_m": 0.2, "gap_m": 0.2, "stagger_m": 0.0}
    summary["points"][0]["case_dir"] = str(case)
    summary.update(geometry={"tail": tail}, freestream={"speed_m_s": 60.0})
    (study / "coarse" / "summary.json").write_text(json.dumps(summary))
    polar = runs / "polar_baseline_coarse"
    polar.mkdir()
    points = [{**summary["points"][0], "alpha_deg": a, "CL": 0.06 * a, "reynolds": 7.9e5} for a in (0.0, 8.0)]
    (polar / "summary.json").write_text(json.dumps({**summary, "points": points}))
    (polar / "points.csv").write_text("alpha_deg,status,CL,CD,Cm\n0.0,converged,0,0.06,0\n8.0,converged,0.48,0.13,0\n")
    (polar / "table.csv").write_text("alpha_deg,CL,CD,Cm\n0.0,0.0,0.06,0.0\n8.0,0.48,0.13,0.0\n")
    p = subprocess.run([sys.executable, str(root / "scripts" / "make_cfd3d_report.py"), "--runs", str(runs),
                        "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    for name in ("data/cfd3d/mesh_levels.csv", "data/cfd3d/polar_baseline_coarse.csv",
                 "data/cfd3d/polar_baseline_coarse_table.csv", "cfd3d_fields_study_coarse_8deg.png",
                 "cfd3d_fields_baseline_coarse_8deg.png", "cfd3d_vs_builtin.png"):
        assert (out / name).is_file(), (name, p.stdout)
    assert "baseline_coarse alpha 8: 3-D RANS CL 0.4800" in p.stdout
    mirrored = (out / "data/cfd3d/polar_baseline_coarse_mirrored_table.csv").read_text().splitlines()
    assert mirrored[3] == "-8.0,-0.48,0.13,-0.0"
    assert "baseline flown on built-in 3d: range 486.2 m, height 88.7 m" in p.stdout  # README, 2-D / 3-D question


def test_readme_3d_polar_and_flight_are_the_shipped_data():
    """README, "3-D polar of the baseline": the table rows are the shipped
    docs/data/cfd3d/polar_baseline_coarse.csv (four decimals), and the flight on its mirrored table
    (docs/data/cfd3d/polar_baseline_coarse_mirrored_table.csv, the built-in 3-D model's pitch
    damping) gives the README's range and height at T_b (0.1 m)."""
    import csv
    from pathlib import Path

    import tailglide
    from tailglide.flight.setup import resolve_aero

    root = Path(__file__).resolve().parents[1]
    data = root / "docs" / "data" / "cfd3d"
    with open(data / "polar_baseline_coarse.csv") as fh:
        rows = {float(r["alpha_deg"]): r for r in csv.DictReader(fh)}
    readme = (root / "README.md").read_text()
    for alpha in (0.0, 4.0, 8.0):
        r = rows[alpha]
        assert r["status"] == "converged"
        values = [float(r[k]) for k in ("CL", "CD", "Cm")]
        cells = " | ".join(f"{0.0 if abs(v) < 5e-5 else v:.4f}" for v in values)
        assert f"| {alpha:g}° | {cells} |" in readme
    assert rows[12.0]["status"] == "not converged"
    sc = tailglide.load_scenario(root / "examples" / "paper_baseline.toml")
    cmq = resolve_aero(sc.replace(aero={"span_model": "3d"}))[0].cmq_per_rad
    table = data / "polar_baseline_coarse_mirrored_table.csv"
    a = tailglide.simulate(sc.replace(aero={"source": "table", "table": str(table), "cmq_per_rad": cmq})).attrs
    text = f"**{a['range_at_crossing_m']:.1f} m / {a['height_at_crossing_m']:.1f} m** on the 3-D RANS table"
    assert text in " ".join(readme.split())


def test_readme_3d_optimum_polar_is_the_shipped_data():
    """README, "The paper's optimum": the rows are the shipped docs/data/cfd3d/polar_optimum_coarse.csv."""
    import csv
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    with open(root / "docs" / "data" / "cfd3d" / "polar_optimum_coarse.csv") as fh:
        rows = {float(r["alpha_deg"]): r for r in csv.DictReader(fh)}
    readme = (root / "README.md").read_text()
    for alpha in (0.0, 4.0, 8.0):
        r = rows[alpha]
        assert r["status"] == "converged"
        cells = " | ".join(f"{float(r[k]):.4f}" for k in ("CL", "CD", "Cm"))
        assert f"| {alpha:g}° | {cells} |" in readme


def test_readme_like_for_like_builtin_3d_numbers():
    """README, "3-D polar of the baseline": the built-in 3-D model with turbulent sections (like for
    like with the fully turbulent RANS) at 4 and 8 deg, 60 m/s, 500 m, four decimals. May change
    when the built-in model or its turbulent section tables change (regression values)."""
    import math
    from pathlib import Path

    from tailglide.aero.builtin import builtin_aero
    from tailglide.atmosphere import standard_atmosphere
    from tailglide.geometry import DuctedTail

    air = standard_atmosphere(500.0)
    re = float(air.density_kg_m3 * 60.0 * 0.2 / air.dynamic_viscosity_pa_s)
    readme = " ".join((Path(__file__).resolve().parents[1] / "README.md").read_text().split())

    def coefficients(tail):
        table = builtin_aero(tail, span_model="3d", transition="turbulent").table
        return table.coefficients([math.radians(4.0), math.radians(8.0)], [re, re])

    cl, cd, _ = coefficients(DuctedTail())
    assert f"gives CL {cl[0]:.4f} / {cl[1]:.4f} and CD {cd[0]:.4f} / {cd[1]:.4f} at 4° / 8°" in readme
    assert round(100 * (1 - cl[1] / 0.5371), 1) == 4.0  # "4.0 % below the fine level's 0.5371"
    cl, _, _ = coefficients(DuctedTail(gap_m=0.389 * 0.2, stagger_m=-0.848 * 0.2))
    assert f"for the paper's optimum CL {cl[0]:.4f} / {cl[1]:.4f}" in readme


def test_readme_3d_medium_polar_is_the_shipped_data():
    """README, the medium-level polar of the baseline: rows and the elements' lifts at 0 deg are
    those of the shipped docs/data/cfd3d/polar_baseline_medium.csv (four decimals)."""
    import csv
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    with open(root / "docs" / "data" / "cfd3d" / "polar_baseline_medium.csv") as fh:
        rows = {float(r["alpha_deg"]): r for r in csv.DictReader(fh)}
    readme = (root / "README.md").read_text()
    for alpha in (0.0, 4.0, 8.0):
        r = rows[alpha]
        assert r["status"] == "converged"
        assert f"| {alpha:g}° | {float(r['CL']):.4f} | {float(r['CD']):.4f} | {float(r['Cm']):.4f} |" in readme
    zero = rows[0.0]
    text = " ".join(readme.split())
    assert f"upper {float(zero['CL_upper']):.4f}, lower +{float(zero['CL_lower']):.4f}" in text.replace("−", "-")

"""Section polars corrected to the project's own RANS (tailglide.aero.sections_rans,
``[aero] section_data = "rans"``): the construction rules, the shipped RANS polar, errors, and the
built-in model's held-out score with them.

References: the shipped RANS cases themselves (src/tailglide/aero/data/sections_rans_naca0012.csv,
``python scripts/make_rans_sections.py``; OpenFOAM k-omega SST, fully turbulent, coarse level):
the corrected polar must return them exactly at their angles and Reynolds numbers; the symmetry
of the NACA 0012 (cl and cm odd in alpha, cd even); the turbulent NeuralFoil polar outside the
RANS's range. The RANS-against-NeuralFoil numbers and the scores are regression values of shipped
data: they change when the RANS file or the model changes (and the README with them)."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tailglide.aero import moment_budget, sections_rans, validation
from tailglide.aero.builtin import builtin_aero
from tailglide.aero.sections_rans import section_data_polar
from tailglide.config import scenario_from_dict
from tailglide.errors import AeroDataError, ScenarioError
from tailglide.geometry import DuctedTail

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "docs" / "data" / "cfd_16shapes_cases.csv"
RE_CAMPAIGN = 789739.9446515657
DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def polars():
    return section_data_polar("0012", "turbulent", "rans"), section_data_polar("0012", "turbulent")


def test_shipped_cases_cover_the_reynolds_numbers_and_the_attached_range():
    """Five Reynolds numbers 2e5 .. 3.2e6, alpha 1..16 deg run at each; converged without a gap
    from 1 deg to at least 10 deg at each and to 15 deg at the campaign's (steady SIMPLE stops
    converging towards stall: at 16 deg there, from 11 deg at 2e5)."""
    points = sections_rans.read_points()["0012"]
    assert sorted(round(re, -4) for re in points) == [2e5, 4e5, 7.9e5, 1.6e6, 3.2e6]
    for re, by_alpha in points.items():
        assert sorted(by_alpha) == [float(a) for a in range(1, 17)]
        angles, _ = sections_rans.attached_run(by_alpha)
        assert angles[0] == 1.0 and angles[-1] >= 10.0, re
    assert sections_rans.attached_run(points[RE_CAMPAIGN])[0][-1] == 15.0


def test_polar_is_the_rans_at_its_cases(polars):
    rans, _ = polars
    for re, by_alpha in sections_rans.read_points()["0012"].items():
        angles, values = sections_rans.attached_run(by_alpha)
        got = np.column_stack(rans.coefficients(angles * DEG, re))
        np.testing.assert_allclose(got, values, rtol=0, atol=1e-12)


def test_symmetry_and_the_fade_to_neuralfoil(polars):
    """cl and cm odd, cd even in alpha (the NeuralFoil polar is); beyond the last converged angle
    + FADE_DEG the polar is NeuralFoil's again, and halfway the increment is halved."""
    rans, nf = polars
    a = np.radians(np.arange(0.25, 30.0, 0.5))
    for re in (2.0e5, RE_CAMPAIGN, 3.2e6):
        d_pos = np.array(rans.coefficients(a, re)) - np.array(nf.coefficients(a, re))
        d_neg = np.array(rans.coefficients(-a, re)) - np.array(nf.coefficients(-a, re))
        np.testing.assert_allclose(d_neg, d_pos * np.array([-1.0, 1.0, -1.0])[:, None], atol=1e-12)
    last = sections_rans.attached_run(sections_rans.read_points()["0012"][RE_CAMPAIGN])[0][-1]
    far = np.radians(np.arange(last + sections_rans.FADE_DEG, 180.0, 0.5))
    np.testing.assert_array_equal(np.array(rans.coefficients(far, RE_CAMPAIGN)),
                                  np.array(nf.coefficients(far, RE_CAMPAIGN)))
    at_last = np.array(rans.coefficients(last * DEG, RE_CAMPAIGN)) - np.array(nf.coefficients(last * DEG, RE_CAMPAIGN))
    mid = (last + 0.5 * sections_rans.FADE_DEG) * DEG
    halfway = np.array(rans.coefficients(mid, RE_CAMPAIGN)) - np.array(nf.coefficients(mid, RE_CAMPAIGN))
    np.testing.assert_allclose(halfway, 0.5 * at_last, atol=1e-12)


def test_reynolds_numbers_beyond_the_rans_take_the_nearest_increment(polars):
    rans, nf = polars
    a = np.radians([2.0, 6.0, 10.0])
    points = sections_rans.read_points()["0012"]
    for inside, outside in ((min(points), 3.0e4), (max(points), 5.0e6)):
        inc_in = np.array(rans.coefficients(a, inside)) - np.array(nf.coefficients(a, inside))
        inc_out = np.array(rans.coefficients(a, outside)) - np.array(nf.coefficients(a, outside))
        np.testing.assert_allclose(inc_out, inc_in, atol=1e-12)


def test_grid_arrays_agree_with_the_lookup(polars):
    """The arrays on the polar's own grid hold the same sum (exact at the grid's nodes where the
    increment's Reynolds interpolation is linear in both)."""
    rans, _ = polars
    j = int(np.argmin(np.abs(rans.log10_reynolds - math.log10(RE_CAMPAIGN))))
    re = 10.0 ** rans.log10_reynolds[j]
    got = rans.coefficients(rans.alpha_rad, re)
    for k, array in enumerate((rans.cl, rans.cd, rans.cm)):
        np.testing.assert_allclose(got[k], array[j], atol=1e-12)


def test_sst_moment_and_lift_against_neuralfoil(polars):
    """The disagreement the option exists for (README): at the campaign's Reynolds number SST's
    viscous moment is 1.5-2x below NeuralFoil's at 8-12 deg, and its lift is above it from 11 deg."""
    rans, nf = polars
    a = np.radians([8.0, 10.0, 12.0])
    cm_r, cm_n = rans.coefficients(a, RE_CAMPAIGN)[2], nf.coefficients(a, RE_CAMPAIGN)[2]
    assert np.all((cm_n / cm_r > 1.5) & (cm_n / cm_r < 2.2))
    b = np.radians([11.0, 12.0, 13.0, 14.0])
    assert np.all(rans.coefficients(b, RE_CAMPAIGN)[0] > nf.coefficients(b, RE_CAMPAIGN)[0] + 0.03)
    assert rans.alpha_stall_rad(RE_CAMPAIGN) > nf.alpha_stall_rad(RE_CAMPAIGN) - 1e-9


def test_settings_and_errors():
    base = {"shape": {"l1_c": 1.0, "l2_c": 0.0}}
    s = scenario_from_dict({**base, "aero": {"transition": "turbulent", "section_data": "rans"}})
    assert s.aero.section_data == "rans" and scenario_from_dict(base).aero.section_data == "neuralfoil"
    with pytest.raises(ScenarioError, match="section_data = 'rans' with transition = 'free'"):
        scenario_from_dict({**base, "aero": {"section_data": "rans"}})
    with pytest.raises(ScenarioError, match="section_data"):
        scenario_from_dict({**base, "aero": {"transition": "turbulent", "section_data": "xfoil"}})
    tail = DuctedTail(chord_m=0.2, gap_m=0.2, stagger_m=0.0)
    with pytest.raises(ValueError, match="allowed: transition = 'turbulent'"):
        builtin_aero(tail, section_data="rans")
    with pytest.raises(ValueError, match="section_data = 'cfd': allowed: neuralfoil, rans"):
        builtin_aero(tail, transition="turbulent", section_data="cfd")
    with pytest.raises(AeroDataError, match="NACA 2412.*shipped: NACA 0012"):
        section_data_polar("2412", "turbulent", "rans")


def test_tables_differ_only_by_the_sections():
    """The RANS sections change the table (the source says so) and cache apart from NeuralFoil's."""
    tail = DuctedTail(chord_m=0.2, gap_m=0.2, stagger_m=0.0)
    a = builtin_aero(tail, span_model="2d", transition="turbulent").table
    b = builtin_aero(tail, span_model="2d", transition="turbulent", section_data="rans").table
    assert "rans sections" in b.source and "rans sections" not in a.source
    cm_a = a.coefficients([10 * DEG], [RE_CAMPAIGN])[2][0]
    cm_b = b.coefficients([10 * DEG], [RE_CAMPAIGN])[2][0]
    assert cm_b < cm_a - 0.005  # SST's smaller section moment


@pytest.fixture(scope="module")
def scored():
    return {f"turbulent, rans sections{' + coupling' if c != 'none' else ''}":
            validation.compare(CASES, transition="turbulent", coupling=c, section_data="rans")
            for c in ("none", "circulation")}


def test_held_out_score_with_rans_sections(scored):
    """Held-out shapes (32 points), RANS sections: Cm within 0.01 at 23 without the coupling (17
    with NeuralFoil's), 26 with it (25 with NeuralFoil's); CL and CD as with NeuralFoil's (28, 32);
    with the coupling rms Cm error 0.0080 (as with NeuralFoil's), worst 0.0234 (0.0166)."""
    counts = {name: tuple(sum(getattr(p, k) for p in pts if p.part == "held-out") for k in ("cl_ok", "cd_ok", "cm_ok"))
              for name, pts in scored.items()}
    assert list(counts.values()) == [(28, 32, 23), (28, 32, 26)]
    none, coupled = (validation.score(pts, "held-out") for pts in scored.values())
    assert none["cm_abs_rms"] == pytest.approx(0.0125, abs=5e-5)
    assert coupled["cm_abs_rms"] == pytest.approx(0.0080, abs=5e-5)
    assert coupled["cm_abs_max"] == pytest.approx(0.0234, abs=5e-5)


def test_readme_prints_the_rans_section_tables(scored):
    """README, "Section data from the same RANS": the scores, the budget and the per-point table are
    what the modules compute (python scripts/aero_error_table.py)."""
    readme = (ROOT / "README.md").read_text()
    assert validation.score_table(scored) in readme
    assert validation.markdown_table(scored) in readme
    budgets = {f"rans sections, {c}": moment_budget.budgets(CASES, coupling=c, section_data="rans")
               for c in ("none", "circulation")}
    assert moment_budget.markdown_table(budgets) in readme


def _fake_tailglide(bin_dir: Path) -> None:
    """A stand-in ``tailglide`` on PATH for the script: ``cfd run --single ... --alpha A,B --reynolds R
    --out DIR`` writes one result.json per angle (CL = 0.1 alpha; 13 deg does not converge)."""
    script = bin_dir / "tailglide"
    script.write_text(f"""#!{sys.executable}
import json, sys
from pathlib import Path
args = sys.argv[1:]
opt = {{args[i]: args[i + 1] for i in range(len(args) - 1) if args[i].startswith("--")}}
assert args[:2] == ["cfd", "run"] and opt["--single"] == "0012" and opt["--level"] == "coarse", args
for a in (float(x) for x in opt["--alpha"].split(",")):
    case = Path(opt["--out"]) / f"alpha_{{a:+06.2f}}"
    case.mkdir(parents=True)
    ok = a != 13.0
    r = {{"alpha_deg": a, "status": "converged" if ok else "not converged", "iterations": 300 if ok else 3000,
         "CL": 0.1 * a if ok else float("nan"), "CD": 0.01, "Cm": 0.001 * a, "reynolds": float(opt["--reynolds"])}}
    (case / "result.json").write_text(json.dumps(r))
""")
    script.chmod(0o755)


def test_make_rans_sections_script_runs_what_is_missing_and_collects(tmp_path):
    """``python scripts/make_rans_sections.py --work DIR`` (README) end to end with a stand-in solver:
    every (Reynolds number, angle) run once, a second call runs nothing, the CSV reads back with the
    failed case kept and the attached run stopping before it."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    _fake_tailglide(bin_dir)
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}"}
    out, work = tmp_path / "rans.csv", tmp_path / "work"
    cmd = [sys.executable, str(ROOT / "scripts" / "make_rans_sections.py"), "--work", str(work), "--csv", str(out)]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert len(list(work.glob("*/alpha_*/result.json"))) == 80 and "not run yet" not in p.stderr
    first = out.read_text()
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and out.read_text() == first
    assert len(list(work.glob("*/alpha_*/result.json"))) == 80  # nothing run twice
    sections_rans.read_points.cache_clear()
    try:
        points = sections_rans.read_points(out)
    finally:
        sections_rans.read_points.cache_clear()
    assert sorted(points) == ["0012"] and len(points["0012"]) == 5
    by_alpha = points["0012"][RE_CAMPAIGN]
    assert by_alpha[13.0] is None and by_alpha[12.0] == pytest.approx((1.2, 0.01, 0.012))
    assert list(sections_rans.attached_run(by_alpha)[0]) == [float(a) for a in range(1, 13)]


def test_a_damaged_rans_file_is_one_clear_error(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("airfoil,reynolds,alpha_deg,status,iterations,cl,cd,cm\n0012,8e5,4,converged,300,0.4,x,0.003\n")
    with pytest.raises(AeroDataError, match="data row 1: could not convert"):
        sections_rans.read_points(path)
    path.write_text("airfoil,reynolds,alpha_deg,status,iterations,cl,cd,cm\n0012,8e5,4,converged,300,nan,0.01,0.003\n")
    with pytest.raises(AeroDataError, match="data row 1: a converged case with a non-finite"):
        sections_rans.read_points(path)
    with pytest.raises(AeroDataError, match="cannot read"):
        sections_rans.read_points(tmp_path / "missing.csv")


def test_scenario_section_data_reaches_the_flight():
    """[aero] section_data = "rans" flies the RANS-corrected table (its source says so). README:
    the baseline (3-D, turbulent sections) flies 453.5 m at T_b with it, 449.7 m with NeuralFoil's
    (regression values to the 0.1 m printed; they move with the model or the section data)."""
    import tailglide

    sc = tailglide.load_scenario(ROOT / "examples" / "paper_baseline.toml").replace(
        aero={"transition": "turbulent"}, solver={"output_interval_s": 0.5})
    nf = tailglide.simulate(sc)
    rans = tailglide.simulate(sc.replace(aero={"transition": "turbulent", "section_data": "rans"}))
    assert "rans sections" in rans.attrs["aero_source"] and "rans sections" not in nf.attrs["aero_source"]
    assert rans.attrs["range_at_crossing_m"] == pytest.approx(453.5, abs=0.05)
    assert nf.attrs["range_at_crossing_m"] == pytest.approx(449.7, abs=0.05)
    assert rans.attrs["height_at_crossing_m"] == pytest.approx(107.0, abs=0.05)
    assert nf.attrs["height_at_crossing_m"] == pytest.approx(109.2, abs=0.05)


def test_in_3d_the_section_data_are_not_the_miss():
    """README: the built-in 3-D model's baseline Cm at 8 deg, 0.0159 with NeuralFoil's turbulent
    sections and 0.0143 with the RANS ones, against 0.0336 in the 3-D RANS (docs/data/cfd3d,
    medium level; regression values to the digits printed)."""
    import csv

    with open(ROOT / "docs" / "data" / "cfd3d" / "polar_baseline_medium.csv") as fh:
        rans = {float(r["alpha_deg"]): float(r["Cm"]) for r in csv.DictReader(fh) if r["status"] == "converged"}
    assert rans[8.0] == pytest.approx(0.0336, abs=5e-5)
    tail = DuctedTail(chord_m=0.2, gap_m=0.2, stagger_m=0.0)
    cm = {d: float(builtin_aero(tail, span_model="3d", transition="turbulent", section_data=d).table.coefficients(
        [8 * DEG], [RE_CAMPAIGN])[2][0]) for d in ("neuralfoil", "rans")}
    assert cm["neuralfoil"] == pytest.approx(0.0159, abs=5e-5)
    assert cm["rans"] == pytest.approx(0.0143, abs=5e-5)


def test_cache_key_follows_the_rans_data(tmp_path, monkeypatch):
    """A cached table of the RANS sections is not reused after the RANS file or the construction
    changes (its mtime and sections_rans.VERSION are in the key), nor for NeuralFoil's sections."""
    from tailglide.aero import builtin

    tail = DuctedTail(chord_m=0.2, gap_m=0.2, stagger_m=0.0)

    def key(section_data):
        return builtin._cache_key(tail, "2d", "turbulent", "none", section_data)

    shipped = key("rans")
    assert shipped != key("neuralfoil")
    monkeypatch.setattr(sections_rans, "VERSION", sections_rans.VERSION + "+1")
    assert key("rans") != shipped
    monkeypatch.undo()
    copy = tmp_path / sections_rans.DATA_FILE.name
    copy.write_bytes(sections_rans.DATA_FILE.read_bytes())
    os.utime(copy, ns=(1, 1))
    monkeypatch.setattr(sections_rans, "DATA_FILE", copy)
    assert key("rans") != shipped


def test_readme_element_errors_and_the_weakened_interference_at_zero_incidence():
    """README, "What limits Cm now", element by element: the model's element lifts (RANS sections,
    coupling) against the RANS's per-element lifts at 8 deg, and the close pair's interference at
    alpha = 0 against the inviscid panel method. Regression values of the shipped campaign and the
    model: they change with either (and the README with them)."""
    from tailglide.aero.builtin import PANELS_PER_SIDE, _isolated_section
    from tailglide.aero.panel import solve_elements

    rows = {(float(r["l1_c"]), float(r["l2_c"]), float(r["alpha_deg"])): r for r in validation.read_cases(CASES)}
    text = []
    for l1, l2 in ((0.395, 0.546), (0.593, 0.869), (0.302, -0.339)):
        tail = DuctedTail(chord_m=0.2, gap_m=l1 * 0.2, stagger_m=l2 * 0.2)
        aero = builtin_aero(tail, span_model="2d", transition="turbulent", coupling="circulation", section_data="rans")
        r = rows[(l1, l2, 8.0)]
        cl = moment_budget._at(aero, aero.element_cl, math.radians(8.0), float(r["reynolds"]))
        errors = 100.0 * (cl / [float(r["CL_upper"]), float(r["CL_lower"])] - 1.0)
        text.append(f"{errors[0]:+.1f} % / {errors[1]:+.1f} %")
    assert text == ["-8.3 % / +7.0 %", "-7.6 % / +5.0 %", "-3.5 % / +11.9 %"]
    worst = 0.0
    for (l1, l2, alpha), r in rows.items():
        if l2 < 0 and l1 >= 0.38 and alpha == 8.0:
            tail = DuctedTail(chord_m=0.2, gap_m=l1 * 0.2, stagger_m=l2 * 0.2)
            aero = builtin_aero(tail, span_model="2d", transition="turbulent", coupling="circulation",
                                section_data="rans")
            cl = moment_budget._at(aero, aero.element_cl, math.radians(8.0), float(r["reynolds"]))
            worst = max(worst, float(np.max(np.abs(cl / [float(r["CL_upper"]), float(r["CL_lower"])] - 1))))
    assert f"{100 * worst:.1f}" == "2.5"  # README: "at most 2.5 %" (0.389 c / -0.848 c, upper element)
    close = DuctedTail(chord_m=0.2, gap_m=0.302 * 0.2, stagger_m=-0.339 * 0.2)
    contours = close.element_coordinates_m(PANELS_PER_SIDE)
    pair = solve_elements(contours, np.radians([0.0, 8.0]), chords_m=(0.2, 0.2),
                          moment_points_m=close.quarter_chord_points_m())
    zero, eight = rows[(0.302, -0.339, 0.0)], rows[(0.302, -0.339, 8.0)]
    assert [f"{v:.3f}" for v in pair.cl[0]] == ["-0.375", "0.265"]
    assert [f"{float(zero[k]):.3f}" for k in ("CL_upper", "CL_lower")] == ["-0.250", "0.119"]
    assert f"{float(eight['CL_lower']) / pair.cl[1, 1]:.3f}" == "0.770"
    iso, _ = _isolated_section(contours[0], 0.2)
    by_re = sections_rans.read_points()["0012"]
    cl_iso_rans = next(v[8.0][0] for re, v in by_re.items() if abs(re - float(eight["reynolds"])) < 1.0)
    assert f"{cl_iso_rans / float(np.ravel(iso.coefficients(np.radians([8.0]))[0])[0]):.3f}" == "0.866"
    readme = " ".join((ROOT / "README.md").read_text().split())
    for fragment in ("−8.3 % / +7.0 % (upper / lower) for 0.395 c / +0.546 c, −7.6 % / +5.0 % for 0.593 c / "
                     "+0.869 c,",
                     "−3.5 % / +11.9 % for the close pair 0.302 c / −0.339 c, at most 2.5 % for the negative staggers",
                     "0.770 of its inviscid lift, against 0.866 for the isolated section",
                     "carries −0.250 / +0.119 against the inviscid −0.375 / +0.265"):
        assert fragment in readme

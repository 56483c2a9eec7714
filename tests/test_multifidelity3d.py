"""The multi-fidelity surrogate with 3-D RANS samples as its high fidelity and the built-in 3-D
model as its low fidelity (issue 13, item 7): the shipped medium-level 3-D polars
(docs/data/cfd3d/polar_{baseline,optimum}_medium.csv, shapes and flow in polars.json beside them)
through the README's command.

Reference: the 3-D RANS samples themselves (the independent truth): each held-out angle is
predicted by models that have not seen it, and MFK must beat the built-in 3-D model alone there
and reproduce the samples it was fitted to.
"""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from tailglide.cli.app import app
from tailglide.errors import AeroDataError, CampaignError

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "docs" / "data" / "cfd3d"
POLARS = ("polar_baseline_medium.csv", "polar_optimum_medium.csv")
#: The README's command ("3-D RANS of the duct", multi-fidelity surrogate), paths from the repository root.
README_COMMAND = ("tailglide cfd mfk --dimension 3 --transition turbulent --holdout point "
                  "docs/data/cfd3d/polar_baseline_medium.csv docs/data/cfd3d/polar_optimum_medium.csv "
                  "--out results/mfk3d.nc")


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("TAILGLIDE_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))


@pytest.fixture(scope="module")
def readme_run(tmp_path_factory):
    """The README command through the real CLI (absolute paths, --out in a temporary folder)."""
    out = tmp_path_factory.mktemp("mfk3d") / "mfk3d.nc"
    args = README_COMMAND.split()[1:]
    args = [str(ROOT / a) if a.startswith("docs/") else a for a in args]
    args[args.index("--out") + 1] = str(out)
    result = CliRunner().invoke(app, args)
    return result, out


@pytest.fixture(scope="module")
def model(readme_run):
    from tailglide.surrogate.multifidelity import MultiFidelitySurrogate

    result, out = readme_run
    assert result.exit_code == 0, result.output
    return MultiFidelitySurrogate.load(out)


def test_readme_command_is_in_the_readme_and_runs(readme_run):
    result, out = readme_run
    assert result.exit_code == 0, result.output
    assert README_COMMAND in (ROOT / "README.md").read_text()
    assert out.is_file() and out.with_suffix(".md").is_file()
    assert "MFK: 328 built-in (3d, turbulent transition) + 8 CFD samples, inputs l1_c, l2_c, alpha_deg" in result.output
    assert "leave-one-point-out over 8 CFD samples (2 shapes)" in result.output


def test_mfk_beats_the_builtin_3d_model_on_held_out_angles(model):
    """Held-out angles (leave-one-point-out over the 8 RANS samples): MFK's RMSE below the built-in
    3-D model's alone in CL, CD and Cm, by at least a factor 2 (measured: 21, 16 and 2.1)."""
    rows = model.errors.rows
    builtin, mfk = rows["built-in 3-D model alone"], rows["multi-fidelity (MFK)"]
    for k in ("CL", "CD", "Cm"):
        assert mfk[k][0] < 0.5 * builtin[k][0], (k, mfk[k], builtin[k])


def test_readme_error_table_is_the_measured_one(model):
    """README, 3-D RANS of the duct: the held-out RMSE in % of the RANS range, two decimals, as the
    README's command measures it (regression values: they move with the built-in model, SMT or
    the shipped polars; the hyper-parameter fit turns rounding-level changes of the built-in table,
    such as the SIMD influence rows' 1e-14, into changes of the second decimal: 2.82 -> 2.84 in CD)."""
    e = model.errors
    readme = (ROOT / "README.md").read_text()
    for method, label in (("built-in 3-D model alone", "built-in 3-D model alone (turbulent sections)"),
                          ("Kriging on the CFD samples", "Kriging on the 8 RANS samples alone"),
                          ("multi-fidelity (MFK)", "MFK")):
        cells = " / ".join(f"{100 * e.rows[method][k][0] / e.cfd_range[k]:.2f}" for k in ("CL", "CD", "Cm"))
        assert f"| {label} | {cells} |" in readme, (label, cells)


def test_readme_ranges_and_shape_holdout(model):
    """README: the RANS ranges the percentages are of, and leave-one-shape-out (``--holdout shape``
    fits the same model, so its table is :func:`error_table` of this one with ``"shape"``)."""
    from tailglide.surrogate.multifidelity import error_table

    text = " ".join((ROOT / "README.md").read_text().split())
    r = model.errors.cfd_range
    assert f"RMSE in % of the RANS range (CL {r['CL']:.2f}, CD {r['CD']:.3f}, Cm {r['Cm']:.2f})" in text
    e = error_table(model, "shape")
    pct = {m: {k: f"{100 * e.rows[m][k][0] / e.cfd_range[k]:.2f} %" for k in ("CL", "CD", "Cm")} for m in e.rows}
    mfk, builtin = pct["multi-fidelity (MFK)"], pct["built-in 3-D model alone"]
    assert (f"for the drag (MFK {mfk['CD']} against {builtin['CD']}), not for the lift ({mfk['CL']} against "
            f"{builtin['CL']}) or the moment ({mfk['Cm']} against {builtin['Cm']})") in text


def test_with_the_2d_theta_bound_mfk_misses_its_samples(model):
    """README: with 2-D's --theta-min 1e-6 the 3-D samples are missed by 3.4 % of the CD range (the
    reason for the 3-D default 1e-4)."""
    from tailglide.surrogate.multifidelity import MultiFidelitySurrogate

    loose = MultiFidelitySurrogate.fit(model.low, model.high, errors=False, theta_min=1e-6)
    h = model.high
    p = loose.predict(h.l1_c.values, h.l2_c.values, h.alpha_deg.values, h.speed_m_s.values, h.altitude_m.values)
    miss = 100 * np.abs(p["CD"] - h["CD"].values).max() / np.ptp(h["CD"].values)
    text = " ".join((ROOT / "README.md").read_text().split())
    assert f"the points are missed by {miss:.1f} % of the CD range" in text


def test_mfk_reproduces_its_high_fidelity_samples(model):
    """Fitted (and saved and loaded) with the 3-D default --theta-min 1e-4: at its own RANS points
    MFK returns the RANS values within 0.05 % of their range (measured < 0.005 %)."""
    h = model.high
    p = model.predict(h.l1_c.values, h.l2_c.values, h.alpha_deg.values, h.speed_m_s.values, h.altitude_m.values)
    for k in ("CL", "CD", "Cm"):
        err = np.abs(p[k] - h[k].values).max() / np.ptp(h[k].values)
        assert err < 5e-4, (k, err)


def test_table_of_the_3d_surrogate_is_the_whole_tail(model):
    """One flow condition: a one-Reynolds-number table of the whole tail on S = b c, at the RANS
    angles equal to the RANS (flyable as it is)."""
    table = model.table(0.389, -0.848, alpha_step_deg=4.0)
    assert "built-in 3d" in table.source and table.log10_reynolds.size == 1
    assert table.reference_area_m2 == pytest.approx(0.04)
    with open(DATA / "polar_optimum_medium.csv") as fh:
        rows = [r for r in csv.DictReader(fh) if r["status"] == "converged"]
    alpha = np.radians([float(r["alpha_deg"]) for r in rows])
    cl, cd, _ = table.coefficients(alpha, np.full(alpha.size, float(rows[0]["reynolds"])))
    assert cl == pytest.approx([float(r["CL"]) for r in rows], abs=1e-3)
    assert cd == pytest.approx([float(r["CD"]) for r in rows], abs=1e-3)


def test_polar_table_samples_are_the_shipped_rows():
    from tailglide.cfd.campaign_data import polar_samples

    ds = polar_samples(DATA / "polar_optimum_medium.csv")
    with open(DATA / "polar_optimum_medium.csv") as fh:
        rows = [r for r in csv.DictReader(fh) if r["status"] == "converged"]
    assert ds.attrs["dimension"] == 3 and "medium mesh" in ds.attrs["source"]
    assert ds["CL"].values == pytest.approx([float(r["CL"]) for r in rows], rel=1e-12)
    assert ds["l1_c"].values == pytest.approx(0.389) and ds["l2_c"].values == pytest.approx(-0.848)
    assert set(ds["speed_m_s"].values) == {60.0} and set(ds["altitude_m"].values) == {500.0}


def test_polar_table_without_manifest_or_with_another_flow_is_refused(tmp_path):
    from tailglide.cfd.campaign_data import polar_samples

    lone = tmp_path / "lone" / POLARS[0]
    lone.parent.mkdir()
    shutil.copy(DATA / POLARS[0], lone)
    with pytest.raises(CampaignError, match="no entry in .*polars.json"):
        polar_samples(lone)
    manifest = json.loads((DATA / "polars.json").read_text())
    manifest["polars"][POLARS[0]]["speed_m_s"] = 40.0
    (lone.parent / "polars.json").write_text(json.dumps(manifest))
    with pytest.raises(CampaignError, match=r"Reynolds number 789739.9 in the table, 526493.3 from polars.json.s "
                                            r"40.0 m/s at 500.0 m"):
        polar_samples(lone)


def test_2d_builtin_with_3d_samples_is_refused():
    """3-D RANS (whole tail on S = b c) against the built-in 2-D model (per unit span) is not a
    pair of fidelities of one quantity."""
    from tailglide.cfd.campaign_data import polar_samples
    from tailglide.surrogate.multifidelity import MultiFidelitySurrogate, low_fidelity_samples

    high = polar_samples(DATA / POLARS[0])
    with pytest.raises(AeroDataError, match="3-D CFD with the built-in 2d model as low fidelity; allowed: "
                                            "span_model 3d for 3-D CFD samples"):
        low_fidelity_samples(high, n_shapes=3, flow_points=2, span_model="2d")
    low = low_fidelity_samples(high, n_shapes=3, flow_points=2, span_model="3d")
    with pytest.raises(AeroDataError, match="3-D CFD with the built-in 2d model"):
        MultiFidelitySurrogate.fit(low.assign_attrs(span_model="2d"), high, errors=False)


@pytest.mark.parametrize("files, words", [
    (("polar_baseline_medium.csv", "polar_baseline_coarse.csv"),
     "are at the same point with different coefficients (CL 0.01095 and 7.816e-06); allowed: one sample per point"),
    (("polar_baseline_medium.csv",), "3-D CFD samples; allowed with --dimension 2: 2-D ones"),
])
def test_cli_refuses_mixed_levels_and_wrong_dimension(tmp_path, files, words):
    out = tmp_path / "m.nc"
    dim = ["--dimension", "3"] if len(files) == 2 else []
    result = CliRunner().invoke(app, ["cfd", "mfk", *dim, *(str(DATA / f) for f in files), "--lf-shapes", "3",
                                      "--lf-flow-points", "2", "--out", str(out)])
    assert result.exit_code == 2, result.output
    assert words in result.output and result.output.count("error:") == 1
    assert not out.exists()

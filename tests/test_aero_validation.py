"""The built-in 2-D model against the shipped 2-D RANS campaign (docs/data/cfd_16shapes_cases.csv,
OpenFOAM k-omega SST, fully turbulent): the split, the held-out score and the README's tables.

The RANS is the reference; the scores are regression values of the model against it (they change
when the model or the section tables change, and the README's tables with them, in the same
commit). The held-out part was fixed (tailglide.aero.validation) before the model was changed.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tailglide.aero import validation

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "docs" / "data" / "cfd_16shapes_cases.csv"


@pytest.fixture(scope="module")
def points():
    return {t: validation.compare(CASES, transition=t) for t in ("turbulent", "free")}


def test_split_is_fixed_and_covers_the_campaign():
    rows = validation.read_cases(CASES)
    shapes = {(float(r["l1_c"]), float(r["l2_c"])) for r in rows}
    design, held = set(validation.DESIGN_SHAPES), set(validation.HELD_OUT_SHAPES)
    assert len(design) == len(held) == 8 and not design & held
    assert design | held == shapes == set(validation.CAMPAIGN_SHAPES)
    assert (1.0, 0.0) in design and (0.389, -0.848) in held  # baseline designs, the paper's optimum scores


def test_held_out_score_turbulent(points):
    """Like for like (turbulent sections against the fully turbulent RANS), held-out shapes, 32
    points at alpha 0-10 deg: CL within target at 28, CD at 32, Cm at 17, all three at 15."""
    pts = [p for p in points["turbulent"] if p.part == "held-out"]
    assert len(pts) == 32
    assert sum(p.cl_ok for p in pts) == 28
    assert sum(p.cd_ok for p in pts) == 32
    assert sum(p.cm_ok for p in pts) == 17
    assert sum(p.cl_ok and p.cd_ok and p.cm_ok for p in pts) == 15
    s = validation.score(points["turbulent"], "held-out")
    assert s["cl_rel_max"] == pytest.approx(0.082, abs=5e-4)
    assert s["cd_rel_max"] == pytest.approx(0.11, abs=5e-3)
    assert s["cm_abs_max"] == pytest.approx(0.0474, abs=5e-5)


def test_turbulent_sections_are_the_like_for_like_setting(points):
    """Against the fully turbulent RANS the free-transition sections miss the drag at every
    held-out point (30-52 % low), the turbulent ones meet it at all 32."""
    free = validation.score(points["free"], "held-out")
    turb = validation.score(points["turbulent"], "held-out")
    assert free["cd_ok"] < 0.05 < 0.9 < turb["cd_ok"]
    assert free["cd_rel_mean"] < -0.3 < -0.1 < turb["cd_rel_mean"]


def test_readme_prints_the_tables(points):
    """README, "CFD against the built-in model": the score table and the whole per-point table
    are exactly what the module computes (python scripts/aero_error_table.py)."""
    readme = (ROOT / "README.md").read_text()
    assert validation.score_table(points) in readme
    assert validation.markdown_table(points) in readme

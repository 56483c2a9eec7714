"""``[aero] coupling = "viscous"``: the pair's viscous-inviscid interaction in the built-in model,
against the shipped 2-D RANS campaign (docs/data/cfd_16shapes_cases.csv, k-omega SST, fully
turbulent), with the split fixed before the model was changed (tailglide.aero.validation).

The scores are regression values of the model against the RANS: they change when the model,
the interaction or the section tables change, and the README's tables with them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tailglide.aero import moment_budget, validation
from tailglide.aero.builtin import builtin_aero
from tailglide.aero.settings import check_options, describe_options
from tailglide.config import scenario_from_dict
from tailglide.errors import ScenarioError
from tailglide.geometry import DuctedTail

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "docs" / "data" / "cfd_16shapes_cases.csv"
SETTING = "turbulent, rans sections + viscous"
OPTIONS = {"transition": "turbulent", "coupling": "viscous", "section_data": "rans"}


@pytest.fixture(scope="module")
def points():
    return validation.compare(CASES, **OPTIONS)


def test_held_out_score_meets_the_target_but_one_point(points):
    """Held out, 32 points at 0-10 deg: CL and CD within target at all, Cm at 31 (the paper's
    optimum at 10 deg misses by 0.015); design part the same with 31 of 32."""
    held = [p for p in points if p.part == "held-out"]
    design = [p for p in points if p.part == "design"]
    assert len(held) == len(design) == 32
    assert [sum(p.cl_ok for p in pts) for pts in (held, design)] == [32, 32]
    assert [sum(p.cd_ok for p in pts) for pts in (held, design)] == [32, 32]
    assert [sum(p.cm_ok for p in pts) for pts in (held, design)] == [31, 31]
    miss = [(p.l1_c, p.l2_c, p.alpha_deg) for p in held if not p.cm_ok]
    assert miss == [(0.389, -0.848, 10.0)]


def test_readme_prints_the_viscous_tables(points):
    """README, "The pair's viscous-inviscid interaction": the score table, the budget term by
    term and the per-point table are what the modules compute (python scripts/aero_error_table.py)."""
    readme = (ROOT / "README.md").read_text()
    assert validation.score_table({SETTING: points}) in readme
    assert validation.markdown_table({SETTING: points}) in readme
    budgets = moment_budget.budgets(CASES, coupling="viscous", section_data="rans")
    assert moment_budget.markdown_table({"rans sections, viscous": budgets}) in readme


def test_beyond_the_interaction_it_is_the_model_without_coupling():
    """The increments fade out beyond the converged angles and below the section's stall: at 25 deg
    (past the sweeps' 14 deg and the section's stall) the element coefficients are those of
    coupling = "none" with the same sections, bit for bit."""
    tail = DuctedTail(chord_m=0.2, gap_m=0.2, stagger_m=0.0)  # the campaign's baseline (cached above)
    viscous = builtin_aero(tail, span_model="2d", **OPTIONS)
    plain = builtin_aero(tail, span_model="2d", **{**OPTIONS, "coupling": "none"})
    k = int(np.argmin(np.abs(viscous.table.alpha_rad - math.radians(25.0))))
    assert np.array_equal(viscous.element_cl[:, k], plain.element_cl[:, k])
    assert np.array_equal(viscous.element_cm[:, k], plain.element_cm[:, k])
    assert np.all(np.isfinite(viscous.table.cl)) and np.all(np.isfinite(viscous.table.cm))
    j = int(np.argmin(np.abs(viscous.table.alpha_rad - math.radians(8.0))))
    assert np.max(np.abs(viscous.element_cm[:, j] - plain.element_cm[:, j])) > 1e-4  # it does act below


def test_viscous_coupling_needs_the_turbulent_boundary_layer():
    with pytest.raises(ValueError, match="coupling = 'viscous' with transition = 'free'.*allowed: transition = 'turb"):
        check_options("2d", "free", "viscous", "neuralfoil")
    with pytest.raises(ValueError, match="coupling = 'viscous'"):
        builtin_aero(DuctedTail(), transition="free", coupling="viscous")
    with pytest.raises(ScenarioError, match="coupling = 'viscous' with transition = 'free'"):
        scenario_from_dict({"aero": {"coupling": "viscous"}})
    aero = scenario_from_dict({"aero": {"coupling": "viscous", "transition": "turbulent"}}).aero
    assert aero.builtin_options()["coupling"] == "viscous"
    assert describe_options(**aero.builtin_options()) == "3d, turbulent transition, viscous coupling"

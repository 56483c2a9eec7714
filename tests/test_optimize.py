"""Shape optimisation (paper's Sections 3.4, 4.3): search methods on analytic problems with known
optima, the real problem with the built-in model (grid against differential evolution, the optimum
re-flown), the robust objective, resume, errors and the command line."""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from tailglide.cli import app
from tailglide.config import Scenario, load_scenario
from tailglide.errors import CampaignError, ScenarioError
from tailglide.studies.optimize import DesignProblem, evaluate_designs, run_optimization
from tailglide.studies.optimize import problem as problem_module
from tailglide.studies.optimize.search import differential_evolution_search, grid_designs, grid_search
from tailglide.studies.simulate import simulate

# A small real problem: on this box the built-in model's range rises towards small L1 and has an
# interior maximum in L2 near 0.6 c (README map), so both methods have one optimum to find.
SMALL = {"l1_min_c": 0.5, "l1_max_c": 0.8, "l2_min_c": 0.2, "l2_max_c": 1.0, "grid_parts": 4, "population": 5,
         "max_generations": 12, "tolerance": 1e-4}


def small(**changes) -> Scenario:
    return Scenario(name="opt_test").replace(optimize={**SMALL, **changes})


# -- search methods on analytic problems --------------------------------------------------------
def paraboloid(x):
    """Maximum 1 at (0.33, 0.71); no constraint (one margin that always holds)."""
    f = 1.0 - (x[:, 0] - 0.33) ** 2 - (x[:, 1] - 0.71) ** 2
    return f, np.ones((x.shape[0], 1))


def disc(x):
    """Maximise x + y on the unit disc inside [0, 1]^2: the constraint is active, the optimum is
    (1, 1) / sqrt(2) with value sqrt(2) (Lagrange: the gradient (1, 1) is normal to the circle)."""
    return x[:, 0] + x[:, 1], (1.0 - x[:, 0] ** 2 - x[:, 1] ** 2)[:, None]


def test_grid_designs_are_the_papers_n_equal_parts():
    x = grid_designs(np.array([[0.0, 1.0], [-1.0, 1.0]]), 4)
    assert x.shape == (25, 2)
    np.testing.assert_allclose(np.unique(x[:, 0]), [0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(np.unique(x[:, 1]), [-1.0, -0.5, 0.0, 0.5, 1.0])


def test_grid_finds_the_nearest_grid_point_and_de_the_optimum():
    bounds = np.array([[0.0, 1.0], [0.0, 1.0]])
    g = grid_search(paraboloid, bounds, 10)
    np.testing.assert_allclose(g.x, [0.3, 0.7], atol=1e-12)
    d = differential_evolution_search(paraboloid, bounds, population=10, max_generations=200, tolerance=1e-10, seed=1)
    np.testing.assert_allclose(d.x, [0.33, 0.71], atol=2e-3)
    assert d.objective == pytest.approx(1.0, abs=1e-5)
    assert np.all(np.abs(d.x - g.x) <= 0.1 / 2 + 1e-12)  # within half a grid spacing


def test_de_respects_an_active_constraint():
    d = differential_evolution_search(disc, np.array([[0.0, 1.0], [0.0, 1.0]]), population=15, max_generations=300,
                                      tolerance=1e-10, seed=3)
    np.testing.assert_allclose(d.x, [1 / math.sqrt(2)] * 2, atol=5e-3)
    assert d.objective == pytest.approx(math.sqrt(2), abs=1e-4)
    assert 1.0 - np.sum(d.x**2) >= 0.0


def test_search_reports_when_nothing_is_feasible():
    def never(x):
        return x[:, 0], -np.ones((x.shape[0], 1))

    bounds = np.array([[0.0, 1.0], [0.0, 1.0]])
    assert grid_search(never, bounds, 3).x is None
    assert differential_evolution_search(never, bounds, population=5, max_generations=5, seed=0).x is None


# -- the real problem ----------------------------------------------------------------------------
def test_design_evaluation_is_the_simulators_flight():
    """A design's nominal range and height are those of tailglide.simulate of its scenario."""
    problem = DesignProblem.from_scenario(small())
    out = evaluate_designs(problem, np.array([[0.6, 0.5]]))
    ds = simulate(problem.design_scenario([0.6, 0.5]))
    assert out["range_m"][0] == pytest.approx(ds.attrs["range_at_crossing_m"], abs=1e-3)
    assert out["height_m"][0] == pytest.approx(ds.attrs["height_at_crossing_m"], abs=1e-3)
    assert out["feasible"][0] == ds.attrs["mission_success"] == 1
    np.testing.assert_allclose(out["margins"][0, :2], [ds.attrs["height_at_crossing_m"],
                                                       500.0 - ds.attrs["height_at_crossing_m"]],
                               atol=1e-3)


def test_overlapping_and_landing_designs_are_infeasible_with_negative_margins():
    problem = DesignProblem.from_scenario(small())
    out = evaluate_designs(problem, np.array([[0.05, 0.0], [0.4, -0.85]]))  # sections overlap; the paper's shape dives
    assert out["feasible"].tolist() == [0.0, 0.0]
    assert out["margins"][0, 3] < 0 and np.isnan(out["objective"][0])
    assert out["margins"][1, 0] < 0 and out["height_m"][1] == 0.0


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("opt")
    return out, run_optimization(small(), out_dir=out, scheduler="inprocess", verbose=False)


def test_grid_and_de_agree_within_the_grid_spacing(small_run):
    _, summary = small_run
    grid, de = (np.array(summary["methods"][m]["recheck_x"]) for m in ("grid", "de"))
    spacing = np.diff(np.array(summary["bounds"]), axis=1)[:, 0] / SMALL["grid_parts"]
    assert np.all(np.abs(grid - de) <= spacing), (grid, de, spacing)
    g, d = (summary["methods"][m]["recheck"]["objective"] for m in ("grid", "de"))
    assert d >= g - 0.5  # the continuous search is at least as good, to its tolerance


def test_reported_optimum_is_feasible_when_reflown(small_run):
    out, summary = small_run
    best = summary["best"]
    ds = simulate(load_scenario(out / "optimum.toml"))
    assert ds.attrs["mission_success"] == 1
    assert ds.attrs["range_at_crossing_m"] == pytest.approx(best["range_m"], abs=1e-3)
    assert best["gain"] == pytest.approx(best["range_m"] / summary["baseline"]["range_m"] - 1.0)
    assert (out / "range_map.nc").exists() and (out / "evaluations_own.nc").exists()


def test_resume_replays_without_flying_again(small_run, tmp_path, monkeypatch):
    """Interrupt after some batches, resume: the same result as the uninterrupted run, and only
    the designs not yet flown are flown."""
    _, reference = small_run
    calls = {"n": 0, "designs": 0}
    real = problem_module.evaluate_designs

    def counting(problem, x, stop_after=None):
        calls["n"] += 1
        calls["designs"] += len(x)
        if stop_after is not None and calls["n"] > stop_after:
            raise KeyboardInterrupt
        return real(problem, x)

    import tailglide.studies.optimize.run as run_module

    monkeypatch.setattr(run_module, "evaluate_designs", lambda p, x: counting(p, x, stop_after=3))
    with pytest.raises(KeyboardInterrupt):
        run_optimization(small(), out_dir=tmp_path, scheduler="inprocess", verbose=False)
    with pytest.raises(CampaignError, match="--resume"):
        run_optimization(small(), out_dir=tmp_path, scheduler="inprocess", verbose=False)
    calls.update(n=0, designs=0)
    monkeypatch.setattr(run_module, "evaluate_designs", lambda p, x: counting(p, x))
    resumed = run_optimization(small(), out_dir=tmp_path, scheduler="inprocess", resume=True, verbose=False)
    assert resumed["methods"] == reference["methods"] and resumed["best"] == reference["best"]
    total = reference["designs_flown"] + reference["designs_flown_own_source"]
    assert 0 < calls["designs"] < total
    with pytest.raises(CampaignError, match="another optimisation"):
        run_optimization(small(population=6), out_dir=tmp_path, scheduler="inprocess", resume=True, verbose=False)


def test_surrogate_search_refines_until_it_agrees_with_the_builtin_model(tmp_path):
    """The paper's pipeline: Kriging of the built-in model, search on it, re-flight with the
    built-in model, infill at the optimum while the two ranges differ by more than the tolerance."""
    sc = small(method="de", surrogate_shapes=10, surrogate_flow_points=6, infill_rounds=3, infill_tolerance=0.01)
    summary = run_optimization(sc, out_dir=tmp_path, scheduler="inprocess", verbose=False)
    rounds = summary["rounds"]
    assert summary["search_source"].startswith("Kriging surrogate") and summary["own_source"].startswith("built-in")
    assert ([r["round"] for r in rounds] == list(range(len(rounds)))
            and (tmp_path / f"surrogate_{len(rounds) - 1}.nc").exists())
    assert rounds[-1]["gaps"]["de"] <= 0.01 or len(rounds) == 4
    best = summary["best"]
    ds = simulate(load_scenario(tmp_path / "optimum.toml"))  # the scenario's own (built-in) source
    assert (ds.attrs["mission_success"] == 1
            and ds.attrs["range_at_crossing_m"] == pytest.approx(best["range_m"], abs=1e-3))


def test_robust_objective_uses_common_draws_and_the_success_margin():
    sc = small(objective="robust", robust_samples=20, robust_percentile=10.0, min_success_probability=0.9)
    problem = DesignProblem.from_scenario(sc)
    assert problem.margin_names[-1] == "success"
    x = np.array([[0.6, 0.5], [0.6, 0.5], [0.7, 0.3]])
    out = evaluate_designs(problem, x)
    assert out["objective"][0] == out["objective"][1]  # the same draws for every design
    assert out["objective"][0] < out["range_m"][0] + 5.0  # a low percentile sits near or below nominal
    np.testing.assert_allclose(out["margins"][:, -1], out["success_probability"] - 0.9)


def test_dask_workers_give_the_inprocess_numbers(small_run):
    _, reference = small_run
    sc = small(method="grid")
    summary = run_optimization(sc, scheduler=None, workers=2, verbose=False)
    assert summary["methods"]["grid"] == reference["methods"]["grid"]


def test_bad_optimisation_input_is_named():
    with pytest.raises(ValueError, match="l1_min_c = 0.9, l1_max_c = 0.5"):
        Scenario().replace(optimize={"l1_min_c": 0.9, "l1_max_c": 0.5})
    with pytest.raises(ValueError, match="speed_min_m_s = 40.0, speed_max_m_s = None"):
        Scenario().replace(optimize={"speed_min_m_s": 40.0})
    table = Scenario().replace(aero={"source": "table", "table": "x.csv"})
    with pytest.raises(CampaignError, match="a table holds one shape"):
        run_optimization(table, scheduler="inprocess")


def test_cli_optimize_writes_results_and_refuses_bad_method(tmp_path):
    scenario = tmp_path / "s.toml"
    opt = {**SMALL, "method": "grid", "grid_parts": 2}
    scenario.write_text("[optimize]\n" + "\n".join(f"{k} = {json.dumps(v)}" for k, v in opt.items()) + "\n")
    r = CliRunner().invoke(app, ["optimize", str(scenario), "--out", str(tmp_path / "o"), "--scheduler", "inprocess"])
    assert r.exit_code == 0, r.output
    assert "paper's grid method" in r.output and "Gain of the optimum" in r.output
    for name in ("optimization.json", "summary.md", "optimum.toml", "range_map.png", "trajectory_before_after.png",
                 "coefficients_before_after.png"):
        assert (tmp_path / "o" / name).exists(), name
    r = CliRunner().invoke(app, ["optimize", str(scenario), "--method", "sgd", "--out", str(tmp_path / "p")])
    assert r.exit_code == 2 and "--method = 'sgd'" in r.output
    with pytest.raises(ScenarioError):
        load_scenario(tmp_path / "missing.toml")


def test_release_variables_are_searched_when_bounded():
    """With speed and posture bounds, a design carries V1 and theta0 into the release it flies."""
    sc = small(speed_min_m_s=40.0, speed_max_m_s=80.0, posture_min_deg=0.0, posture_max_deg=12.0)
    problem = DesignProblem.from_scenario(sc)
    assert problem.names == ("l1_c", "l2_c", "speed_m_s", "posture_deg")
    design = problem.design_scenario([0.6, 0.5, 70.0, 4.0])
    assert (design.deployment.speed_m_s, design.deployment.posture_deg) == (70.0, 4.0)
    out = evaluate_designs(problem, np.array([[0.6, 0.5, 70.0, 4.0]]))
    assert out["range_m"][0] == pytest.approx(simulate(design).attrs["range_at_crossing_m"], abs=1e-3)


@pytest.mark.parametrize("workers", ["0", "-1"])
def test_cli_optimize_refuses_worker_counts_that_would_hang(tmp_path, workers):
    """A LocalCluster of no workers never runs a task: refused at once, nothing written."""
    r = CliRunner().invoke(app, ["optimize", "--out", str(tmp_path / "o"), "--workers", workers])
    assert r.exit_code == 2 and "Traceback" not in r.output
    assert r.output.strip() == f"error: --workers = {workers}: allowed: a whole number in [1, 1000000000]"
    assert not (tmp_path / "o").exists()
    with pytest.raises(CampaignError, match=f"workers = {workers}: allowed"):
        run_optimization(small(), workers=int(workers))


def test_damaged_evaluation_file_on_resume_is_one_line(small_run, tmp_path):
    """A truncated evaluations_own.nc (copied from the finished run) is named, with what to do."""
    import shutil

    out, _ = small_run
    shutil.copytree(out, tmp_path / "o")
    path = tmp_path / "o" / "evaluations_own.nc"
    path.write_bytes(path.read_bytes()[:500])
    with pytest.raises(CampaignError,
                       match=r"evaluation file .*evaluations_own\.nc: cannot be read as NetCDF-4 \(.*truncated"):
        run_optimization(small(), out_dir=tmp_path / "o", scheduler="inprocess", resume=True, verbose=False)
    scenario = tmp_path / "s.toml"
    scenario.write_text("[optimize]\n" + "\n".join(f"{k} = {json.dumps(v)}" for k, v in SMALL.items()) + "\n")
    r = CliRunner().invoke(app, ["optimize", str(scenario), "--out", str(tmp_path / "o"), "--scheduler", "inprocess",
                                 "--resume"])
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1 and "evaluations_own.nc" in r.output


def test_cancel_stops_before_a_batch_and_resume_completes(small_run, tmp_path):
    """The cancel check stops the run between batches; what was flown is on disk, and --resume
    gives the uninterrupted run's result."""
    from tailglide.progress import Cancelled

    _, reference = small_run
    events = []
    with pytest.raises(Cancelled, match="designs flown"):
        run_optimization(small(), out_dir=tmp_path, scheduler="inprocess", verbose=False, progress=events.append,
                         cancelled=lambda: len([e for e in events if e.info]) >= 2)
    assert events and all(e.total is None for e in events) and (tmp_path / "evaluations_own.nc").exists()
    assert any(e.description == "grid search" for e in events)
    resumed = run_optimization(small(), out_dir=tmp_path, scheduler="inprocess", resume=True, verbose=False)
    assert resumed["methods"] == reference["methods"] and resumed["best"] == reference["best"]

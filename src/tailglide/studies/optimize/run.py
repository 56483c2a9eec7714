"""``tailglide optimize``: the paper's Section 3.4 loop, end to end and resumable.

1. **Aerodynamics to search on**: the scenario's ``[aero]`` source itself, or (``surrogate_shapes``
   > 0) a Kriging surrogate of the built-in model fitted over the design bounds first, as the paper
   fits Kriging to its CFD samples, and refined at the search's optimum while it disagrees with the
   built-in model (:mod:`tailglide.studies.optimize.infill`).
2. **Search**: the paper's grid and/or differential evolution (:mod:`tailglide.studies.optimize.search`)
   on :func:`tailglide.studies.optimize.problem.evaluate_designs`, batches spread over Dask workers.
3. **Re-check**: each method's best design is flown again with the scenario's own ``[aero]``
   source (not the surrogate); if it fails a constraint there, the next-best designs of the search
   are re-checked until one holds (at most :data:`RECHECK_CANDIDATES`).
4. **Results**: ``optimization.json`` (the summary), ``evaluations_<k>.nc`` (every design flown
   on surrogate round k), ``evaluations_own.nc`` (designs flown with the scenario's own source:
   the search itself when there is no surrogate, the re-checks and the map), ``range_map.nc``
   (the objective over the (L1, L2) plane, own source), ``optimum.toml`` (the scenario of the optimum, to fly
   with ``tailglide simulate``).

Resume: every evaluation file is rewritten (atomically) after each batch with its fingerprint;
``resume=True`` loads them and replays the searches, which are deterministic for a seed, so
finished evaluations are not flown again and the result is the one an uninterrupted run gives.
A damaged evaluation file (truncated, not NetCDF, variables missing) is refused with one line
naming it; ``optimization.json``, ``range_map.nc`` and ``optimum.toml`` are only written, never
read back, so a resumed run rewrites them whatever state they are in.

Progress and cancellation: ``progress`` (:data:`tailglide.progress.Progress`) gets the designs
flown so far and the step running; ``cancelled`` is asked before each batch of new designs, and
True stops the run with the batches flown kept on disk (:class:`tailglide.progress.Cancelled`).
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tailglide.cluster import SchedulerLost, check_workers, scheduler_gone
from tailglide.config.scenario import Scenario
from tailglide.errors import CampaignError
from tailglide.geometry.tail import PAPER_OPTIMUM_C
from tailglide.io import save_json, save_netcdf
from tailglide.progress import CancelCheck, Event, Progress, check_callbacks, check_cancelled
from tailglide.studies.optimize.archive import Archive  # noqa: F401 (Archive: public)
from tailglide.studies.optimize.archive import archive_for as _archive
from tailglide.studies.optimize.problem import RESULTS, DesignProblem, clearance_margin_m, evaluate_designs
from tailglide.studies.optimize.search import SearchResult, differential_evolution_search, grid_search

RECHECK_CANDIDATES = 10
DEFAULT_WORKERS = 2


class Reporter:
    """The run's progress: the step running and the designs flown, sent as :class:`tailglide.progress.Event`."""

    def __init__(self, progress: Progress | None, cancelled: CancelCheck | None):
        self.progress, self.cancelled = progress, cancelled
        self.flown, self.description, self.info = 0, "optimisation", ""

    def __call__(self, description: str | None = None, info: str | None = None) -> None:
        self.description = self.description if description is None else description
        self.info = self.info if info is None else info
        if self.progress is not None:
            self.progress(Event(done=self.flown, total=None, description=self.description, info=self.info))

    def flew(self, n: int) -> None:
        """``n`` new designs flown."""
        self.flown += n
        self(info=f"{self.flown} designs flown")

    def before_batch(self) -> None:
        """Stop here if the caller cancelled (every batch flown so far is saved)."""
        check_cancelled(self.cancelled, f"after {self.flown} designs flown (kept for --resume)")


class Evaluator:
    """The search's evaluator: archive first, then the missing designs in this process or on Dask."""

    def __init__(self, archive: Archive, client=None, reporter: Reporter | None = None):
        self.archive, self.client, self.reporter = archive, client, reporter or Reporter(None, None)

    def __call__(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        todo = self.archive.missing(x)
        if todo.size:
            self.reporter.before_batch()
            new = x[todo]
            self.archive.add(new, self._fly(new))
            self.archive.save()
            self.reporter.flew(len(todo))
        return self.archive.lookup(x)

    def _fly(self, x: np.ndarray) -> dict:
        """Fly the designs ``x``: here, or split into about two parts per Dask worker."""
        problem = self.archive.problem
        if self.client is None or x.shape[0] < 2:
            return evaluate_designs(problem, x)
        try:
            n_workers = max(1, len(self.client.scheduler_info().get("workers", {})))
            parts = [p for p in np.array_split(x, min(x.shape[0], 2 * n_workers)) if p.size]
            futures = self.client.map(evaluate_designs, [problem] * len(parts), parts, pure=False)
            results = self.client.gather(futures)
        except Exception as exc:
            if scheduler_gone(self.client, exc):
                address = getattr(self.client.scheduler, "address", "?")
                raise SchedulerLost(address, self.reporter.flown, None, "designs flown") from None
            raise
        return {k: np.concatenate([r[k] for r in results]) for k in results[0]}


@dataclass(frozen=True)
class Outcome:
    """One method's result: the search's best and its re-check with the scenario's own source."""

    search: SearchResult
    recheck_x: np.ndarray | None
    recheck: dict | None
    recheck_rank: int


def recheck(own: "Evaluator", archive: Archive, result: SearchResult) -> Outcome:
    """Fly the best designs of the search with ``own`` (the scenario's own source) until one is feasible."""
    if result.x is None:
        return Outcome(result, None, None, -1)
    rows = list(archive.rows.values())
    x = np.array([r[0] for r in rows])
    objective = np.array([r[1]["objective"] for r in rows])
    ok = np.array([r[1]["feasible"] > 0 for r in rows])
    order = [int(i) for i in np.argsort(-np.where(ok, objective, -np.inf)) if ok[i]]
    first = [i for i in order if np.array_equal(x[i], result.x)]
    candidates = first + [i for i in order if i not in first]
    for rank, i in enumerate(candidates[:RECHECK_CANDIDATES]):
        own(x[i][None])
        row = own.archive.rows[x[i].tobytes()]
        flat = {**row[1], "margins": row[2].tolist()}
        if flat["feasible"] > 0:
            return Outcome(result, x[i], flat, rank)
    return Outcome(result, None, None, -1)


@dataclass(frozen=True)
class Round:
    """One search (on one surrogate, or on the scenario's own source)."""

    problem: DesignProblem
    archive: Archive
    outcomes: dict

    def gaps(self) -> dict:
        """Relative difference of each method's objective, search against re-flown (inf when the
        search's best failed the re-check)."""
        out = {}
        for method, o in self.outcomes.items():
            if o.recheck is None or o.recheck_rank != 0:
                out[method] = float("inf")
            else:
                out[method] = abs(o.search.objective - o.recheck["objective"]) / max(abs(o.recheck["objective"]), 1e-9)
        return out


def _search(archive: Archive, client, own: "Evaluator", reporter: Reporter) -> Round:
    """Every method of ``[optimize]`` on ``archive``'s problem, then the re-check of each best design."""
    problem = archive.problem
    opt = problem.scenario.optimize
    evaluator = Evaluator(archive, client, reporter)
    results = {}
    for method in (("grid", "de") if opt.method == "both" else (opt.method,)):
        reporter(description=f"{method} search")
        if method == "grid":
            results[method] = grid_search(evaluator, problem.bounds, opt.grid_parts)
        else:
            results[method] = differential_evolution_search(
                evaluator, problem.bounds, population=opt.population, max_generations=opt.max_generations,
                tolerance=opt.tolerance, seed=opt.seed, callback=lambda g: reporter(description=f"de generation {g}"))
    reporter(description="re-check")
    return Round(problem, archive, {m: recheck(own, archive, r) for m, r in results.items()})


def _check_request(scenario: Scenario, out: Path | None, resume: bool, workers) -> None:
    """Refuse an optimisation that cannot run as asked (one-line CampaignError)."""
    check_workers(workers)
    if scenario.aero.source == "table":
        raise CampaignError("aero.source = 'table': a table holds one shape; allowed for an optimisation: 'builtin' "
                            "or 'surrogate'")
    if scenario.optimize.surrogate_shapes > 0 and out is None:
        raise CampaignError("optimize.surrogate_shapes > 0: the surrogate files need an output directory (out_dir)")
    started = out is not None and ((out / "optimization.json").exists() or any(out.glob("evaluations_*.nc")))
    if started and not resume:
        raise CampaignError(f"{out} already holds an optimisation; pass --resume (resume=True) to continue it, "
                            "or choose another output directory")


def _surrogate_rounds(scenario: Scenario, out: Path, resume: bool, client, own: Evaluator, reporter: Reporter,
                      verbose: bool) -> list:
    """Fit, search, re-check, refine at the optima: until the search and the re-flight agree."""
    from tailglide.studies.optimize.infill import fit_round

    opt, rounds, model, infill = scenario.optimize, [], None, []
    for k in range(opt.infill_rounds + 1):
        reporter(description=f"surrogate round {k}")
        path, model = fit_round(scenario, out, k, model, infill, verbose=verbose)
        search = scenario.replace(aero={"source": "surrogate", "surrogate": str(path.resolve())})
        archive = _archive(DesignProblem.from_scenario(search), out / f"evaluations_{k}.nc", resume)
        rounds.append(_search(archive, client, own, reporter))
        new = [o.search.x[:2].tolist() for o in rounds[-1].outcomes.values()
               if o.search.x is not None and o.search.x[:2].tolist() not in infill]
        if all(g <= opt.infill_tolerance for g in rounds[-1].gaps().values()) or not new:
            break
        infill += new
    return rounds


def _final_flights(scenario: Scenario, own: Evaluator, final: Round, reporter: Reporter):
    """The range map around the optimum, and the baseline and the paper's optimum flown with the own source."""
    problem = own.archive.problem
    best_x = next((o.search.x for o in final.outcomes.values() if o.search.x is not None), problem.bounds.mean(axis=1))
    reporter(description="range map")
    map_ds = range_map(own, problem, best_x, scenario.optimize.grid_parts)
    release = _release(scenario, problem)
    base_x = np.array([scenario.shape.l1_c, scenario.shape.l2_c, *release])
    paper = np.array([*PAPER_OPTIMUM_C, *release])
    flown = {key: _try(own, x) for key, x in (("baseline", base_x), ("paper_optimum", paper))
             if clearance_margin_m(scenario, x[0], x[1]) >= 0}
    return map_ds, flown


def _write_results(out: Path, summary: dict, map_ds, problem: DesignProblem, name: str) -> None:
    """``range_map.nc``, ``optimization.json`` and (with a best design) ``optimum.toml``."""
    save_netcdf(map_ds, out / "range_map.nc")
    save_json(out / "optimization.json", summary, indent=1)  # strict JSON: NaN is null
    best = summary.get("best")
    if best is not None:
        from tailglide.config import save_scenario

        save_scenario(problem.design_scenario(best["x"]).replace(name=f"{name} optimum"), out / "optimum.toml")


def run_optimization(scenario: Scenario, *, out_dir: str | Path | None = None, resume: bool = False, scheduler=None,
                     workers: int = DEFAULT_WORKERS, progress: Progress | None = None,
                     cancelled: CancelCheck | None = None, verbose: bool = True) -> dict:
    """Run ``scenario``'s ``[optimize]`` study (module docstring); returns the summary dict.

    Parameters
    ----------
    scheduler
        None (a LocalCluster of ``workers`` processes), ``"inprocess"``, a scheduler address or a
        ``distributed.Client``.
    progress, cancelled
        :data:`tailglide.progress.Progress` and :data:`tailglide.progress.CancelCheck` (module docstring).
    """
    check_callbacks(progress, cancelled)
    out = Path(out_dir) if out_dir is not None else None
    _check_request(scenario, out, resume, workers)
    if scenario.aero.source == "surrogate":
        scenario = scenario.replace(aero={"surrogate": str(scenario.surrogate_path().resolve())})
    own_problem = DesignProblem.from_scenario(scenario)
    reporter = Reporter(progress, cancelled)
    with contextlib.ExitStack() as stack:
        client = None
        if scheduler != "inprocess":
            from tailglide.cluster import dask_client

            client = stack.enter_context(dask_client(scheduler, workers, 1))[0]
        own_archive = _archive(own_problem, out / "evaluations_own.nc" if out is not None else None, resume)
        own = Evaluator(own_archive, client, reporter)
        if scenario.optimize.surrogate_shapes > 0:
            rounds = _surrogate_rounds(scenario, out, resume, client, own, reporter, verbose)
        else:
            rounds = [_search(own_archive, client, own, reporter)]  # searched on the own source: one archive
        map_ds, flown = _final_flights(scenario, own, rounds[-1], reporter)
    summary = _summary(scenario, rounds[-1], own_archive, rounds, flown.get("baseline"))
    if flown.get("paper_optimum") is not None:  # the paper's shape, flown with the scenario's own source
        summary["paper_optimum"] = flown["paper_optimum"]
    if out is not None:
        _write_results(out, summary, map_ds, own_problem, scenario.name)
    return summary


def range_map(evaluate: Evaluator, problem: DesignProblem, x_other, parts: int):
    """Objective and feasibility over the (L1, L2) grid of ``parts`` equal parts, flown by
    ``evaluate``, the other variables at ``x_other``'s (designs already in its archive, e.g. the
    grid search's on the same source, are not flown again)."""
    import xarray as xr

    from tailglide.studies.optimize.search import grid_levels

    l1, l2 = grid_levels(problem.bounds[:2], parts)
    x = np.array([[a, b, *np.asarray(x_other)[2:]] for a in l1 for b in l2])
    objective, margins = evaluate(x)
    shape = (l1.size, l2.size)
    rows = [evaluate.archive.rows[xi.tobytes()][1] for xi in x]
    height = np.array([r["height_m"] for r in rows]).reshape(shape)
    feasible = np.all(margins >= 0, axis=1).reshape(shape).astype(np.int8)
    fixed = {n: float(v) for n, v in zip(problem.names[2:], np.asarray(x_other)[2:])}
    opt = problem.scenario.optimize
    what = "range at T_b" if not problem.robust else f"{opt.robust_percentile:g}th percentile of the range at T_b"
    return xr.Dataset({"objective": (("l1_c", "l2_c"), objective.reshape(shape), {"units": "m", "long_name": what}),
                       "height_m": (("l1_c", "l2_c"), height, {"units": "m", "long_name": RESULTS["height_m"][1]}),
                       "feasible": (("l1_c", "l2_c"), feasible,
                                    {"units": "1", "long_name": "1 if every constraint holds"})},
                      coords={"l1_c": ("l1_c", l1, {"units": "1", "long_name": "L1 / c"}),
                              "l2_c": ("l2_c", l2, {"units": "1", "long_name": "L2 / c"})},
                      attrs={"fixed_variables": json.dumps(fixed), "search_source": _source_name(problem.scenario)})


def _try(own: Evaluator, x: np.ndarray) -> dict | None:
    """``x`` flown with the scenario's own source; None if that source has no data for it (a
    surrogate file whose bounds do not hold the shape)."""
    from tailglide.errors import AeroDataError

    try:
        own(x[None])
    except AeroDataError:
        return None
    return {"x": x.tolist(), **own.archive.rows[x.tobytes()][1]}


def _release(scenario: Scenario, problem: DesignProblem) -> list[float]:
    dep = scenario.deployment
    return [getattr(dep, n) for n in problem.names[2:]]


def _source_name(scenario: Scenario) -> str:
    aero = scenario.aero
    if aero.source == "surrogate":
        return f"Kriging surrogate {Path(aero.surrogate).name}"
    if aero.source != "builtin":
        return aero.source
    from tailglide.aero.settings import describe_options

    return f"built-in model ({describe_options(**aero.builtin_options())})"


def _summary(scenario: Scenario, final: Round, own: Archive, rounds: list, baseline: dict | None) -> dict:
    problem = final.problem
    base = baseline or {"x": [scenario.shape.l1_c, scenario.shape.l2_c, *_release(scenario, problem)],
                        "objective": float("nan")}
    summary = {"scenario": scenario.name, "variables": list(problem.names), "bounds": problem.bounds.tolist(),
               "objective": scenario.optimize.objective, "search_source": _source_name(problem.scenario),
               "own_source": _source_name(scenario),
               "designs_flown": sum(len(r.archive.rows) for r in rounds if r.archive is not own),
               "designs_flown_own_source": len(own.rows), "baseline": base, "methods": {},
               "rounds": [{"round": k, "search_source": _source_name(r.problem.scenario),
                           "designs": len(r.archive.rows),
                           "gaps": r.gaps(), "search_objective": {m: o.search.objective for m, o in r.outcomes.items()},
                           "recheck_objective": {m: (o.recheck or {}).get("objective") for m, o in r.outcomes.items()}}
                          for k, r in enumerate(rounds)]}
    for method, o in final.outcomes.items():
        summary["methods"][method] = {
            "search_x": None if o.search.x is None else o.search.x.tolist(), "search_objective": o.search.objective,
            "evaluations": o.search.evaluations, "generations": o.search.generations, "message": o.search.message,
            "recheck_x": None if o.recheck_x is None else o.recheck_x.tolist(), "recheck": o.recheck,
            "recheck_rank": o.recheck_rank}
    checked = [(m, e) for m, e in summary["methods"].items() if e["recheck"] is not None]
    if checked:
        method, e = max(checked, key=lambda t: t[1]["recheck"]["objective"])
        # NaN: no baseline
        gain = e["recheck"]["objective"] / base["objective"] - 1.0 if base["objective"] > 0 else float("nan")
        summary["best"] = {"method": method, "x": e["recheck_x"], **e["recheck"], "gain": gain}
    return summary

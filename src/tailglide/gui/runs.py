"""What the window runs, without Qt: a single flight, a deployment sweep or a Monte Carlo
campaign, each through the same public function as the command line, with a progress report
``progress(done, total, text)`` and a cancel check ``cancelled() -> bool``. A Monte Carlo campaign
gets them through the studies' own protocol (:mod:`tailglide.progress`)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

from tailglide.config.scenario import Scenario
from tailglide.progress import Cancelled, Event

Progress = Callable[[int, int, str], None]
CancelCheck = Callable[[], bool]
#: What a first run is waiting for (Numba compiles the kernels once, then reads them from its disk cache).
COMPILE_HINT = "the first run after installing compiles the kernels once, ~1 min"
#: Flights per chunk of a Monte Carlo campaign run from the window: small enough for a smooth
#: progress bar and a prompt cancel (results do not depend on it).
MC_CHUNK_SIZE = 500


__all__ = ["Cancelled", "RunResult", "single_flight", "sweep", "monte_carlo", "number_list", "parameter_sweep",
           "optimize", "with_value"]


@dataclass
class RunResult:
    """The outcome of one run: ``kind`` is "flight", "sweep" or "montecarlo"."""

    kind: str
    scenario: Scenario
    flight: object = None  # xarray.Dataset of tailglide.simulate
    studies: dict = field(default_factory=dict)  # study name -> Dataset of tailglide.studies.sweep.run_study
    campaign: object = None  # Dataset of tailglide.studies.montecarlo.run_campaign
    statistics: dict | None = None  # tailglide.studies.statistics.summarize of the campaign
    parameter: dict | None = None  # a parameter sweep: key, values, flights (None where refused), errors
    optimization: dict | None = None  # summary, range map, flights and tails before and after
    elapsed_s: float = 0.0


def single_flight(scenario: Scenario, progress: Progress, cancelled: CancelCheck) -> RunResult:
    """:func:`tailglide.simulate` (what ``tailglide simulate`` flies)."""
    from tailglide.studies.simulate import simulate

    t0 = time.perf_counter()
    progress(0, 1, f"preparing the flight (aerodynamic table, cg, step; {COMPILE_HINT})")
    ds = simulate(scenario)
    progress(1, 1, "flight done")
    return RunResult("flight", scenario, flight=ds, elapsed_s=time.perf_counter() - t0)


def number_list(text: str, option: str, field_name: str, unit: str) -> list[float]:
    """A comma-separated list checked as ``tailglide sweep --postures/--speeds`` checks it."""
    from tailglide.config.lists import number_list

    return number_list(text, option, field_name, unit)


def sweep(scenario: Scenario, progress: Progress, cancelled: CancelCheck, *, study: str = "all",
          postures_deg=None, speeds_m_s=None) -> RunResult:
    """:func:`tailglide.studies.sweep.run_study` for each study (``tailglide sweep``); cancel between studies."""
    from tailglide.studies import sweep as sw

    t0 = time.perf_counter()
    studies = sw.paper_studies(postures_deg, speeds_m_s)
    names = sw.STUDY_NAMES if study == "all" else (study,)
    results = {}
    for i, name in enumerate(names):
        if cancelled():
            raise Cancelled(f"sweep cancelled after {i} of {len(names)} studies")
        hint = f" ({COMPILE_HINT})" if i == 0 else ""
        progress(i, len(names), f"study {name}: {len(studies[name].cases)} cases{hint}")
        results[name] = sw.run_study(scenario, studies[name])
    progress(len(names), len(names), "sweep done")
    return RunResult("sweep", scenario, studies=results, elapsed_s=time.perf_counter() - t0)


def monte_carlo(scenario: Scenario, progress: Progress, cancelled: CancelCheck, *, n_samples: int,
                chunk_size: int = MC_CHUNK_SIZE) -> RunResult:
    """:func:`tailglide.studies.montecarlo.run_campaign` in this process; it asks ``cancelled``
    after each chunk and raises :class:`Cancelled`."""
    from tailglide.studies.montecarlo import run_campaign
    from tailglide.studies.statistics import summarize

    t0 = time.perf_counter()

    def on_event(event: Event) -> None:
        progress(event.done, event.total or n_samples, event.note or f"{event.done:,} of {n_samples:,} flights")

    if cancelled():
        raise Cancelled("Monte Carlo cancelled before the first flight")
    progress(0, n_samples, f"preparing the campaign (aerodynamic table, nominal flight; {COMPILE_HINT})")
    try:
        ds = run_campaign(scenario, n_samples, scheduler="inprocess", chunk_size=min(chunk_size, n_samples),
                          progress=on_event, cancelled=cancelled)
    except Cancelled as exc:
        raise Cancelled(f"Monte Carlo {exc}") from None
    return RunResult("montecarlo", scenario, campaign=ds, statistics=summarize(ds), elapsed_s=time.perf_counter() - t0)


def with_value(scenario: Scenario, key: str, value: float) -> Scenario:
    """``scenario`` with the dotted ``key`` set to ``value``, validated as a file is (a refused value
    raises :class:`~tailglide.errors.ScenarioError` naming it)."""
    from tailglide.config import scenario_from_dict

    data = scenario.model_dump()
    section, _, name = key.rpartition(".")
    target = data
    for part in section.split(".") if section else ():
        target = target[part]
    target[name] = value
    return scenario_from_dict(data, source="scenario", base_dir=scenario.base_dir)


def parameter_sweep(scenario: Scenario, progress: Progress, cancelled: CancelCheck, *, key: str,
                    values) -> RunResult:
    """:func:`tailglide.simulate` of ``scenario`` with ``key`` set to each of ``values`` (any number
    field); a value the scenario or the flight's set-up refuses is kept with its message and no
    flight. Cancel between flights."""
    from tailglide.errors import TailglideError
    from tailglide.studies.simulate import simulate

    t0 = time.perf_counter()
    values = [float(v) for v in values]
    flights, errors = [], []
    for i, value in enumerate(values):
        if cancelled():
            raise Cancelled(f"parameter sweep cancelled after {i} of {len(values)} flights")
        progress(i, len(values), f"{key} = {value:g}" + (f" ({COMPILE_HINT})" if i == 0 else ""))
        try:
            flights.append(simulate(with_value(scenario, key, value)))
            errors.append("")
        except TailglideError as exc:
            flights.append(None)
            errors.append(str(exc))
    progress(len(values), len(values), "parameter sweep done")
    return RunResult("parameter", scenario, parameter={"key": key, "values": values, "flights": flights,
                                                       "errors": errors}, elapsed_s=time.perf_counter() - t0)


def optimize(scenario: Scenario, progress: Progress, cancelled: CancelCheck, *, out_dir,
             resume: bool = False) -> RunResult:
    """:func:`tailglide.studies.optimize.run_optimization` of the scenario's ``[optimize]`` section in
    this process, its files in ``out_dir`` (as ``tailglide optimize --out DIR --scheduler inprocess
    [--resume]``); then the flights before and after."""
    from tailglide.io import load_netcdf
    from tailglide.studies.optimize import DesignProblem, run_optimization
    from tailglide.studies.simulate import simulate

    t0 = time.perf_counter()
    out = str(out_dir)

    def on_event(event: Event) -> None:
        text = "; ".join(t for t in (event.description, event.info, event.note) if t)
        progress(event.done, event.total or 0, text or f"{event.done} designs")

    progress(0, 0, f"optimising the shape ({COMPILE_HINT})")
    try:
        summary = run_optimization(scenario, out_dir=out, resume=resume, scheduler="inprocess", progress=on_event,
                                   cancelled=cancelled, verbose=False)
    except Cancelled as exc:
        raise Cancelled(f"optimisation {exc}") from None
    progress(0, 0, "flying the shapes before and after")
    best = summary.get("best")
    optimum = (DesignProblem.from_scenario(scenario).design_scenario(best["x"]).replace(name=f"{scenario.name} optimum")
               if best is not None else None)
    result = {"summary": summary, "out_dir": out, "map": load_netcdf(f"{out}/range_map.nc"),
              "before": simulate(scenario), "after": simulate(optimum) if optimum is not None else None,
              "tail_before": scenario.shape.tail(), "tail_after": optimum.shape.tail() if optimum else None,
              "optimum": optimum}
    return RunResult("optimize", scenario, optimization=result, elapsed_s=time.perf_counter() - t0)

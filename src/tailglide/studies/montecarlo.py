"""Monte Carlo campaigns: chunks of flights spread over Dask workers, resumable, reproducible.

Orchestration only: the draws (:mod:`tailglide.flight.deviations`), one compiled batch per chunk
(:func:`tailglide.flight.integrate.integrate_batch`) and the eq 5 verdicts (:mod:`tailglide.mission`).
Flight ``i`` draws from (seed, i) only, so results are bit-identical for any chunking or workers.

``out_dir`` holds ``campaign.json`` (the campaign's identity and fingerprint, a hash of scenario
JSON, n, seed, output interval and step), ``chunks/chunk_<start>_<stop>.nc`` (each finished chunk,
written atomically at once; removed at the end unless ``keep_chunks``), ``montecarlo.nc`` (written by
region as the chunks come, put in place at the end) and ``statistics.json``
(:mod:`tailglide.studies.montecarlo_store`). ``resume`` continues from the
chunk files whose fingerprint matches and finishes whatever step an interrupted run left undone.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
from concurrent.futures import ThreadPoolExecutor, wait
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from tailglide.cluster import SchedulerLost, check_workers, dask_client, scheduler_gone
from tailglide.config.scenario import Deviations, Scenario
from tailglide.errors import CampaignError, ScenarioError
from tailglide.flight.budget import check_budget
from tailglide.flight.setup import prepare
from tailglide.progress import CancelCheck, Cancelled, Progress, check_callbacks, check_cancelled, report
from tailglide.studies.montecarlo6 import PER_SAMPLE6, TRAJECTORIES6, lateral_attributes
from tailglide.studies.montecarlo_chunk import PER_SAMPLE, TRAJECTORIES, Flight, fly_chunk
from tailglide.studies.montecarlo_store import (
    IDENTITY_ATTRS,  # noqa: F401 (public)
    CampaignStore,
    FinalByRegion,
)
from tailglide.studies.simulate import divergence_message
from tailglide.studies.statistics import as_attributes, summarize

DEFAULT_CHUNK_SIZE, DEFAULT_WORKERS, DEFAULT_OUTPUT_INTERVAL_S = 2000, 1, 0.2  # 1 worker x all cores: measured fastest
#: Bounds of the chunk size chosen when none is given (:func:`auto_chunk_size`), and its memory cap.
AUTO_CHUNK_RANGE, AUTO_CHUNK_BYTES = (DEFAULT_CHUNK_SIZE, 10_000), 2**28
class CampaignIncomplete(RuntimeError):
    """Some chunks failed (e.g. a worker was killed); the finished ones are on disk."""


def campaign_identity(scenario: Scenario, n_samples: int, output_interval_s: float, dt_s: float) -> dict:
    """What makes two runs the same campaign (attributes of every file it writes); hashed into its fingerprint."""
    return {"scenario_json": json.dumps(scenario.model_dump(mode="json")), "n_samples": int(n_samples),
            "seed": scenario.deviations.seed, "output_interval_s": float(output_interval_s), "dt_s": float(dt_s)}


def _dataset(data: dict, time_s: np.ndarray, start: int, attrs: dict):
    """Arrays of flights ``start..`` as the campaign's Dataset (units and long names of the tables above)."""
    import xarray as xr

    n = len(data["x"])
    var = {k: (("sample", "time"), data[k], {"units": u, "long_name": ln})
           for k, (u, ln) in {**TRAJECTORIES, **TRAJECTORIES6}.items() if k in data}
    var.update({k: ("sample", data[k], {"units": u, "long_name": ln})
                for k, (u, ln) in {**PER_SAMPLE, **PER_SAMPLE6}.items() if k in data})
    sample = {"long_name": "flight index (draws from seed and index)"}
    coords = {"sample": ("sample", np.arange(start, start + n), sample),
              "time": ("time", time_s, {"units": "s", "long_name": "time since release"})}
    return xr.Dataset(var, coords=coords, attrs=attrs)


@dataclass(frozen=True, eq=False)
class Plan:
    """A campaign before it flies: what each chunk needs, its identity, the attributes of its file."""

    flight: Flight
    n_samples: int
    chunk_size: int
    identity: dict
    fingerprint: str
    attrs: dict
    time_s: np.ndarray

    def chunk_dataset(self, data: dict, start: int):
        """A finished chunk as the Dataset of its file (identity and fingerprint attached)."""
        return _dataset(data, self.time_s, start, {**self.identity, "fingerprint": self.fingerprint})


def auto_chunk_size(n_samples: int, workers: int, t_end_s: float, output_interval_s: float) -> int:
    """Flights per chunk when none is given: a quarter of each worker's share, within
    :data:`AUTO_CHUNK_RANGE`, and small enough that a chunk's outputs (12 float64 values per stored
    time and flight) stay under :data:`AUTO_CHUNK_BYTES`. Every chunk file costs about 0.1 s of
    fixed NetCDF overhead whatever its size, so 100,000 flights in 10 chunks instead of 50 save
    that overhead four times over; four chunks per worker keep the workers busy to the end."""
    n_out = math.floor(t_end_s / output_interval_s + 1e-9) + 2
    by_memory = max(1, AUTO_CHUNK_BYTES // (n_out * 12 * 8))
    lo, hi = AUTO_CHUNK_RANGE
    return int(min(by_memory, min(max(-(-int(n_samples) // (4 * int(workers))), lo), hi)))


def check_options(scenario: Scenario, n_samples, chunk_size, workers, output_interval_s) -> None:
    """Refuse a bad sample count, chunk size, worker count or output interval (one-line CampaignError)."""
    for name, value, low in (("n_samples (-n)", n_samples, 1), ("chunk size", chunk_size, 1)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise CampaignError(f"{name} = {value!r}: allowed: a whole number >= {low}")
    check_workers(workers)
    if not (np.isfinite(output_interval_s) and 0 < output_interval_s <= scenario.t_end_s):
        raise CampaignError(f"output interval = {output_interval_s!r} s: allowed: 0 < interval <= the end time "
                            f"{scenario.t_end_s:g} s")


def variable_names(scenario: Scenario) -> tuple[str, ...]:
    """The (sample, time) and per-sample variables of the scenario's campaign file."""
    names = (*TRAJECTORIES, *PER_SAMPLE)
    return (*names, *TRAJECTORIES6, *PER_SAMPLE6) if scenario.dynamics.model == "6dof" else names


def plan_campaign(scenario: Scenario, n_samples: int, output_interval_s: float, chunk_size: int) -> Plan:
    """Prepare the flight (aerodynamic table, step), fly the nominal sample, fix the identity and attributes."""
    m = scenario.mission
    if scenario.dynamics.model == "6dof":
        from tailglide.flight.setup6 import prepare6

        setup6 = prepare6(scenario)
        setup = replace(setup6.base, dt_s=setup6.dt_s)
    else:
        setup6, setup = None, prepare(scenario)
    # the whole campaign's steps and stored trajectories (float32), before anything is flown
    check_budget(scenario, setup.dt_s, n_flights=int(n_samples), output_interval_s=float(output_interval_s),
                 n_variables=len(TRAJECTORIES) + (len(TRAJECTORIES6) if setup6 is not None else 0),
                 bytes_per_value=4, flights_key="-n (n_samples)",
                 output_key="--output-interval (output_interval_s)")
    flight = Flight(setup.model, setup.initial_state, setup.dt_s, scenario.t_end_s, float(output_interval_s),
                    scenario.deviations, m, setup.wind, None if setup6 is None else setup6.model,
                    None if setup6 is None else setup6.initial_state)
    identity = campaign_identity(scenario, n_samples, output_interval_s, setup.dt_s)
    fp = hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:32]
    off = Deviations.model_validate({k: {"enabled": False}
                                     for k in ("process_noise", "cl", "cd", "cm", "density", "wind")})
    nominal = fly_chunk(replace(flight, deviations=off), 0, 1)
    if nominal["diverged"][0]:  # every sample would be a perturbation of a flight that is not one
        raise ScenarioError(divergence_message(setup, float(nominal["stop_time_s"][0])))
    attrs = {"title": f"tailglide Monte Carlo campaign: {scenario.name}", **identity, "fingerprint": fp,
             "chunk_size": int(chunk_size), "t_end_s": flight.t_end_s, "crossing_time_s": m.crossing_time_s,
             "chord_length_m": m.chord_length_m, "zone_radius_m": m.zone_radius_m, "uav_altitude_m": m.uav_altitude_m,
             "uav_speed_m_s": m.uav_speed_m_s, "Conventions": "CF-1.8",
             **{f"nominal_{k}": float(nominal[k][0]) for k in ("range_at_crossing_m", "height_at_crossing_m")}}
    if setup6 is not None:
        attrs.update(lateral_attributes(scenario, nominal))
    return Plan(flight, int(n_samples), int(chunk_size), identity, fp, attrs, nominal["time_s"])


def _todo(done: dict, n: int, chunk_size: int) -> list[tuple[int, int]]:
    """Chunks of at most ``chunk_size`` covering the samples that no finished chunk holds."""
    ranges, pos = [], 0
    for start in sorted(done) + [n]:
        ranges += [(a, min(a + chunk_size, start)) for a in range(pos, start, chunk_size)]
        pos = done[start][0] if start in done else n
    return ranges


def _gather(client, threads: int, flight: Flight, ranges, address: str):
    """Submit every chunk; yield ``(start, stop, arrays)`` as they finish, in any order."""
    from distributed import as_completed

    # flight (~0.1 MB) goes with each task, not scattered: a killed worker's tasks can then run again elsewhere
    futures = {client.submit(fly_chunk, flight, a, b, threads, pure=False): (a, b) for a, b in ranges}
    failed, finished = [], 0
    try:
        for fut in as_completed(futures):
            a, b = futures[fut]
            if fut.status == "finished":
                arrays = fut.result()
                finished += 1
                yield a, b, arrays
            elif scheduler_gone(client):
                raise SchedulerLost(address, finished, len(ranges))
            else:
                why = f"{fut.exception()!r}" if fut.status == "error" else fut.status
                failed.append(f"[{a}, {b}): {why}")
            fut.release()
    except Exception as exc:
        if scheduler_gone(client, exc):  # the connection broke under a result being fetched
            raise SchedulerLost(address, finished, len(ranges)) from None
        raise
    finally:
        if not scheduler_gone(client):
            client.cancel(list(futures))
    if failed:
        raise CampaignIncomplete(f"{len(failed)} of {len(ranges)} chunks failed, first {failed[0]}; "
                                 "the finished chunks are kept: run again with --resume to fly the rest")


def _chunk_source(stack: contextlib.ExitStack, plan: Plan, ranges, scheduler, workers: int,
                  numba_threads: int | None, connect_timeout_s: float, into: dict | None):
    """The finished chunks ``(start, stop, arrays)``: flown here one after the other (trajectories
    written into ``into`` when given), or on Dask (connected, or the local cluster started, before
    anything is written)."""
    if scheduler == "inprocess" or not ranges:
        return ((a, b, fly_chunk(plan.flight, a, b, numba_threads, into=into)) for a, b in ranges)
    scheduler = None if scheduler == "local" else scheduler
    client, threads = stack.enter_context(dask_client(scheduler, workers, numba_threads, connect_timeout_s))
    address = scheduler if isinstance(scheduler, str) else getattr(client.scheduler, "address", "?")
    return _gather(client, threads, plan.flight, ranges, address)


def _fly_missing(plan: Plan, done: dict, store: CampaignStore | None, source_args: tuple, *,
                 progress: Progress | None, cancelled: CancelCheck | None, on_chunk,
                 regions: FinalByRegion | None) -> dict:
    """Fly the chunks that ``done`` lacks, storing each as it finishes; ``done`` complete.

    Each chunk goes to its chunk file (the resume insurance) and then into ``regions`` (the result
    file written by region, given with ``store``; chunks already on disk are written into it
    first). In process this is done on a writer thread while the next chunk flies: the writes are
    mostly the copy into the page cache and the wait for the disk, which then hide behind the
    integrator. ``on_chunk`` follows each chunk's write, so in process it comes one chunk late
    (after the next chunk is flown); the progress and the cancel check follow each flown chunk. An
    interruption waits for the write under way, so every flown chunk is kept. On Dask the main process is idle while the
    workers fly, and writes each chunk as it arrives."""
    ranges = _todo(done, plan.n_samples, plan.chunk_size)
    flights = sum(stop - start for start, (stop, _) in done.items())
    pipelined = store is not None and source_args[0] == "inprocess"

    def write(data: dict, start: int, stop: int) -> None:  # in process on the writer thread, Dataset and all
        ds = plan.chunk_dataset(data, start)
        store.store_chunk(ds, start, stop)
        regions.write_chunk(ds, start)

    if regions is not None:
        for start, (_, arrays) in sorted(done.items()):
            regions.write_chunk(plan.chunk_dataset(arrays, start), start)
    with contextlib.ExitStack() as stack:
        chunks = _chunk_source(stack, plan, ranges, *source_args)
        writer = stack.enter_context(ThreadPoolExecutor(1, "tailglide-chunk-writer")) if pipelined else None
        if store is not None:
            store.mark("running")
        report(progress, done=flights, total=plan.n_samples, description="flights")
        pending: list = []  # (future, start, stop) of the chunk file being written

        def settle(keep: int) -> None:
            while len(pending) > keep:
                future, a, b = pending.pop(0)
                future.result()  # a failed write (a full disk) raises here
                if on_chunk is not None:
                    on_chunk(a, b)

        try:
            for start, stop, data in stack.enter_context(contextlib.closing(chunks)):
                if writer is not None:  # in process: settle the chunk written while this one flew
                    pending.append((writer.submit(write, data, start, stop), start, stop))
                    settle(1)
                else:
                    if store is not None:
                        write(data, start, stop)
                    if on_chunk is not None:
                        on_chunk(start, stop)
                done[start], flights = (stop, data), flights + stop - start
                report(progress, done=flights, total=plan.n_samples, description="flights")
                if flights < plan.n_samples:
                    check_cancelled(cancelled, f"after {flights:,} of {plan.n_samples:,} flights")
            settle(0)
        except (KeyboardInterrupt, Cancelled, CampaignIncomplete, SchedulerLost) as exc:
            wait([future for future, _, _ in pending])  # keep every flown chunk
            if store is not None:
                store.mark("interrupted" if isinstance(exc, (KeyboardInterrupt, Cancelled)) else "incomplete")
            raise
    return done


def _assemble(plan: Plan, done: dict, into: dict | None = None):
    """The finished chunks in sample order as the campaign's Dataset, its statistics in the attributes;
    ``(dataset, statistics)``. Arrays in ``into`` (flown in process) already hold their chunks' rows:
    only chunks read from disk are copied in."""
    order = sorted(done)
    if [done[s][0] for s in order[:-1]] != order[1:] or order[0] != 0 or done[order[-1]][0] != plan.n_samples:
        raise RuntimeError("chunks do not cover the samples exactly once")  # cannot happen: a bug if it does
    into = into or {}
    for k, full in into.items():
        for s in order:
            rows = done[s][1][k]
            if not np.shares_memory(rows, full):
                full[s:done[s][0]] = rows
    data = {k: into[k] if k in into else np.concatenate([done[s][1][k] for s in order])
            for k in done[order[0]][1] if k != "time_s"}
    ds = _dataset(data, plan.time_s, 0, plan.attrs)
    stats = summarize(ds)
    ds.attrs.update(as_attributes(stats))
    return ds, stats


def run_campaign(scenario: Scenario, n_samples: int, *, out_dir: str | Path | None = None,
                 chunk_size: int | None = None, workers: int = DEFAULT_WORKERS, scheduler=None,
                 resume: bool = False, output_interval_s: float = DEFAULT_OUTPUT_INTERVAL_S, keep_chunks: bool = False,
                 progress: Progress | None = None, cancelled: CancelCheck | None = None, on_chunk=None,
                 numba_threads: int | None = None, connect_timeout_s: float = 10.0):
    """Fly ``n_samples`` flights of ``scenario`` with its ``[deviations]``.

    Parameters
    ----------
    chunk_size
        Flights per chunk (one compiled batch, one file); None: :func:`auto_chunk_size`.
    scheduler
        ``"inprocess"`` (chunks flown in this process, no Dask, numba on every core), ``"local"`` (a
        LocalCluster of ``workers`` processes, one Dask thread each, numba on cores / workers
        threads), a scheduler address, or a ``distributed.Client``; None: ``"inprocess"`` for one
        worker, ``"local"`` for more. One local worker process only added its start (2.7 s) and the
        transfer of its results to the same flights: 8.4 s against 5.5 s in process for 100,000.
    out_dir
        Where chunk files, ``montecarlo.nc``, ``statistics.json`` go (None: nothing is written).
    progress, cancelled
        :data:`tailglide.progress.Progress` called with the flights done after each chunk (and
        with notes, e.g. a damaged chunk flown again); :data:`tailglide.progress.CancelCheck`
        asked after each chunk: True stops the campaign, keeps the finished chunks and raises
        :class:`tailglide.progress.Cancelled`.
    on_chunk
        ``on_chunk(start, stop)``, called after each finished chunk is stored.

    Returns
    -------
    xarray.Dataset
        Over ``(sample, time)`` (see README, "Monte Carlo").
    """
    check_callbacks(progress, cancelled)
    if scheduler is None:
        check_workers(workers)
        scheduler = "inprocess" if workers == 1 else "local"
    if chunk_size is None:
        check_options(scenario, n_samples, 1, workers, output_interval_s)
        chunk_size = auto_chunk_size(n_samples, workers, scenario.t_end_s, output_interval_s)
    check_options(scenario, n_samples, chunk_size, workers, output_interval_s)
    plan = plan_campaign(scenario, n_samples, output_interval_s, chunk_size)
    store = None
    if out_dir is not None:
        store = CampaignStore(Path(out_dir), plan.identity, plan.fingerprint, plan.time_s, variable_names(scenario))
    done, ds = ({}, None) if store is None else store.open(resume, lambda text: report(progress, note=text))
    finished_before = ds is not None
    with contextlib.ExitStack() as stack:
        regions = None
        if ds is None:
            # in process, the trajectories go straight into the campaign's arrays (no concatenation)
            into = None
            if scheduler == "inprocess" and plan.flight.model6 is None:
                into = {k: np.empty((plan.n_samples, plan.time_s.size), dtype=np.float32) for k in TRAJECTORIES}
            if store is not None:
                regions = stack.enter_context(store.final_by_region(plan.attrs))
            source_args = (scheduler, workers, numba_threads, connect_timeout_s, into)
            done = _fly_missing(plan, done, store, source_args, progress=progress, cancelled=cancelled,
                                on_chunk=on_chunk, regions=regions)
            ds, stats = _assemble(plan, done, into)
        if store is not None:
            store.finish(ds, summarize(ds) if finished_before else stats, keep_chunks=keep_chunks,
                         write_final=not finished_before, regions=regions)
    return ds

"""Monte Carlo campaign throughput, end to end, against SciPy and against itself without Dask.

    python benchmarks/bench_montecarlo.py            # 10,000 and 100,000 samples
    python benchmarks/bench_montecarlo.py --quick    # 10,000 only
    python benchmarks/bench_montecarlo.py --sizes 100000 --variants inproc,inproc2000,dask12 --repeat 1

The paper's baseline with every deviation on (CL, CD, Cm, density, process noise). Each campaign
is timed end to end -- sampling, flight, eq 5 verdicts, statistics, chunk files and
``montecarlo.nc`` written -- and reported in sample-steps per second (flights x RK4 steps).
Printed, all measured in this run:

* the eq 5 values at T_b of a 10,000-flight chunk, vectorised (now) against the loop over flights
  they replaced (before), checked equal;
* ``scheduler="inprocess"`` (chunks flown in this process, numba on every core), in the campaign's
  own chunks and in chunks of 2000 (the former default: five times the chunk files);
* a Dask LocalCluster started and stopped by the campaign, in both layouts: 1 worker process x
  2 numba threads (``scheduler="local"``; the default for one worker is in process) and 2 worker
  processes x 1 numba thread (the default for ``workers=2``); and 2 x 1 on a cluster
  that is already running (what ``--scheduler ADDRESS`` gives);
  each the best of ``--repeat`` runs, the variants interleaved so that load from other processes
  on the machine falls on all of them alike;
* the integrator alone on the same flights (one batch per chunk, nothing else), with the block kernel
  (now) and the one-sample reference kernel (before), and their ratio;
* the same campaign flown one trajectory at a time with SciPy ``solve_ivp`` (RK45, rtol 1e-6;
  timed on a subset and scaled by N; no process noise, which the reference solver does not take).

Each campaign line gives its best time over the integrator's best (target: within 15 %), and the
same ratio in each round, where the integrator alone and every variant run back to back. The Dask
overhead is (LocalCluster time) / (in-process time) - 1.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time

import numpy as np


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="10,000 samples only")
    parser.add_argument("--sizes", default=None, help="comma-separated sample counts (overrides --quick)")
    parser.add_argument("--chunk-size", type=int, default=None, help="default: the campaign's own choice")
    parser.add_argument("--repeat", type=int, default=2, help="best of this many interleaved runs")
    parser.add_argument("--variants", default=None,
                        help=f"comma-separated subset of {','.join(VARIANTS)} (default: all)")
    args = parser.parse_args()
    sizes = (10_000,) if args.quick else (10_000, 100_000)
    if args.sizes:
        sizes = tuple(int(v) for v in args.sizes.split(","))

    from distributed import Client, LocalCluster

    from tailglide import Scenario
    from tailglide.flight.deviations import sample_deviations
    from tailglide.flight.integrate import integrate_batch
    from tailglide.flight.reference import solve_reference
    from tailglide.flight.setup import prepare
    from tailglide.studies.montecarlo import DEFAULT_OUTPUT_INTERVAL_S, DEFAULT_WORKERS, auto_chunk_size, run_campaign

    scenario = Scenario(name="paper_baseline")
    setup = prepare(scenario)
    t_end, dt = scenario.t_end_s, setup.dt_s
    n_steps = math.ceil(t_end / dt - 1e-9)
    run_campaign(scenario, 200, scheduler="inprocess")  # compile / load the caches outside the timing
    load = os.getloadavg()[0]
    print(f"baseline, all deviations on: {t_end:.3f} s flight, RK4 step {dt * 1e3:.3f} ms ({n_steps} steps), "
          f"chunks of {args.chunk_size or 'auto'}, {os.cpu_count()} cores, load average {load:.1f} at start")

    def campaign(n, **kw):
        kw = {"chunk_size": args.chunk_size, **kw}
        with tempfile.TemporaryDirectory() as d:
            return timed(lambda: run_campaign(scenario, n, out_dir=d, **kw))

    def integrator_alone(n, kernel="block"):
        chunk = args.chunk_size or auto_chunk_size(n, DEFAULT_WORKERS, t_end, DEFAULT_OUTPUT_INTERVAL_S)

        def run():
            for a in range(0, n, chunk):
                dev = sample_deviations(scenario.deviations, a, min(a + chunk, n))
                y0 = np.repeat(setup.initial_state[None], dev.stop - dev.start, axis=0)
                integrate_batch(setup.model, y0, t_end_s=t_end, dt_s=dt, output_interval_s=0.2, factors=dev.factors,
                                noise_sigma_m_s_sqrt_s=dev.noise_sigma, noise_keys=dev.noise_keys, kernel=kernel)
        return timed(run)

    n_ref = 10
    dev = sample_deviations(scenario.deviations, 0, n_ref)
    t_ref_one = timed(lambda: [solve_reference(setup.model, setup.initial_state, t_end_s=t_end,
                                               factors=tuple(dev.factors[i]),
                                               rtol=1e-6, atol=1e-8) for i in range(n_ref)]) / n_ref

    def rate(n, t):
        return f"{t:7.1f} s  {n * n_steps / t / 1e6:6.2f} M sample-steps/s"

    verdicts(scenario, setup, n_steps)
    results, default = {}, {1: "inproc", 2: "dask"}[DEFAULT_WORKERS]  # one worker: in process
    variants = {
        "inproc": ("campaign, scheduler='inprocess'              ", dict(scheduler="inprocess")),
        "inproc2000": ("  the same in chunks of 2000 (the old default)", dict(scheduler="inprocess", chunk_size=2000)),
        "dask": ("campaign, LocalCluster 2 workers x 1 thread  ", dict(workers=2)),
        "dask12": ("campaign, LocalCluster 1 worker x 2 threads  ", dict(workers=1, scheduler="local")),
        "running": ("campaign, running cluster 2 x 1 (--scheduler)", None),
    }
    chosen = set(args.variants.split(",")) if args.variants else set(VARIANTS)
    variants = {k: v for k, v in variants.items() if k in chosen}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        if "running" in variants:
            variants["running"] = (variants["running"][0], dict(scheduler=client, numba_threads=1))
        client.run(lambda: __import__("tailglide.studies.montecarlo"))  # a running cluster has its imports done
        for n in sizes:
            print(f"\n{n:,} samples ({n * n_steps / 1e6:.0f} M sample-steps), best of {args.repeat}, "
                  "variants interleaved")
            # the reference kernel only for the kernel ratio (best of two at most: it takes 5x as long)
            r = results[n] = {"reference": min(integrator_alone(n, "reference") for _ in range(min(args.repeat, 2)))}
            rounds = []  # the integrator alone and every variant, back to back in each round
            for _ in range(args.repeat):  # interleaved: load from other processes hits every variant alike
                one = {"alone": integrator_alone(n)}
                rounds.append({**one, **{key: campaign(n, **kw) for key, (_, kw) in variants.items()}})
            for key in ("alone", *variants):
                r[key] = min(t[key] for t in rounds)
            print(f"  integrator alone (no verdicts, no files)       {rate(n, r['alone'])}")
            print(f"  the same, reference kernel (before the blocks) {rate(n, r['reference'])}   block kernel "
                  f"{r['reference'] / r['alone']:.2f}x faster")
            for key, (label, _) in variants.items():
                ratios = [t[key] / t["alone"] - 1 for t in rounds]
                each = ", ".join(f"{v:+.0%}" for v in ratios) + f"; median {np.median(ratios):+.1%}"
                print(f"  {label} {rate(n, r[key])}   {r[key] / r['alone'] - 1:+6.1%} on the integrator"
                      + ("   (default)" if key == default else "") + f"   (each round: {each})")
            t_scipy = t_ref_one * n
            best = min(r[k] for k in variants)
            print(f"  SciPy solve_ivp one at a time (from {n_ref})     {t_scipy:7.0f} s   "
                  f"ratio {t_scipy / best:.0f}x (fastest campaign)")
            print(f"  target >= 20 M sample-steps/s end to end: {'met' if n * n_steps / best >= 20e6 else 'NOT met'}")
            med = min(np.median([t[k] / t["alone"] for t in rounds]) for k in variants) - 1
            print(f"  target: campaign within 15 % of the integrator alone: best against best "
                  f"{'met' if best <= 1.15 * r['alone'] else 'NOT met'} ({best / r['alone'] - 1:+.1%}), "
                  f"median of the rounds {'met' if med <= 0.15 else 'NOT met'} ({med:+.1%})")

    n = sizes[-1]
    r = results[n]
    if {"inproc", "dask", "dask12", "running"} <= set(variants):
        print(f"\nDask overhead at {n:,} samples: LocalCluster started by the campaign "
              f"{r['dask12'] / r['inproc'] - 1:+.1%} (1 x 2), {r['dask'] / r['inproc'] - 1:+.1%} (2 x 1); "
              f"already running 2 x 1 {r['running'] / r['inproc'] - 1:+.1%} (target < 15 %)")
        print(f"time for {n:,} samples end to end: {r[default]:.1f} s (default), {r['inproc']:.1f} s (in-process)")
        print(f"layouts at {n:,}: 2 workers x 1 thread {r['dask']:.1f} s, 1 worker x 2 threads {r['dask12']:.1f} s -> "
              f"{'2 x 1' if r['dask'] <= r['dask12'] else '1 x 2'} faster")
    print(f"load average at end {os.getloadavg()[0]:.1f}")


def verdicts(scenario, setup, n_steps, n=10_000):
    """Eq 5 verdicts of one 10,000-flight chunk: the vectorised values at T_b against the loop over
    flights they replaced (np.interp per flight), same trajectories, same run."""
    from tailglide.flight.deviations import sample_deviations
    from tailglide.flight.integrate import integrate_batch
    from tailglide.mission import values_at

    dev = sample_deviations(scenario.deviations, 0, n)
    y0 = np.repeat(setup.initial_state[None], n, axis=0)
    r = integrate_batch(setup.model, y0, t_end_s=scenario.t_end_s, dt_s=setup.dt_s, output_interval_s=0.2,
                        factors=dev.factors, noise_sigma_m_s_sqrt_s=dev.noise_sigma, noise_keys=dev.noise_keys)
    tb = min(scenario.mission.crossing_time_s, scenario.t_end_s)

    def loop():  # the former mission.evaluate: one np.interp per flight and variable
        out = []
        for rows in (r.states[..., 4], r.states[..., 5]):
            vals = []
            for row in rows:
                ok = ~np.isnan(row)
                vals.append(np.nan if not ok.any() else float(np.interp(min(tb, r.time_s[ok][-1]), r.time_s[ok],
                                                                           row[ok])))
            out.append(np.array(vals))
        return out

    def vectorised():
        return [values_at(r.time_s, r.states[..., j], tb) for j in (4, 5)]

    assert all(np.array_equal(a, b, equal_nan=True) for a, b in zip(loop(), vectorised()))
    t_loop = min(timed(loop) for _ in range(3))
    t_vec = min(timed(vectorised) for _ in range(3))
    print(f"\neq 5 range and height at T_b, {n:,} flights: loop over flights {t_loop * 1e3:.1f} ms, vectorised "
          f"{t_vec * 1e3:.1f} ms ({t_loop / t_vec:.0f}x; {t_loop / (n * n_steps) * 1e9:.2f} -> "
          f"{t_vec / (n * n_steps) * 1e9:.3f} ns per sample-step)")


VARIANTS = ("inproc", "inproc2000", "dask", "dask12", "running")


if __name__ == "__main__":
    main()

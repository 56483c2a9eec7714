"""Simulator throughput against SciPy, measured in one run.

    python benchmarks/bench_simulate.py            # full: 10,000-sample batch
    python benchmarks/bench_simulate.py --quick    # 1,000 samples

Prints, for the paper's baseline (built-in aerodynamics, 10 s):

* one trajectory: the compiled RK4 against ``scipy.integrate.solve_ivp`` (RK45, a plain Python
  right-hand side calling the same dynamics), as trajectories per second; and on the calling
  thread (now: a batch smaller than the thread pool) against the thread pool (before), 20 calls
  each, best, median and worst;
* a batch of N, the block kernel against the one-sample reference kernel it replaced, with +-2 % CL/CD
  scaling and with every deviation on (process noise and the density deviate too);
* a batch of N with +-2 % CL/CD scaling: against the same campaign flown one trajectory at a time
  with solve_ivp (timed on a subset and scaled by N; the per-trajectory cost is flat), as
  trajectories per second and sample-steps per second;
* the same batch in a 5 m/s power-law wind with moderate Dryden turbulence and a 1-cosine gust,
  against the batch in calm air (same keys), as a ratio of times;
* building the aerodynamic table of a new shape (disk and memory caches bypassed).

Ratios are against the baseline measured in the same run, so machine noise largely cancels.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

from timing import best_of


def cpu_time(fn) -> float:
    """CPU time of one call of ``fn`` [s] (all threads of this process)."""
    t0 = time.process_time()
    fn()
    return time.process_time() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="1,000 samples instead of 10,000")
    parser.add_argument("--samples", type=int, default=None)
    args = parser.parse_args()
    n = args.samples or (1000 if args.quick else 10_000)

    from tailglide import Scenario
    from tailglide.aero.builtin import builtin_aero
    from tailglide.flight import integrate
    from tailglide.flight.integrate import integrate_batch
    from tailglide.flight.reference import solve_reference
    from tailglide.flight.setup import prepare
    from tailglide.geometry import DuctedTail

    setup = prepare(Scenario())
    t_end = setup.scenario.t_end_s
    dt = setup.dt_s
    n_steps = math.ceil(t_end / dt - 1e-9)
    y0 = setup.initial_state
    kw = dict(t_end_s=t_end, dt_s=dt, output_interval_s=0.05)
    integrate_batch(setup.model, y0[None], **kw)  # compile / load the cache outside the timing
    solve_reference(setup.model, y0, t_end_s=t_end, rtol=1e-6, atol=1e-8)

    print(f"baseline scenario: {t_end:.3f} s flight, RK4 step {dt * 1e3:.3f} ms ({n_steps} steps), 2 cores")
    t_one = best_of(lambda: integrate_batch(setup.model, y0[None], **kw), 20)
    t_ref = best_of(lambda: solve_reference(setup.model, y0, t_end_s=t_end, rtol=1e-6, atol=1e-8), 3)
    print(f"one trajectory   tailglide {t_one * 1e3:8.3f} ms   solve_ivp RK45 (rtol 1e-6) {t_ref * 1e3:8.1f} ms"
          f"   ratio {t_ref / t_one:8.1f}x")
    serial = integrate._integrate_serial
    integrate._integrate_serial = integrate._integrate  # the former path: one flight on the thread pool
    try:
        integrate_batch(setup.model, y0[None], **kw)
        pool = [best_of(lambda: integrate_batch(setup.model, y0[None], **kw), 1) for _ in range(20)]
    finally:
        integrate._integrate_serial = serial
    mine = [best_of(lambda: integrate_batch(setup.model, y0[None], **kw), 1) for _ in range(20)]
    print(f"one trajectory, on the calling thread (now) / on the thread pool (before): best {min(mine) * 1e3:.3f} / "
          f"{min(pool) * 1e3:.3f} ms, median {np.median(mine) * 1e3:.3f} / {np.median(pool) * 1e3:.3f} ms, worst "
          f"{max(mine) * 1e3:.3f} / {max(pool) * 1e3:.3f} ms ({np.median(pool) / np.median(mine):.1f}x at the median;"
          f" load average {os.getloadavg()[0]:.1f})")

    rng = np.random.default_rng(1)
    factors = np.ones((n, 4))
    factors[:, 3] = 0.0  # nominal density
    factors[:, 0] = 1.0 + 0.02 * rng.standard_normal(n)
    factors[:, 1] = 1.0 + 0.02 * rng.standard_normal(n)
    states = np.repeat(y0[None], n, axis=0)
    t_batch = best_of(lambda: integrate_batch(setup.model, states, factors=factors, **kw), 3)
    t_old = best_of(lambda: integrate_batch(setup.model, states, factors=factors, kernel="reference", **kw), 3)
    keys = rng.integers(0, 2**63, n).astype(np.uint64)
    noisy = dict(kw, factors=factors, noise_sigma_m_s_sqrt_s=(0.1, 0.1), noise_keys=keys)
    factors[:, 3] = rng.standard_normal(n)  # and the density deviate: every deviation on
    t_new_all = best_of(lambda: integrate_batch(setup.model, states, **noisy), 3)
    t_old_all = best_of(lambda: integrate_batch(setup.model, states, kernel="reference", **noisy), 3)
    print(f"batch of {n:,}, block kernel (now) / reference kernel (before), side by side:")
    for label, new, old in (("CL/CD factors     ", t_batch, t_old), ("every deviation on", t_new_all, t_old_all)):
        print(f"  {label} {n * n_steps / new / 1e6:6.1f} / {n * n_steps / old / 1e6:6.1f} M sample-steps/s   "
              f"ratio {old / new:5.2f}x   (target >= 3x)")
    # the same on one thread, in CPU time: what a loaded machine distorts least
    import numba

    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        cpu = {k: min(cpu_time(lambda k=k: integrate_batch(setup.model, states, kernel=k, **noisy)) for _ in range(3))
               for k in ("block", "reference")}
    finally:
        numba.set_num_threads(threads)
    print(f"  every deviation on, one thread, CPU time: {n * n_steps / cpu['block'] / 1e6:6.1f} / "
          f"{n * n_steps / cpu['reference'] / 1e6:6.1f} M sample-steps/s   "
          f"ratio {cpu['reference'] / cpu['block']:5.2f}x")
    factors[:, 3] = 0.0
    n_ref = 10
    t0 = time.perf_counter()
    for i in range(n_ref):
        solve_reference(setup.model, y0, t_end_s=t_end, factors=tuple(factors[i]), rtol=1e-6, atol=1e-8)
    t_ref_batch = (time.perf_counter() - t0) / n_ref * n
    sps = n * n_steps / t_batch
    print(f"batch of {n:,}  tailglide {t_batch:8.3f} s    ({n / t_batch:,.0f} traj/s, {sps / 1e6:.1f} M "
          "sample-steps/s)")
    print(f"                 solve_ivp one at a time {t_ref_batch:8.1f} s (from {n_ref} flights)   ratio "
          f"{t_ref_batch / t_batch:8.1f}x")
    print(f"                 target >= 20 M sample-steps/s: {'met' if sps >= 20e6 else 'NOT met'}")

    from tailglide.wind import Gust, SteadyWind, WindField
    from tailglide.wind.dryden import severity_w20_m_s

    windy = WindField.build(SteadyWind(profile="power", speed_m_s=5.0, direction_rad=math.radians(290.0)),
                            heading_rad=math.radians(45.0), w20_m_s=severity_w20_m_s("moderate"),
                            gust=Gust(3.0, 60.0, 3.0, speed_m_s=60.0))
    keys = np.arange(1, n + 1, dtype=np.uint64)
    integrate_batch(setup.model, states[:2], factors=factors[:2], noise_keys=keys[:2], wind=windy, **kw)
    t_calm = best_of(lambda: integrate_batch(setup.model, states, factors=factors, noise_keys=keys, **kw), 3)
    t_wind = best_of(lambda: integrate_batch(setup.model, states, factors=factors, noise_keys=keys, wind=windy,
                                             **kw), 3)
    print(f"batch of {n:,} in wind + moderate turbulence + gust {t_wind:8.3f} s, calm {t_calm:8.3f} s   ratio "
          f"{t_wind / t_calm:.2f}x")

    shapes = [DuctedTail(gap_m=0.2 * g, stagger_m=0.2 * s) for g, s in [(0.8, 0.1), (0.5, -0.4), (1.2, 0.3)]]
    builtin_aero(shapes[0], use_cache=False)  # imports and section data loaded once
    t_table = min(best_of(lambda t=t: builtin_aero(t, use_cache=False), 1) for t in shapes[1:])
    t_table_2d = best_of(lambda: builtin_aero(shapes[1], span_model="2d", use_cache=False), 1)
    print(f"aero table, new shape: 3d {t_table:.3f} s, 2d {t_table_2d:.3f} s   (target < 1 s)")


if __name__ == "__main__":
    main()

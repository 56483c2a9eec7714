"""Summary statistics of a Monte Carlo campaign (a Dataset from :mod:`tailglide.studies.montecarlo`).

* range and height at T_b (and the time inside the hemisphere, the distance to the UAV at T_b):
  mean, standard deviation (``ddof = 1``) and the 5th, 50th and 95th percentiles (linear
  interpolation between order statistics, NumPy's default);
* the probability that every constraint of eq 5 holds (and each constraint alone): the observed
  fraction with its 95 % Wilson score interval, which stays inside [0, 1] and keeps its coverage
  near 0 and 1, where the normal-approximation interval does not.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import ndtri

PERCENTILES = (5, 50, 95)
CONFIDENCE = 0.95
#: Per-sample variables summarised by moments and percentiles: name -> label.
QUANTITIES = {
    "range_at_crossing_m": "range at T_b",
    "height_at_crossing_m": "height at T_b",
    "time_inside_zone_s": "time inside hemisphere",
    "uav_distance_at_crossing_m": "distance to UAV at T_b",
    "drift_at_crossing_m": "lateral drift at T_b",  # 6-DOF campaigns only
}
#: Per-sample 0/1 flags summarised as probabilities: name -> label.
PROBABILITIES = {
    "mission_success": "every constraint of eq 5",
    "above_ground": "above ground at T_b",
    "inside_chord": "inside zone chord",
    "below_release": "not above the release height at T_b",
    "inside_footprint": "inside the hemisphere's footprint at T_b",  # 6-DOF campaigns only
    "away_from_track": "at least min_track_offset_m from the UAV's track at T_b",
}


def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion.

    (p + z^2/2n -+ z sqrt(p (1 - p)/n + z^2/4n^2)) / (1 + z^2/n), p = successes / n and z the
    two-sided normal quantile (1.96 at 95 %). 8 of 10 gives (0.490, 0.943).
    """
    if not (n >= 1 and 0 <= successes <= n):
        raise ValueError(f"successes = {successes}, n = {n}: allowed: n >= 1 and 0 <= successes <= n")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence = {confidence}: allowed: 0 < confidence < 1")
    z = float(ndtri(0.5 + 0.5 * confidence))
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denom
    return (0.0 if successes == 0 else centre - half), (1.0 if successes == n else centre + half)


def summarize(ds, confidence: float = CONFIDENCE) -> dict:
    """Statistics of a campaign Dataset as a JSON-ready dict:
    ``{"n_samples", "confidence", "diverged", "quantities": {name: {label, units, mean, std, p5, p50, p95}},
    "probabilities": {name: {label, successes, probability, wilson_low, wilson_high}}}``.

    Flights that diverged numerically (``diverged`` = 1) are not results: the quantities are over
    the other flights only (NaN when none is left), and for the probabilities a diverged flight
    counts as a failure of every constraint (the estimates are then lower bounds); ``diverged``
    is their number."""
    n = int(ds.sizes["sample"])
    diverged = np.asarray(ds["diverged"].values, dtype=bool) if "diverged" in ds else np.zeros(n, dtype=bool)
    n_ok = int(n - np.count_nonzero(diverged))
    out: dict = {"n_samples": n, "confidence": confidence, "diverged": n - n_ok, "quantities": {}, "probabilities": {}}
    for name, label in QUANTITIES.items():
        if name not in ds:
            continue
        x = np.asarray(ds[name].values, dtype=float)[~diverged]
        pct = np.percentile(x, PERCENTILES) if n_ok else np.full(len(PERCENTILES), math.nan)
        out["quantities"][name] = {
            "label": label, "units": ds[name].attrs.get("units", ""), "mean": float(np.mean(x)) if n_ok else math.nan,
            "std": float(np.std(x, ddof=1)) if n_ok > 1 else math.nan,
            **{f"p{p}": float(v) for p, v in zip(PERCENTILES, pct)},
        }
    for name, label in PROBABILITIES.items():
        if name not in ds:
            continue
        if name == "mission_success" and "inside_footprint" in ds:  # a 6-DOF campaign's verdict
            label = "every constraint (eq 5, footprint, track margin)"
        k = int(np.count_nonzero(np.asarray(ds[name].values)[~diverged]))
        lo, hi = wilson_interval(k, n, confidence)
        out["probabilities"][name] = {"label": label, "successes": k, "probability": k / n, "wilson_low": lo,
                                      "wilson_high": hi}
    return out


def as_attributes(stats: dict) -> dict:
    """The statistics flattened into NetCDF attributes ``stat_<variable>_<measure>``."""
    attrs = {"stat_confidence": stats["confidence"]}
    for group in ("quantities", "probabilities"):
        for name, entry in stats[group].items():
            attrs.update({f"stat_{name}_{k}": v for k, v in entry.items() if k not in ("label", "units")})
    return attrs


def markdown_table(stats: dict) -> str:
    """The same two tables in Markdown (for reports and the README)."""
    pcts = [f"p{p}" for p in PERCENTILES]
    lines = ["| quantity | mean | std | " + " | ".join(pcts) + " |", "|---" * (3 + len(pcts)) + "|"]
    for e in stats["quantities"].values():
        lines.append(f"| {e['label']} [{e['units']}] | " + " | ".join(f"{e[k]:.2f}" for k in ("mean", "std", *pcts))
                     + " |")
    lines += ["", f"| probability of | estimate | {stats['confidence']:.0%} Wilson interval | count |",
              "|---|---|---|---|"]
    for e in stats["probabilities"].values():
        lines.append(f"| {e['label']} | {e['probability']:.4f} | [{e['wilson_low']:.4f}, {e['wilson_high']:.4f}] | "
                     f"{e['successes']:,} / {stats['n_samples']:,} |")
    return "\n".join(lines)

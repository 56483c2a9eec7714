"""The surrogate a search flies on: fitted to the built-in model over the design bounds (the
paper's Kriging layer), then refined where the search ends.

Round 0 fits a Kriging surrogate to a Latin hypercube of ``surrogate_shapes`` shapes x
``surrogate_flow_points`` conditions. The search's best design is then re-flown with the built-in
model; where the two ranges differ by more than ``infill_tolerance`` (relative), the built-in model
is sampled at that design's shape (``2 x surrogate_flow_points`` conditions, a Latin hypercube in
(alpha, V, H)) and the surrogate refitted with round 0's hyper-parameters (one factorisation,
no new likelihood search), for at most ``infill_rounds`` rounds. A range is very sensitive to the
trim angle, i.e. to Cm near alpha = 0 at the 1e-3 level, which a global fit misses where it has few
samples — at the edges of the bounds, where the optimum of this problem lies; the infill puts the
samples there.

Each round's surrogate is written as ``surrogate_<k>.nc`` with an identity (bounds, design sizes,
seed, infill shapes); a resumed run reloads a file whose identity matches instead of refitting.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tailglide.config.scenario import Scenario
from tailglide.errors import CampaignError

#: Flow ranges of a surrogate fitted for a search: alpha from ALPHA_LOW_DEG to the largest
#: posture + ALPHA_MARGIN_DEG; speeds SPEED_FACTORS x the release speeds; heights 0...H1 + 100 m.
ALPHA_LOW_DEG, ALPHA_MARGIN_DEG, SPEED_FACTORS = -6.0, 4.0, (0.6, 1.6)


def surrogate_bounds(scenario: Scenario):
    """Design bounds of a surrogate fitted for ``scenario``'s search (module constants)."""
    from tailglide.surrogate.doe import DesignBounds

    opt, dep = scenario.optimize, scenario.deployment
    var = opt.variables
    speeds = var.get("speed_m_s", (dep.speed_m_s, dep.speed_m_s))
    postures = var.get("posture_deg", (dep.posture_deg, dep.posture_deg))
    return DesignBounds(l1_c=var["l1_c"], l2_c=var["l2_c"],
                        alpha_deg=(ALPHA_LOW_DEG, max(12.0, postures[1] - dep.flight_path_deg + ALPHA_MARGIN_DEG)),
                        speed_m_s=(SPEED_FACTORS[0] * speeds[0], SPEED_FACTORS[1] * speeds[1]),
                        altitude_m=(0.0, dep.altitude_m + 100.0))


def _identity(scenario: Scenario, infill_shapes: list) -> str:
    opt, shape = scenario.optimize, scenario.shape
    return json.dumps({"bounds": surrogate_bounds(scenario).to_json(), "shapes": opt.surrogate_shapes,
                       "flow_points": opt.surrogate_flow_points, "seed": opt.seed,
                       "shape": shape.model_dump(include={"airfoil", "chord_m", "span_m"}),
                       **scenario.aero.builtin_options(), "infill": infill_shapes}, sort_keys=True)


def _evaluate(scenario: Scenario, design):
    from tailglide.surrogate import doe

    s = scenario.shape
    return doe.evaluate(design, doe.builtin_source(**scenario.aero.builtin_options()), airfoil=s.airfoil,
                        chord_m=s.chord_m, span_m=s.span_m)


def _reuse(path: Path, identity: str):
    from tailglide.surrogate.kriging import load_surrogate

    if path.exists():
        model = load_surrogate(path)
        if model.samples.attrs.get("search_identity") == identity:
            return model
    return None


def fit_round(scenario: Scenario, out_dir: Path, k: int, previous=None, infill_shapes: list | None = None, *,
              verbose: bool = True):
    """The round-``k`` surrogate (module docstring): fitted, or reloaded if ``out_dir`` holds
    the same one. ``previous`` is round ``k - 1``'s model; ``infill_shapes`` every shape added
    so far, ``[[l1_c, l2_c], ...]``. Returns ``(path, model)``."""
    import xarray as xr

    from tailglide.surrogate import doe
    from tailglide.surrogate.kriging import KrigingSurrogate

    opt = scenario.optimize
    if scenario.aero.source != "builtin":
        raise CampaignError(f"optimize.surrogate_shapes = {opt.surrogate_shapes} with aero.source = "
                            f"'{scenario.aero.source}': "
                            "allowed: a surrogate is fitted to the built-in model (source = 'builtin'); with "
                            "source = 'surrogate' set surrogate_shapes = 0 to search on that file")
    infill_shapes = [list(map(float, s)) for s in (infill_shapes or [])]
    path, identity = out_dir / f"surrogate_{k}.nc", _identity(scenario, infill_shapes)
    model = _reuse(path, identity)
    if model is not None:
        return path, model
    bounds = surrogate_bounds(scenario)
    if k == 0:
        samples = _evaluate(scenario, doe.latin_hypercube(bounds, opt.surrogate_shapes,
                                                          flow_points=opt.surrogate_flow_points,
                                                          seed=opt.seed))
        samples.attrs["search_identity"] = identity
        model = KrigingSurrogate.fit(samples, seed=opt.seed, verbose=verbose)
    else:
        if previous is None:
            raise ValueError("fit_round: rounds after 0 need the previous round's model")
        new = [s for s in infill_shapes if not any(np.allclose(s, t) for t in _shapes(previous))]
        parts = [previous.samples]
        for j, (l1, l2) in enumerate(new):
            local = doe.DesignBounds(l1_c=(l1, l1), l2_c=(l2, l2), alpha_deg=bounds.alpha_deg,
                                     speed_m_s=bounds.speed_m_s,
                                     altitude_m=bounds.altitude_m)
            parts.append(_evaluate(scenario, doe.latin_hypercube(local, 1, flow_points=2 * opt.surrogate_flow_points,
                                                                 seed=opt.seed + 1000 * k + j)))
        samples = xr.concat(parts, dim="sample", combine_attrs="override")
        samples.attrs = {**previous.samples.attrs, "search_identity": identity}
        model = KrigingSurrogate(samples, previous.theta, previous.options, previous.cv)
        if verbose:
            print(f"surrogate round {k}: {len(new)} infill shape(s), {samples.sizes['sample']} samples, "
                  "refitted with round 0's hyper-parameters")
    model.save(path)
    return path, model


def _shapes(model) -> list:
    return np.unique(np.column_stack([model.samples["l1_c"].values, model.samples["l2_c"].values]), axis=0).tolist()

"""The vectorised value at T_b (:func:`tailglide.mission.values_at`) is bit-identical to
``np.interp`` on each row's non-NaN samples, the one-row-at-a-time reference it replaces, on
random trajectories with trailing NaNs (landed, diverged), rows with no sample, with a single one,
with NaNs in the middle, and T_b before, on, between and after the samples."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tailglide.mission import values_at


def _reference(time_s, values, t):
    out = []
    for row in values:
        ok = ~np.isnan(row)
        out.append(np.nan if not ok.any() else float(np.interp(min(t, time_s[ok][-1]), time_s[ok], row[ok])))
    return np.array(out)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_time=st.integers(1, 40), n_rows=st.integers(1, 30),
       t_frac=st.floats(-0.2, 1.3), on_sample=st.booleans())
def test_values_at_equals_np_interp_row_by_row(seed, n_time, n_rows, t_frac, on_sample):
    rng = np.random.default_rng(seed)
    time_s = np.cumsum(rng.uniform(0.01, 0.3, n_time)) - 0.05
    values = rng.normal(0.0, 300.0, (n_rows, n_time))
    for i in range(n_rows):
        kind = rng.integers(5)
        if kind == 1:  # ended early: NaN from some sample on
            values[i, rng.integers(0, n_time + 1):] = np.nan
        elif kind == 2:  # a NaN in the middle (not a trajectory of the integrator, still answered)
            values[i, rng.integers(n_time)] = np.nan
        elif kind == 3:
            values[i, 1:] = np.nan
    t = float(time_s[rng.integers(n_time)]) if on_sample else float(time_s[0] + t_frac * (time_s[-1] - time_s[0]))
    np.testing.assert_array_equal(values_at(time_s, values, t), _reference(time_s, values, t))


def test_integrator_like_rows():
    """A flight at 60 m/s until it lands at 4.3 s, one flying on: values at T_b = 7.25 s."""
    t = np.arange(0.0, 10.01, 0.5)
    x = np.vstack([np.where(t <= 4.3, 60.0 * t, np.nan), 55.0 * t])
    got = values_at(t, x, 7.25)
    np.testing.assert_array_equal(got, _reference(t, x, 7.25))
    np.testing.assert_allclose(got, [60.0 * 4.0, 55.0 * 7.25], rtol=1e-15)

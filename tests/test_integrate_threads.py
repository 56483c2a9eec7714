"""Small batches run on the calling thread (:func:`tailglide.flight.integrate.integrate_batch`):
a batch smaller than Numba's thread pool uses the serial compiled kernel, which is the same code
as the parallel one (one function per block of samples, and a sample's arithmetic does not depend on
its block or lane), so results are bit-identical either way, with every deviation on, process noise
included."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from tailglide import Scenario
from tailglide.flight import integrate
from tailglide.flight.deviations import sample_deviations
from tailglide.flight.setup import prepare


@pytest.fixture(scope="module")
def campaign():
    scenario = Scenario().replace(solver={"t_end_s": 4.0})
    setup = prepare(scenario)
    dev = sample_deviations(scenario.deviations, 0, 5)
    assert all(s > 0 for s in dev.noise_sigma) and np.all(dev.factors[:, 3] != 0.0)  # every deviation on
    return setup, dev


def _fly(setup, dev, rows, kernel="block"):
    y0 = np.repeat(setup.initial_state[None], len(rows), axis=0)
    return integrate.integrate_batch(setup.model, y0, t_end_s=setup.scenario.t_end_s, dt_s=setup.dt_s,
                                     output_interval_s=0.05, factors=dev.factors[rows],
                                     noise_sigma_m_s_sqrt_s=dev.noise_sigma, noise_keys=dev.noise_keys[rows],
                                     kernel=kernel)


def test_one_flight_equals_its_row_in_a_parallel_batch(campaign):
    setup, dev = campaign
    batch = _fly(setup, dev, np.arange(5))
    for i in range(5):
        one = _fly(setup, dev, np.array([i]))
        np.testing.assert_array_equal(one.states[0], batch.states[i])
        np.testing.assert_array_equal(one.final_states[0], batch.final_states[i])
        assert one.stop_time_s[0] == batch.stop_time_s[i] and one.status[0] == batch.status[i]
        assert one.alpha_max_rad[0] == batch.alpha_max_rad[i]


@pytest.mark.parametrize("kernel", ["auto", "block", "reference"])
def test_batches_smaller_than_the_pool_never_wake_it(campaign, monkeypatch, kernel):
    setup, dev = campaign
    if numba.get_num_threads() < 2:
        pytest.skip("one Numba thread: every batch is smaller than nothing")

    def refuse(*args):
        raise AssertionError("the parallel kernel was called for a batch smaller than the thread pool")

    monkeypatch.setattr(integrate, "_integrate", refuse)
    monkeypatch.setattr(integrate.block, "integrate_blocks", refuse)
    _fly(setup, dev, np.arange(numba.get_num_threads() - 1), kernel)
    with pytest.raises(AssertionError, match="parallel kernel"):
        _fly(setup, dev, np.arange(numba.get_num_threads()), kernel)

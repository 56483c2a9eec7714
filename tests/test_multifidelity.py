"""Multi-fidelity co-Kriging (SMT MFK): an analytic two-fidelity pair, and the surrogate on the tail.

Analytic reference: the one-variable pair of Forrester, Sóbester & Keane ("Multi-fidelity
optimization via surrogate modelling", Proc. R. Soc. A 463, 3251-3269, 2007; and *Engineering
Design via Surrogate Modelling*, Wiley 2008, section 8.5):
f_H(x) = (6x - 2)^2 sin(12x - 4), f_L(x) = A f_H(x) + B (x - 0.5) + C with A = 0.5, B = 10,
C = -5 on [0, 1], the high-fidelity function sampled at x = 0, 0.4, 0.6, 1 and the low-fidelity
one at 11 evenly spaced points. With these four points a Kriging of f_H alone misses its minimum
(f_H(0.7572) = -6.0207) entirely; the co-Kriging follows f_H closely.
"""

from __future__ import annotations

import numpy as np
import pytest

from tailglide.errors import AeroDataError
from tailglide.surrogate.doe import DesignBounds, builtin_source, evaluate, latin_hypercube
from tailglide.surrogate.kriging import _train
from tailglide.surrogate.multifidelity import MultiFidelitySurrogate, fit_mfk, low_fidelity_samples

OPTIONS = dict(corr="squar_exp", poly="constant", rho_regr="constant", nugget=1e-10, n_start=3, seed=0)


def forrester_high(x):
    return (6.0 * x - 2.0) ** 2 * np.sin(12.0 * x - 4.0)


def forrester_low(x):
    return 0.5 * forrester_high(x) + 10.0 * (x - 0.5) - 5.0


X_HIGH = np.array([[0.0], [0.4], [0.6], [1.0]])
X_LOW = np.unique(np.vstack([np.linspace(0.0, 1.0, 11)[:, None], X_HIGH]), axis=0)  # nested
X_TEST = np.linspace(0.0, 1.0, 201)[:, None]


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("TAILGLIDE_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))


def test_forrester_mfk_beats_high_fidelity_kriging():
    mfk = fit_mfk(X_LOW, forrester_low(X_LOW), X_HIGH, forrester_high(X_HIGH), OPTIONS)
    krg = _train(X_HIGH, forrester_high(X_HIGH).ravel(), dict(method="KRG", **OPTIONS), None)
    truth = forrester_high(X_TEST).ravel()
    rmse = {name: float(np.sqrt(np.mean((m.predict_values(X_TEST).ravel() - truth) ** 2))) for name, m in
            (("mfk", mfk), ("krg", krg))}
    span = float(np.ptp(truth))  # 22.0
    assert rmse["mfk"] < 0.01 * span  # measured 0.06 (0.3 % of the range)
    assert rmse["krg"] > 0.1 * span  # measured 5.6: four points cannot see the minimum
    # the minimum of f_H (x = 0.7572, f = -6.0207: Forrester et al. 2007) is found by the co-Kriging
    pred = mfk.predict_values(X_TEST).ravel()
    assert X_TEST[np.argmin(pred), 0] == pytest.approx(0.7572, abs=0.01)
    assert pred.min() == pytest.approx(-6.0207, abs=0.1)


def test_forrester_mfk_reproduces_the_high_fidelity_points():
    mfk = fit_mfk(X_LOW, forrester_low(X_LOW), X_HIGH, forrester_high(X_HIGH), OPTIONS)
    np.testing.assert_allclose(mfk.predict_values(X_HIGH).ravel(), forrester_high(X_HIGH).ravel(), atol=1e-3)
    # refitted with the hyper-parameters fixed (what load does): the same model
    again = fit_mfk(X_LOW, forrester_low(X_LOW), X_HIGH, forrester_high(X_HIGH), OPTIONS, mfk.optimal_theta)
    np.testing.assert_allclose(again.predict_values(X_TEST), mfk.predict_values(X_TEST), rtol=0, atol=1e-9)


BOUNDS = DesignBounds(l1_c=(0.4, 1.2), l2_c=(-0.8, 0.6), alpha_deg=(-2.0, 10.0), speed_m_s=(40.0, 60.0),
                      altitude_m=(500.0, 500.0))


@pytest.fixture(scope="module")
def tail_model():
    """Low fidelity: the built-in 2-D model; high fidelity: the built-in 3-D model (its finite-span
    physics on the same sections: a genuinely different, correlated response) at few points."""
    high = evaluate(latin_hypercube(BOUNDS, 6, flow_points=4, seed=3), builtin_source("3d"))
    low = low_fidelity_samples(high, n_shapes=10, flow_points=6, seed=0)
    return MultiFidelitySurrogate.fit(low, high, n_start=2)


def test_low_fidelity_set_is_nested(tail_model):
    low, high = tail_model.low, tail_model.high
    assert low.sizes["sample"] == 10 * 6 + high.sizes["sample"]
    tail = {k: low[k].values[-high.sizes["sample"]:] for k in ("l1_c", "l2_c", "alpha_deg", "speed_m_s")}
    for k, v in tail.items():
        np.testing.assert_array_equal(v, high[k].values)


def test_tail_mfk_reproduces_training_points_and_reports_errors(tail_model):
    h = tail_model.high
    pred = tail_model.predict(h["l1_c"].values, h["l2_c"].values, h["alpha_deg"].values, h["speed_m_s"].values,
                              h["altitude_m"].values)
    for k in ("CL", "CD", "Cm"):
        assert np.max(np.abs(pred[k] - h[k].values)) < 0.01 * float(np.ptp(h[k].values)), k
    rows = tail_model.errors.rows
    assert set(rows) == {"built-in 2-D model alone", "Kriging on the CFD samples", "multi-fidelity (MFK)"}
    # the 2-D model is far off the 3-D one (span factor 0.36 at aspect ratio 1); MFK corrects it, and
    # with 24 high-fidelity points beats Kriging on them alone in lift
    assert rows["multi-fidelity (MFK)"]["CL"][0] < 0.2 * rows["built-in 2-D model alone"]["CL"][0]
    assert rows["multi-fidelity (MFK)"]["CL"][0] < rows["Kriging on the CFD samples"]["CL"][0]
    assert "| multi-fidelity (MFK) | CL |" in str(tail_model.errors)


def test_tail_mfk_save_load_and_table(tail_model, tmp_path):
    path = tmp_path / "mfk.nc"
    tail_model.save(path)
    again = MultiFidelitySurrogate.load(path)
    args = (np.array([0.5, 1.0]), np.array([-0.3, 0.2]), np.array([1.0, 7.0]), np.array([45.0, 58.0]), 500.0)
    a, b = tail_model.predict(*args), again.predict(*args)
    for k in a:
        np.testing.assert_allclose(b[k], a[k], rtol=0, atol=1e-9)
    assert str(again.errors) == str(tail_model.errors)
    table = again.table(1.0, 0.0)
    assert table.cl.shape == (5, 25)
    with pytest.raises(AeroDataError, match="alpha_deg = 14.0 is outside"):
        again.predict(1.0, 0.0, 14.0, 50.0, 500.0)


def test_error_table_without_nested_low_set_has_no_builtin_row(tail_model, recwarn):
    """A low-fidelity set that lacks the CFD points (a user's own, not nested): the built-in row,
    which needs the low-fidelity value at every CFD point, is left out, not filled with NaN (and no
    'Mean of empty slice' warning)."""
    n = tail_model.high.sizes["sample"]
    low = tail_model.low.isel(sample=slice(0, -n))
    model = MultiFidelitySurrogate.fit(low, tail_model.high, n_start=1)
    assert set(model.errors.rows) == {"Kriging on the CFD samples", "multi-fidelity (MFK)"}
    assert all(np.isfinite(v).all() for per in model.errors.rows.values() for v in per.values())
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]

"""The finite-span correction of 2-D element data (tailglide.aero.span).

Reference: the built-in model itself. Its ``span_model = "3d"`` is its 2-D section data with the
span factor, induced drag and plate friction applied (tailglide.aero.builtin); fed the built-in
model's own 2-D element data, ``finite_span`` must give back the built-in 3-D table, up to the
linear interpolation of the 0.5 deg table (measured: 6e-4 in CL, 1.3e-4 in CD).
"""

from __future__ import annotations

import numpy as np
import pytest

from tailglide.aero.builtin import builtin_aero
from tailglide.aero.span import finite_span
from tailglide.geometry import DuctedTail


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("TAILGLIDE_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))


@pytest.mark.parametrize("l1_c, l2_c", [(1.0, 0.0), (0.389, -0.848)])
def test_builtin_2d_elements_give_the_builtin_3d_table(l1_c, l2_c):
    tail = DuctedTail(gap_m=l1_c * 0.2, stagger_m=l2_c * 0.2)
    two, three = builtin_aero(tail, span_model="2d"), builtin_aero(tail, span_model="3d")
    j = 8
    re = 10 ** two.table.log10_reynolds[j]
    a = two.table.alpha_rad
    elements = {n: (a, two.element_cl[j, :, i], two.element_cd[j, :, i], np.zeros_like(a))
                for i, n in enumerate(("upper", "lower"))}
    alpha = np.radians(np.arange(-4.0, 12.1, 1.0))
    r = finite_span(tail, alpha, elements, re)
    cl3, cd3, _ = three.table.coefficients(alpha, np.full(alpha.size, re))
    np.testing.assert_allclose(r["CL"], cl3, atol=1.5e-3)
    np.testing.assert_allclose(r["CD"], cd3, atol=3e-4)
    np.testing.assert_allclose(r["kappa"], three.span_factor)
    # the equivalent 2-D angles change about kappa times as fast as alpha (the panel lift is nearly
    # linear in alpha; measured 0.35-0.37 against kappa 0.362 for the baseline)
    slope = np.diff(r["alpha2d_rad"], axis=0) / np.diff(alpha)[:, None]
    np.testing.assert_allclose(slope, np.broadcast_to(three.span_factor, slope.shape), rtol=0.15)


def test_angles_outside_the_data_are_refused():
    tail = DuctedTail()
    a = np.radians([4.0, 6.0])
    elements = {n: (a, np.array([0.3, 0.5]), np.array([0.01, 0.012]), np.zeros(2)) for n in ("upper", "lower")}
    with pytest.raises(ValueError, match=r"elements\['upper'\]: angles 4..6 deg; allowed: covering"):
        finite_span(tail, np.radians([8.0]), elements, 8e5)

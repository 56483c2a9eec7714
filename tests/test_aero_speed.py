"""The fast build of the built-in tables gives today's numbers.

Reference: ``tests/data/builtin_tables_reference.npz``, the tables of six shapes built by the code
before the speed-up (per-call influence matrices in NumPy, the isolated section solved per shape,
threadpoolctl rescanned per build): the baseline (L1, L2) = (1, 0) c, the paper's optimum
(0.389, -0.848) c, a narrow gap (0.3 c), both span models, both transitions, NACA 0012 and 0015.
Every array must equal the reference to 1e-12 relative (of the array's largest magnitude).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tailglide.aero.builtin import builtin_aero
from tailglide.geometry import DuctedTail

REFERENCE = Path(__file__).parent / "data" / "builtin_tables_reference.npz"
CASES = [  # (airfoil, L1 / c, L2 / c, span model, transition), the order of the reference file
    ("0012", 1.0, 0.0, "3d", "free"),
    ("0012", 0.389, -0.848, "3d", "free"),
    ("0012", 0.3, 0.2, "3d", "turbulent"),
    ("0012", 0.7, 0.6, "2d", "free"),
    ("0015", 1.2, -1.0, "2d", "turbulent"),
    ("0012", 0.55, -0.3, "3d", "turbulent"),
]
RTOL = 1e-12


@pytest.mark.parametrize("k", range(len(CASES)))
def test_builtin_tables_equal_the_reference(k):
    airfoil, l1, l2, span_model, transition = CASES[k]
    c = 0.2
    tail = DuctedTail(airfoil=airfoil, chord_m=c, span_m=0.2, gap_m=l1 * c, stagger_m=l2 * c)
    aero = builtin_aero(tail, span_model=span_model, transition=transition, use_cache=False)
    got = {"cl": aero.table.cl, "cd": aero.table.cd, "cm": aero.table.cm, "kappa": aero.span_factor,
           "el_cl": aero.element_cl, "el_cd": aero.element_cd, "el_alpha": aero.element_alpha_eff_rad}
    with np.load(REFERENCE) as ref:
        for name, value in got.items():
            expected = ref[f"{k}_{name}"]
            assert value.shape == expected.shape, name
            scale = np.max(np.abs(expected))
            err = np.max(np.abs(value - expected)) / scale
            assert err <= RTOL, f"{name}: largest difference {err:.3g} of the largest value"

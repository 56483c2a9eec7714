"""The fast build of the built-in tables gives today's numbers.

Reference: ``tests/data/builtin_tables_reference.npz``, the tables of six shapes built by the code
before the speed-up (commit c2bccd9: influence matrices in NumPy, the full lattice solve, the
isolated section solved twice per shape, one section look-up per Reynolds number): the baseline
(L1, L2) = (1, 0) c, the paper's optimum (0.389, -0.848) c, a narrow gap (0.3 c), both span
models, both transitions, NACA 0012 and 0015. Every array must equal the
reference to 1e-12 relative (of the array's largest magnitude).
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


def test_compiled_influence_matrices_equal_the_numpy_ones():
    """The kernels of aero/influence.py against the NumPy expressions they replace (kept in
    vlm._horseshoe_blocks and panel._normal_influence): the lattice's bit for bit (no transcendental
    functions), the panel method's within rounding of log and arctan2."""
    from tailglide.aero import influence, panel, vlm

    tail = DuctedTail(gap_m=0.08, stagger_m=-0.1)
    contours = tail.element_coordinates_m(80)
    starts = np.concatenate([c[:-1] for c in contours])
    ends = np.concatenate([c[1:] for c in contours])
    for ref, got in zip(panel._normal_influence(starts, ends), influence.panel_normal_influence(starts, ends)):
        assert np.max(np.abs(got - ref)) <= 1e-14 * np.max(np.abs(ref))
    a, b, cp, nrm, _, mid = vlm._lattice(0.2, 0.2, [(-0.1, 0.04), (0.0, -0.04)], True, 8, 16, 8)
    core = vlm.CORE_FRACTION * 0.2
    aic = np.empty((a.shape[0], a.shape[0]))
    vel = np.empty((3, a.shape[0]))
    gamma = np.random.default_rng(0).normal(size=a.shape[0])
    for rows, u, v, w in vlm._horseshoe_blocks(cp, a, b, core):
        aic[rows] = u * nrm[rows, 0:1] + v * nrm[rows, 1:2] + w * nrm[rows, 2:3]
    for rows, u, v, w in vlm._horseshoe_blocks(mid, a, b, core):
        vel[:, rows] = u @ gamma, v @ gamma, w @ gamma
    assert np.array_equal(influence.horseshoe_normal_matrix(cp, nrm, a, b, core), aic)
    np.testing.assert_allclose(influence.horseshoe_velocity(mid, a, b, core, gamma), vel, rtol=0,
                               atol=1e-12 * np.max(np.abs(vel)))


@pytest.mark.parametrize("side_plates", [True, False])
def test_symmetric_lattice_solve_equals_the_full_one(monkeypatch, side_plates):
    """Half the unknowns by the y-symmetry of the box against the full solve (taken when the mirror
    map is withheld): every output within 1e-13."""
    from tailglide.aero import vlm

    args = (0.2, 0.2, 0.07, -0.15)
    half = vlm.box_wing(*args, side_plates=side_plates)
    monkeypatch.setattr(vlm, "_mirror_half", lambda *a: None)
    full = vlm.box_wing(*args, side_plates=side_plates)
    for name in ("lift_slope_3d_per_rad", "span_factor", "induced_drag_factor", "induced_drag_factor_near_field",
                 "section_lift_slope_per_rad", "plate_section_side_force_slope_per_rad"):
        ref = np.asarray(getattr(full, name))
        scale = np.max(np.abs(ref)) if ref.size else 0.0
        assert np.max(np.abs(np.asarray(getattr(half, name)) - ref), initial=0.0) <= 1e-13 * scale, name


def test_single_threaded_blas_limits_blas_every_time():
    """The thread libraries are scanned once and again after new imports: a BLAS loaded after the
    first use (SciPy's own, with scipy.linalg) is limited too; each use restores the counts."""
    from threadpoolctl import threadpool_info

    from tailglide.aero.threads import _controller, single_threaded_blas

    assert _controller() is _controller()  # no imports in between: no rescan
    import scipy.linalg  # noqa: F401

    before = [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"]
    for _ in range(2):
        with single_threaded_blas():
            assert all(p["num_threads"] == 1 for p in threadpool_info() if p["user_api"] == "blas")
        assert [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"] == before

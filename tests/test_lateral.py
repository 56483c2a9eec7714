"""Lateral-directional derivatives from the vortex lattice (tailglide.aero.lateral) against closed
forms and symmetry: a flat wing's lift slope and roll damping (Prandtl's lifting line, solved here
by Glauert's Fourier method, an independent code), a fin's side force against its lift slope and
Helmbold's low-aspect-ratio formula, and the mirror symmetries of the duct."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tailglide.aero.lateral import DERIVATIVES, duct_lateral_derivatives, stability_derivatives
from tailglide.aero.lattice import box_lattice, flat_wing_lattice
from tailglide.aero.vlm import box_wing, planar_wing
from tailglide.geometry import DuctedTail


def _wing(aspect: float, *, vertical: bool = False, n_chord: int = 4, n_span: int = 64) -> dict:
    lattice = flat_wing_lattice(1.0, aspect, n_chord=n_chord, n_span=n_span, vertical=vertical)
    return stability_derivatives(lattice, np.zeros(3), 0.0, area_m2=aspect, span_m=aspect, chord_m=1.0)


def glauert_lifting_line(aspect: float, twist, a0: float = 2 * math.pi, n: int = 60) -> np.ndarray:
    """Fourier coefficients A_n of Prandtl's lifting line for a rectangular wing (Glauert; Anderson,
    Fundamentals of Aerodynamics, sec. 5.3): sum A_n sin(n t) (4 b / (a0 c) + n / sin t) = alpha(t),
    y = -(b/2) cos t, collocated at n interior stations."""
    t = math.pi * np.arange(1, n + 1) / (n + 1)
    k = np.arange(1, n + 1)
    m = np.sin(np.outer(t, k)) * (4.0 * aspect / a0 + k[None, :] / np.sin(t)[:, None])
    return np.linalg.solve(m, twist(t))


def test_lift_slope_through_the_onset_path_equals_the_linear_solution():
    """Second code path: the general-onset solve (Kutta-Joukowski with the full local velocity)
    gives the lift slope of planar_wing and box_wing's linear solution to 1e-6."""
    d = _wing(6.0, n_chord=8, n_span=16)
    assert d["CL_alpha"] == pytest.approx(planar_wing(1.0, 6.0, 8, 16)[0], rel=1e-6)
    box = box_lattice(0.2, 0.2, 0.2, 0.0)
    dd = stability_derivatives(box, np.zeros(3), 0.0, area_m2=0.04, span_m=0.2, chord_m=0.2)
    assert dd["CL_alpha"] == pytest.approx(box_wing(0.2, 0.2, 0.2, 0.0).lift_slope_total_per_rad, rel=1e-6)


@pytest.mark.parametrize("aspect, tol", [(20.0, 0.06), (50.0, 0.03), (100.0, 0.02)])
def test_roll_damping_of_a_flat_wing_against_the_lifting_line(aspect, tol):
    """Reference: lifting line in roll, alpha(y) = p y / V = -(p b / 2V) cos t, whose rolling moment
    is C_l = (pi A / 4) A_2 (Anderson sec. 5.3; the antisymmetric load). The lattice approaches it
    as the aspect ratio grows (the lifting line overestimates each half-wing's lift at low aspect
    ratio): within 6 % at A = 20, 3 % at 50, 2 % at 100; and below the strip-theory bound a0 / 6."""
    clp_llt = math.pi * aspect / 4.0 * glauert_lifting_line(aspect, lambda t: -np.cos(t))[1]
    d = _wing(aspect)
    assert d["Cl_p"] == pytest.approx(clp_llt, rel=tol)
    assert -2 * math.pi / 6 < d["Cl_p"] < 0.0
    # the same lattice's lift slope against the lifting line's pi A A_1 (tighter: symmetric load)
    cla_llt = math.pi * aspect * glauert_lifting_line(aspect, lambda t: np.ones_like(t))[0]
    assert d["CL_alpha"] == pytest.approx(cla_llt, rel=tol / 2)


@pytest.mark.parametrize("aspect", [0.5, 1.0])
def test_fin_side_force_against_its_lift_slope(aspect):
    """A vertical plate in sideslip is a wing at angle beta: C_Y_beta = -CL_alpha of the same
    planform (to 1e-6, the horizontal wing's lattice), and within 3 % of Helmbold's low-aspect-ratio
    slope 2 pi A / (2 + sqrt(A^2 + 4)) (Helmbold 1942; Anderson sec. 5.3.2) for A <= 1 (at A = 2 the
    formula is 5 % above the lattice; it is a low-aspect-ratio interpolation)."""
    fin = _wing(aspect, vertical=True, n_chord=8, n_span=16)
    assert fin["CY_beta"] == pytest.approx(-planar_wing(1.0, aspect, 8, 16)[0], rel=1e-6)
    helmbold = 2 * math.pi * aspect / (2 + math.sqrt(aspect**2 + 4))
    assert -fin["CY_beta"] == pytest.approx(helmbold, rel=0.03)
    assert abs(fin["Cl_beta"]) < 1e-12 and abs(fin["CY_p"]) < 1e-12  # fin centred on the x axis


MIRRORED = {"CY_beta": 1, "Cl_beta": -1, "Cn_beta": 1, "CY_p": -1, "Cl_p": 1, "Cn_p": -1,
            "CY_r": 1, "Cl_r": -1, "Cn_r": 1}


@pytest.mark.parametrize("stagger_c, alpha_deg", [(0.5, 5.0), (-0.848, 3.0), (0.0, 6.0)])
def test_mirror_symmetry_of_the_duct(stagger_c, alpha_deg):
    """Symmetry: mirroring the duct in its mid-plane (z -> -z) turns stagger L2 into -L2 and alpha
    into -alpha; rolling moment, p and hence C_l_beta, C_Y_p, C_n_p, C_l_r change sign, the others
    stay (to 1e-9 relative)."""
    a = duct_lateral_derivatives(DuctedTail(stagger_m=0.2 * stagger_c), (-0.03, 0.0), math.radians(alpha_deg))
    b = duct_lateral_derivatives(DuctedTail(stagger_m=-0.2 * stagger_c), (-0.03, 0.0), math.radians(-alpha_deg))
    assert set(MIRRORED) == set(DERIVATIVES)
    for name, sign in MIRRORED.items():
        assert a[name] == pytest.approx(sign * b[name], rel=1e-9, abs=1e-12), name


def test_symmetric_duct_at_zero_lift_has_no_lateral_cross_terms():
    """Symmetry of the unstaggered duct at alpha = 0 (its own mirror image): C_l_beta, C_Y_p, C_n_p
    and C_l_r vanish; the side plates make it directionally stable (C_n_beta > 0), roll and yaw
    damped (C_l_p, C_n_r < 0), with a side force C_Y_beta below the two isolated plates' -2 x 1.46
    (the wings end-plate the plates)."""
    d = duct_lateral_derivatives(DuctedTail(), (-0.03, 0.0), 0.0)
    for name in ("Cl_beta", "CY_p", "Cn_p", "Cl_r"):
        assert abs(d[name]) < 1e-10, name
    assert d["Cn_beta"] > 0 and d["Cl_p"] < 0 and d["Cn_r"] < 0
    plate = -_wing(1.0, vertical=True, n_chord=8, n_span=16)["CY_beta"]
    assert d["CY_beta"] < -2.0 * plate


def test_directional_stability_grows_as_the_cg_moves_forward():
    """Closed form of the arm: about a cg moved forward by dx, C_n_beta grows by -C_Y_beta dx / b
    (the side force is the same; to 1e-9)."""
    tail = DuctedTail()
    a = duct_lateral_derivatives(tail, (-0.03, 0.0), 0.05)
    b = duct_lateral_derivatives(tail, (-0.05, 0.0), 0.05)
    assert b["CY_beta"] == pytest.approx(a["CY_beta"], rel=1e-9)
    assert b["Cn_beta"] - a["Cn_beta"] == pytest.approx(-a["CY_beta"] * 0.02 / tail.span_m, rel=1e-6)


def test_duct_derivatives_converge_with_the_lattice():
    """Discretisation: the README's lattice (16, 32, 16) against one 1.5 times finer: the main
    derivatives of the baseline agree to 0.3 %."""
    a = duct_lateral_derivatives(DuctedTail(), (-0.03, 0.0), 0.0)
    b = duct_lateral_derivatives(DuctedTail(), (-0.03, 0.0), 0.0, lattice=(24, 48, 24))
    for name in ("CY_beta", "Cn_beta", "Cl_p", "Cn_r", "CY_r"):
        assert a[name] == pytest.approx(b[name], rel=3e-3), name

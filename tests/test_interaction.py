"""The viscous-inviscid interaction (tailglide.aero.ibl, interaction, interaction_newton).

References, each independent of the code under test:

* potential theory: a circle with transpiration sigma_1 cos(theta) has the outer tangential speed
  sigma_1 sin(theta) added (the exterior doublet field of that normal velocity);
* the flat-plate turbulent boundary layer: Coles-Fernholz skin friction
  ``cf = 2 [ln(Re_theta) / 0.384 + 4.127]^-2`` (Nagib, Chauhan & Monkewitz, *Phil. Trans. R. Soc.
  A* 365, 2007), shape factor about 1.45 at Re_theta = 1000 (the DNS of Schlatter & Orlu, *J. Fluid
  Mech.* 659, 2010) falling to about 1.34 at 1e4 (Monkewitz, Chauhan & Nagib, *Phys. Fluids* 19,
  2007);
* XFOIL 6.99 on NACA 0012 at Re 8e5 tripped at 1 % chord (tests/data/xfoil_naca0012_re8e5.csv,
  case ``forced``) and the project's own 2-D RANS of the isolated section (the shipped RANS polar,
  k-omega SST, fully turbulent);
* the project's 2-D RANS of the close pair L1 = 0.302 c, L2 = -0.339 c at 0 deg
  (docs/data/cfd_16shapes_cases.csv), where the isolated section has no viscous lift loss.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from tailglide.aero import ibl
from tailglide.aero import interaction_newton as newton
from tailglide.aero.interaction import Flow, Sections
from tailglide.aero.sections_rans import section_data_polar
from tailglide.geometry import DuctedTail
from tailglide.geometry.naca import Naca4

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).resolve().parents[1]
RE = 789739.9446515657  # the campaign's and the RANS sections' (60 m/s at 500 m, c = 0.2 m)


def _circle(n):
    th = np.linspace(0.0, 2.0 * np.pi, n + 1)
    c = 0.5 * np.column_stack([np.cos(th), np.sin(th)])
    c[-1] = c[0]
    return th, c


@pytest.mark.parametrize("n", [120, 240])
def test_transpiration_on_a_circle_adds_the_doublet_speed(n):
    th, c = _circle(n)
    sections = Sections([c], [1.0], [[0.0, 0.0]])
    flow = Flow(sections, 0.0, 1e6)
    assert np.max(np.abs(sections.gamma_inviscid(0.0) - (-2.0 * np.sin(th)))) < 3e-5  # the panel method itself
    sigma = np.zeros(flow.n_src)
    sigma[:n] = 0.01 * np.cos(0.5 * (th[:-1] + th[1:]))
    added = flow.gamma_sigma[sections.gamma_slices[0]] @ sigma
    # constant sources against linear vortices: first order, 1.4 / n relative (1.1 % at 120 panels)
    assert np.max(np.abs(added - 0.01 * np.sin(th))) / 0.01 < 1.4 / n


def _flat_plate(x_end=3.0, n=400, re=1e7):
    """March the turbulent interval equations along ue = 1 (tripped at x = 0.002 from a laminar
    Blasius momentum thickness), solving each station with a plain Newton of this test."""
    x = np.geomspace(0.002, x_end, n)
    th0 = 0.664 * math.sqrt(x[0] / re)
    u = np.array([th0, 1.4 * th0, float(ibl.transition_shear(th0, 2.59 * th0, 1.0, re)), 1.0])
    out = [u]
    flags = (np.array([False]), np.array([True]), np.array([False]))
    for x1, x2 in zip(x[:-1], x[1:]):
        v = out[-1].copy()
        for _ in range(50):
            r = ibl.interval(out[-1][:, None], v[:, None], np.array([x1]), np.array([x2]), re, *flags)[:, 0]
            J = np.empty((3, 3))
            for k in range(3):
                w = v.copy()
                w[k] *= 1.0 + 1e-7
                J[:, k] = (ibl.interval(out[-1][:, None], w[:, None], np.array([x1]), np.array([x2]), re, *flags)[:, 0]
                           - r) / (1e-7 * v[k])
            dv = np.linalg.solve(J, -r)
            v[:3] += dv
            if np.max(np.abs(dv[:2] / v[:2])) < 1e-12:
                break
        out.append(v)
    return x, np.array(out).T


def test_flat_plate_turbulent_layer_against_coles_fernholz():
    x, U = _flat_plate()
    rt = U[0] * 1e7
    q = ibl.station(U[0], U[1], U[2], U[3], 1e7, np.ones(x.size, bool), np.zeros(x.size, bool))
    band = (rt > 1e3) & (rt < 1e4)
    assert band.sum() > 50
    coles = 2.0 / (np.log(rt[band]) / 0.384 + 4.127) ** 2
    assert np.max(np.abs(q["cf"][band] / coles - 1.0)) < 0.06
    h = U[1] / U[0]
    assert np.interp(1e3, rt, h) == pytest.approx(1.450, abs=0.002)  # the DNS: 1.45
    assert np.interp(1e4, rt, h) == pytest.approx(1.345, abs=0.002)  # Monkewitz et al.: 1.34
    # momentum integral on a flat plate: d(theta)/dx = cf / 2 (trapezoidal, to the march's own accuracy)
    growth = np.diff(U[0]) / np.diff(x)
    assert np.allclose(growth[band[1:]], 0.25 * (q["cf"][1:] + q["cf"][:-1])[band[1:]], rtol=0.03)


@pytest.fixture(scope="module")
def naca0012_polar():
    sections = Sections([Naca4.from_code("0012").coordinates(60)], [1.0], [[0.25, 0.0]])
    out = {}
    for a in (4.0, 8.0, 10.0):
        sol = newton.solve(Flow(sections, math.radians(a), RE))
        assert sol.converged
        out[a] = tuple(float(v[0]) for v in newton.forces(sol, near_field=False))
    return out


def _xfoil_forced():
    with open(DATA / "xfoil_naca0012_re8e5.csv") as fh:
        rows = [r for r in csv.DictReader(line for line in fh if not line.startswith("#")) if r["case"] == "forced"]
    return {float(r["alpha_deg"]): (float(r["cl"]), float(r["cd"]), float(r["cm"])) for r in rows}


def test_isolated_naca0012_against_the_rans_and_xfoil(naca0012_polar):
    """Measured (README): cl +1.8 / +2.3 / +3.2 % on the RANS at 4 / 8 / 10 deg, cd within 4 %, cm
    within 0.0003 of it; against tripped XFOIL cl +3.7 / +4.9 / +6.3 %, cd -3 ... -4 %, cm
    0.003-0.013 lower (XFOIL's viscous nose-up moment is about twice the RANS's, README "What
    limits Cm now")."""
    rans = section_data_polar("0012", "turbulent", "rans")
    xfoil = _xfoil_forced()
    for a, (cl, cd, cm), cl_excess in zip((4.0, 8.0, 10.0), naca0012_polar.values(), (0.018, 0.023, 0.032)):
        r_cl, r_cd, r_cm = (float(np.ravel(v)[0]) for v in rans.coefficients(math.radians(a), RE))
        assert cl / r_cl - 1.0 == pytest.approx(cl_excess, abs=0.0015)
        assert abs(cd / r_cd - 1.0) < 0.04
        assert abs(cm - r_cm) < 0.0004
        x_cl, x_cd, x_cm = xfoil[a]
        assert 0.035 < cl / x_cl - 1.0 < 0.065
        assert -0.04 < cd / x_cd - 1.0 < -0.02
        assert -0.014 < cm - x_cm < -0.003


def test_jacobian_against_finite_differences_of_the_residual():
    sections = Sections([Naca4.from_code("0012").coordinates(30)], [1.0], [[0.25, 0.0]])
    flow = Flow(sections, math.radians(3.0), 1e6)
    U, trips = newton.march(flow)
    st = newton.Structure(flow, trips)
    maps = newton._maps(flow)
    J = newton.jacobian(flow, st, U, maps)
    rng = np.random.default_rng(3)
    dU = rng.uniform(-1.0, 1.0, U.shape) * np.abs(U) * 1e-6
    dU[2, ~st.turbulent] = 0.0
    r0 = newton.residual(flow, st, U, maps)
    stag = list(flow.stag)
    flow.move_stagnation(U + dU)  # the residual at U + dU, its stagnation point moved with it
    r1 = newton.residual(flow, st, U + dU, maps)
    flow.stag = stag
    flow.set_sides()
    lin = J @ dU.T.ravel()
    assert np.linalg.norm(r1 - r0 - lin) < 0.02 * np.linalg.norm(lin)


def test_close_pair_at_zero_incidence_weakens_the_interference_like_the_rans():
    """RANS -0.2496 / +0.1187 (upper / lower), inviscid -0.375 / +0.265: the interaction gives
    -0.2547 / +0.1206 (README), within 2 % of the RANS, where section data change nothing."""
    tail = DuctedTail(chord_m=0.2, gap_m=0.302 * 0.2, stagger_m=-0.339 * 0.2)
    contours = [c / 0.2 for c in tail.element_coordinates_m(60)]
    sections = Sections(contours, [1.0, 1.0], tail.quarter_chord_points_m() / 0.2)
    sol = newton.solve(Flow(sections, 0.0, RE))
    assert sol.converged
    cl, cd, _ = newton.forces(sol)
    inviscid = newton.inviscid_forces(sections, 0.0)[0]
    assert np.allclose(inviscid, [-0.375, 0.265], atol=0.002)
    assert np.allclose(cl, [-0.2547, 0.1206], atol=5e-4)
    assert np.allclose(cl, [-0.2496, 0.1187], rtol=0.021)
    # the pair's couple: the upper element is pulled forward, the lower pushed back (RANS -0.0112 / +0.0379)
    assert np.allclose(cd, [-0.0111, 0.0378], atol=1e-4)

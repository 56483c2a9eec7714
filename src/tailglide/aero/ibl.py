"""Integral boundary layer: closure relations and discrete equations (incompressible).

The two-equation integral method of Drela & Giles (*AIAA J.* 25(10), 1987) with Green's
lag-entrainment shear equation (Green, Weeks & Brooman, ARC R&M 3791, 1973), in the form XFOIL
uses (Drela, *XFOIL*, 1989) and as written out by Fidkowski (*AIAA J.* 60(5), 2022, "mfoil"):

* state per station: momentum thickness ``th``, displacement thickness ``ds``, root shear-stress
  coefficient ``sa = sqrt(C_tau)`` (turbulent; 0 on laminar stations) and edge speed ``ue``;
  lengths in chords, speeds on the freestream, the Reynolds number on the chord;
* closures: kinetic-energy shape factor ``H*``, skin friction ``cf`` (Swafford's turbulent fit),
  dissipation ``2 cD / H*`` (wall, outer layer and laminar stress; doubled in a wake), equilibrium
  shear ``sqrt(C_tau,eq)`` from the G-beta locus (A = 6.7, B = 0.75, C = 18);
* equations on an interval between two stations (log-x form, logarithmic differences, the
  upwinding of Drela's factor): momentum integral, kinetic-energy shape-parameter equation and,
  turbulent, the lag equation; a laminar interval carries ``sa = 0`` instead, and one that ends at
  a forced transition ``sa = sqrt(1.8 exp(-3.3 / (Hk - 1))) sqrt(C_tau,eq)`` (XFOIL's value at
  transition);
* the first station of a surface is the laminar stagnation (similarity) station, ``ue = K x``.

Compressibility terms (Mach number, H**) are left out: the decoy flies at M < 0.25. Everything
is vectorised over stations; derivatives are taken by the solver.
"""

from __future__ import annotations

import numpy as np

#: G-beta locus constants A, B, C and the lag constant (Green's K_C = 5.6), the wake's
#: dissipation-length ratio and the factor of the equilibrium-pressure-gradient term.
GA, GB, GC = 6.7, 0.75, 18.0
SLAG_K, DLR, CUQ = 5.6, 0.9, 1.0
#: Shear stress at transition: C_tau = CTAU_C exp(-CTAU_E / (Hk - 1)) C_tau,eq.
CTAU_C, CTAU_E = 1.8, 3.3


def _hk_floor(hk, wake):
    return np.maximum(hk, np.where(wake, 1.00005, 1.05))


def _hs_turbulent(hk, rt, wake):
    hk = _hk_floor(hk, wake)
    ho = np.where(rt > 400.0, 3.0 + 400.0 / np.maximum(rt, 1e-9), 4.0)
    reb = np.maximum(rt, 200.0)
    hsmin, dhsinf = 1.5, 0.015
    hr = (ho - hk) / (ho - 1.0)
    attached = hsmin + 4.0 / reb + (2.0 - hsmin - 4.0 / reb) * hr ** 2 * 1.5 / (hk + 0.5)
    lrb = np.log(reb)
    aa = hk - ho + 4.0 / lrb
    separated = hsmin + 4.0 / reb + (hk - ho) ** 2 * (0.007 * lrb / aa ** 2 + dhsinf / hk)
    return np.where(hk < ho, attached, separated)


def _hs_laminar(hk):
    hk = np.maximum(hk, 1.05)
    a = hk - 4.35
    low = (0.0111 * a ** 2 - 0.0278 * a ** 3) / (hk + 1.0) + 1.528 - 0.0002 * (a * hk) ** 2
    return np.where(hk < 4.35, low, 0.015 * a ** 2 / hk + 1.528)


def _cf_turbulent(hk, rt):
    aa = -1.33 * hk
    aa = np.where(aa < -17.0, -20.0 + 3.0 * np.exp((aa + 17.0) / 3.0), aa)
    bb = np.maximum(np.log(rt), 3.0) / np.log(10.0)
    return 0.3 * np.exp(aa) * bb ** (-1.74 - 0.31 * hk) + 1.1e-4 * (np.tanh(4.0 - hk / 0.875) - 1.0)


def _cf_laminar(hk, rt):
    num = np.where(hk < 5.5, 0.0727 * (5.5 - hk) ** 3 / (hk + 1.0) - 0.07,
                   0.015 * (1.0 - 1.0 / (hk - 4.5)) ** 2 - 0.07)
    return num / rt


def _cdi_laminar(hk, rt):
    hk1 = hk - 4.0
    num = np.where(hk < 4.0, 0.00205 * np.abs(4.0 - hk) ** 5.5 + 0.207,
                   -0.0016 * hk1 ** 2 / (1.0 + 0.02 * hk1 ** 2) + 0.207)
    return num / rt


def station(th, ds, sa, ue, reynolds, turbulent, wake) -> dict:
    """Closure quantities at stations (arrays broadcast together): ``h``, ``hk``, ``rt``
    (Re_theta), ``hs`` (H*), ``us`` (normalised slip velocity), ``cf``, ``cdi`` (2 cD / H*),
    ``cteq`` (sqrt(C_tau,eq)) and ``de`` (layer thickness)."""
    th = np.maximum(th, 1e-12)
    h = ds / th
    hk = h
    rt = np.maximum(ue * th * reynolds, 1e-3)
    hs = np.where(turbulent, _hs_turbulent(hk, rt, wake), _hs_laminar(hk))
    hkf = _hk_floor(hk, wake)
    us = 0.5 * hs * (1.0 - (hkf - 1.0) / (GB * h))
    us = np.where(~wake & (us > 0.95), 0.98, us)
    us = np.where(wake & (us > 0.99995), 0.99995, us)
    cf = np.where(turbulent, np.where(wake, 0.0, _cf_turbulent(hk, rt)), _cf_laminar(np.maximum(hk, 1.05), rt))
    lam = _cdi_laminar(np.maximum(hk, 1.05), rt)
    lr = np.log(rt)
    hmin = 1.0 + 2.1 / np.maximum(lr, 1e-3)
    fac = 0.5 + 0.5 * np.tanh((hk - 1.0) / (hmin - 1.0))
    wall = np.where(wake, 0.0, cf * us / hs * fac)
    outer = sa ** 2 * (0.995 - us) * 2.0 / hs
    lam_stress = 0.3 * (0.995 - us) ** 2 / (hs * rt)
    hkw = np.maximum(hk, 1.00005)
    lam_wake = 2.2 * (1.0 - 1.0 / hkw) ** 2 / hkw / (_hs_laminar(hk) * rt)
    turb = np.maximum(wall + outer + lam_stress, np.where(wake, lam_wake, lam))
    cdi = np.where(turbulent, np.where(wake, 2.0 * turb, turb), lam)
    hkc = np.where(wake, hkf - 1.0, np.maximum(hkf - 1.0 - GC / rt, 0.01))
    cteq = np.sqrt(0.5 / (GA ** 2 * GB) * hs * (hkf - 1.0) * hkc ** 2 / ((1.0 - us) * h * hkf ** 2))
    de = np.minimum(th * (3.15 + 1.72 / (np.maximum(hk, 1.00005) - 1.0)) + ds, 12.0 * th)
    return {"h": h, "hk": hk, "rt": rt, "hs": hs, "us": us, "cf": cf, "cdi": cdi, "cteq": cteq, "de": de}


def transition_shear(th, ds, ue, reynolds):
    """``sqrt(C_tau)`` at a forced transition (XFOIL: 1.8 exp(-3.3 / (Hk - 1)) C_tau,eq)."""
    off = np.zeros(np.shape(th), dtype=bool)
    q = station(th, ds, 0.0, ue, reynolds, ~off, off)
    hk = np.maximum(q["hk"], 1.05)
    return np.sqrt(CTAU_C * np.exp(-CTAU_E / (hk - 1.0))) * q["cteq"]


def _upwind_factor(hk1, hk2, wake):
    """Drela's upwinding: 0.5 (trapezoidal) where Hk varies slowly, towards 1 (backward) where fast."""
    huc = np.where(wake, 1.0, 5.0) / hk2 ** 2
    la = np.log(np.maximum(np.abs((hk2 - 1.0) / (hk1 - 1.0)), 1e-30))
    return 1.0 - 0.5 * np.exp(-np.minimum(la ** 2, 15.0) * huc)


def interval(u1, u2, x1, x2, reynolds, wake, turbulent, transition):
    """Residuals ``(3, K)`` (momentum, shape, lag) of the intervals from stations ``u1`` to ``u2``
    (each ``(4, K)``: th, ds, sa, ue) at arc lengths ``x1`` < ``x2`` from the stagnation point.
    ``turbulent``: the interval is turbulent; ``transition``: a laminar interval ending at a
    forced transition (its third equation sets the transition shear at ``u2``)."""
    th1, ds1, sa1, ue1 = u1
    th2, ds2, sa2, ue2 = u2
    lam = ~turbulent
    sa1t, sa2t = np.where(lam, 1.0, sa1), np.where(lam, 1.0, sa2)
    q1 = station(th1, ds1, np.where(lam, 0.0, sa1), ue1, reynolds, turbulent, wake)
    q2 = station(th2, ds2, np.where(lam, 0.0, sa2), ue2, reynolds, turbulent, wake)
    um = [0.5 * (a + b) for a, b in zip(u1, u2)]
    qm = station(um[0], um[1], np.where(lam, 0.0, um[2]), um[3], reynolds, turbulent, wake)
    uelog, xlog, dx = np.log(ue2 / ue1), np.log(x2 / x1), x2 - x1
    upw = _upwind_factor(q1["hk"], q2["hk"], wake)

    def up(k):
        return (1.0 - upw) * q1[k] + upw * q2[k]

    def mean(k):
        return 0.5 * (q1[k] + q2[k])

    h = mean("h")
    # lag equation: d(sa)/dx from the equilibrium value, with the pressure-gradient term uq
    hk = np.maximum(up("hk"), np.where(wake, 1.00005, 1.05))
    a = np.where(wake, GA * DLR, GA)
    hkc = np.maximum(hk - 1.0 - np.where(wake, 0.0, GC) / mean("rt"), 0.01)
    uq = (0.5 * up("cf") - (hkc / (a * hk)) ** 2) / (GB * 0.5 * (ds1 + ds2))
    clag = SLAG_K / GB / (1.0 + mean("us"))
    saa = (1.0 - upw) * sa1t + upw * sa2t
    de = mean("de")
    r_lag = (clag * (up("cteq") - np.where(wake, DLR, 1.0) * saa) * dx - 2.0 * de * np.log(sa2t / sa1t)
             + 2.0 * de * (uq * dx - uelog) * CUQ)
    r_lag = np.where(turbulent, r_lag, np.where(transition, sa2 - transition_shear(th2, ds2, ue2, reynolds), sa2))
    # momentum: cf x / theta averaged over the ends and the middle
    cfxt1, cfxt2 = q1["cf"] * x1 / th1, q2["cf"] * x2 / th2
    cfxt = 0.25 * cfxt1 + 0.5 * qm["cf"] * 0.5 * (x1 + x2) / um[0] + 0.25 * cfxt2
    r_mom = np.log(th2 / th1) + (2.0 + h) * uelog - 0.5 * xlog * cfxt
    # kinetic-energy shape parameter
    cdixt = (1.0 - upw) * q1["cdi"] * x1 / th1 + upw * q2["cdi"] * x2 / th2
    cfxtu = (1.0 - upw) * cfxt1 + upw * cfxt2
    r_shape = np.log(q2["hs"] / q1["hs"]) + (1.0 - h) * uelog + xlog * (0.5 * cfxtu - cdixt)
    return np.stack([r_mom, r_shape, r_lag])


def similarity(u, x, reynolds):
    """Residuals ``(3, K)`` of laminar stagnation stations (``ue = K x``, so theta is constant):
    momentum, shape, and ``sa = 0``."""
    th, ds, sa, ue = u
    off = np.zeros(np.shape(th), dtype=bool)
    q = station(th, ds, 0.0, ue, reynolds, off, off)
    cfxt = q["cf"] * x / th
    return np.stack([2.0 + q["h"] - 0.5 * cfxt, 1.0 - q["h"] + 0.5 * cfxt - q["cdi"] * x / th, sa])


def stagnation(u1, u2, x1, x2, reynolds):
    """Residuals ``(3, K)`` of the stagnation station of a surface from its first two stations
    (mfoil's treatment): th and ds extrapolated linearly to the stagnation point, ``ue = K x``
    with K from the parabola through the origin and both stations' edge speeds, so that a first
    station very close to the stagnation point (tiny x and ue) stays well posed. The similarity
    equations then hold there, and ``sa = 0`` at the first station."""
    dx = x2 - x1
    w1, w2 = x2 / dx, -x1 / dx
    rx = x2 / x1
    k = rx / dx * u1[3] - u2[3] / (rx * dx)
    x_st = 1e-6
    state = [w1 * u1[0] + w2 * u2[0], w1 * u1[1] + w2 * u2[1], np.zeros_like(x1), k * x_st]
    r = similarity(state, np.full_like(x1, x_st), reynolds)
    return np.stack([r[0], r[1], u1[2]])

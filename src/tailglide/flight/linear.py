"""Trim (steady glide) of the 3-DOF equations and their linear modes about it.

**Trim.** A steady glide of :mod:`tailglide.flight.dynamics` has q = 0 and du/dt = dw/dt =
dq/dt = 0 at constant (u, w, theta). The moment condition alone fixes the angle of attack:
Cm about the centre of gravity (the table's Cm plus the transfer of the normal and axial forces
from its reference point, exactly as the right-hand side computes it) vanishes at alpha_trim.
The force balance then fixes the rest in closed form: the aerodynamic force, of coefficient
sqrt(CL^2 + CD^2), balances the weight, so

    V^2 = 2 m g / (rho S sqrt(CL^2 + CD^2)),   gamma = -atan2(CD, CL),   theta = gamma + alpha,

gamma being the flight-path angle (velocity above the horizontal). CL -> 0 is the vertical dive at
terminal speed (gamma = -90 deg); CL < 0 gives gamma < -90 deg, an inverted glide that goes back
along the range. Roots of Cm(alpha) are searched on the table's angle grid (where the coefficients
are linear) at the Reynolds number of the trim speed, iterated on the speed; the residual of the
compiled right-hand side at the result (~ 1e-13) is reported, so the trim is checked to be a fixed
point of the flown equations. A table whose Cm has no zero in its angle range has no
trim: :func:`find_trims` returns none and the caller must say so.

**Modes.** :func:`jacobian` is the 4 x 4 Jacobian of (du, dw, dq, dtheta)/dt over (u, w, q, theta)
at the trim, from central differences of :func:`~tailglide.flight.dynamics.derivatives` (height held,
so the density gradient is left out; exact for ``atmosphere = "frozen"``). Its eigenvalues split
into the two fastest (short period) and the two slowest (phugoid); :func:`classify_mode` gives
each pair's natural frequency, damping ratio, period and time to half (or double) amplitude.
:mod:`tailglide.flight.stability` is the time-step rule; its (u, w, q) block is reused here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from tailglide.flight.dynamics import P_AREA, P_CHORD, P_G, P_INV_IY, P_INV_MASS, FlightModel, air_and_coefficients
from tailglide.flight.dynamics import derivatives as _rhs
from tailglide.flight.stability import rate_jacobian

#: Angle window for the static slopes at the trim (lift slope, neutral point) [rad].
SLOPE_WINDOW_RAD = math.radians(0.5)
#: Speed iterations of the Reynolds-dependent trim (each moves V by a fraction of the Re effect).
SPEED_ITERATIONS = 50


@dataclass(frozen=True)
class TrimPoint:
    """A steady glide of the 3-DOF equations.

    ``state`` is (u, w, q, theta, x, h) [m/s, m/s, rad/s, rad, m, m]; ``cm_alpha_per_rad`` is
    dCm/dalpha about the centre of gravity (< 0: statically stable); ``residual`` the largest
    |du/dt|, |dw/dt| [m/s^2] and |dq/dt| [rad/s^2] left at ``state``.
    """

    alpha_rad: float
    speed_m_s: float
    flight_path_rad: float
    pitch_rad: float
    cl: float
    cd: float
    cm_alpha_per_rad: float
    state: tuple[float, ...]
    residual: float

    @property
    def lift_to_drag(self) -> float:
        """CL / CD at the trim."""
        return self.cl / self.cd

    @property
    def statically_stable(self) -> bool:
        """dCm/dalpha about the cg is negative at the trim."""
        return self.cm_alpha_per_rad < 0.0


@dataclass(frozen=True)
class Mode:
    """One pair of eigenvalues of the longitudinal Jacobian.

    ``eigenvalues`` [1/s]; ``natural_frequency_rad_s`` |lambda| of a complex pair, sqrt(l1 l2) of
    a real pair of one sign (NaN otherwise); ``damping_ratio`` -Re/|lambda| (or -(l1 + l2) /
    (2 sqrt(l1 l2)) for a real pair, > 1 when overdamped); ``period_s`` 2 pi / |Im| (inf for a real
    pair); ``time_to_half_s`` ln 2 / |Re| of the slowest-decaying root when every root decays,
    else NaN, and ``time_to_double_s`` the same for the fastest-growing root when one grows.
    """

    name: str
    eigenvalues: tuple[complex, complex]
    oscillatory: bool
    natural_frequency_rad_s: float
    damping_ratio: float
    period_s: float
    time_to_half_s: float
    time_to_double_s: float

    @property
    def stable(self) -> bool:
        """Every root decays."""
        return all(e.real < 0 for e in self.eigenvalues)


def cm_about_cg(model: FlightModel, alpha_rad: float, speed_m_s: float, altitude_m: float) -> float:
    """Pitching-moment coefficient about the centre of gravity at q = 0, as the right-hand side
    computes it (table Cm plus the force transfer from its reference point)."""
    u, w = speed_m_s * math.cos(alpha_rad), speed_m_s * math.sin(alpha_rad)
    rho = air_and_coefficients(u, w, altitude_m, *model.kernel_args, 1.0, 1.0, 1.0, 0.0)[2]
    dq = _rhs(u, w, 0.0, 0.0, altitude_m, *model.kernel_args, 1.0, 1.0, 1.0, 0.0)[2]
    p = model.params
    return dq / (p[P_INV_IY] * 0.5 * rho * speed_m_s**2 * p[P_AREA] * p[P_CHORD])


def _coefficients(model: FlightModel, alpha_rad: float, speed_m_s: float, altitude_m: float):
    u, w = speed_m_s * math.cos(alpha_rad), speed_m_s * math.sin(alpha_rad)
    _, _, rho, _, cl, cd, _ = air_and_coefficients(u, w, altitude_m, *model.kernel_args, 1.0, 1.0, 1.0, 0.0)
    return rho, cl, cd


def glide_speed_m_s(model: FlightModel, alpha_rad: float, speed_m_s: float, altitude_m: float) -> float:
    """V = sqrt(2 m g / (rho S sqrt(CL^2 + CD^2))) with the coefficients at ``speed_m_s``'s Re [m/s]."""
    rho, cl, cd = _coefficients(model, alpha_rad, speed_m_s, altitude_m)
    p = model.params
    force = math.hypot(cl, cd)
    return math.sqrt(2.0 * p[P_G] / (p[P_INV_MASS] * rho * p[P_AREA] * force)) if force > 0 else math.inf


def _roots(model: FlightModel, alpha_grid: np.ndarray, speed: float, altitude: float) -> list[float]:
    """Zeros of Cm about the cg over the table's angle grid at one speed (the coefficients are
    linear between nodes, so each sign change holds one zero)."""
    cm = np.array([cm_about_cg(model, float(a), speed, altitude) for a in alpha_grid])
    roots = [float(a) for a, c in zip(alpha_grid, cm) if c == 0.0]
    for i in np.flatnonzero(cm[:-1] * cm[1:] < 0):
        roots.append(brentq(lambda a: cm_about_cg(model, a, speed, altitude), alpha_grid[i], alpha_grid[i + 1],
                            xtol=1e-14))
    return sorted(roots)


def _equilibrium(model: FlightModel, alpha: float, speed: float, altitude: float) -> TrimPoint:
    """The closed-form glide at a zero ``alpha`` of Cm about the cg, with the coefficients at the
    Reynolds number of ``speed`` (the trim speed after :func:`find_trims`' iteration)."""
    speed = glide_speed_m_s(model, alpha, speed, altitude)
    _, cl, cd = _coefficients(model, alpha, speed, altitude)
    gamma = -math.atan2(cd, cl)
    u, w, theta = speed * math.cos(alpha), speed * math.sin(alpha), gamma + alpha
    f = _rhs(u, w, 0.0, theta, altitude, *model.kernel_args, 1.0, 1.0, 1.0, 0.0)
    h = SLOPE_WINDOW_RAD
    cma = (cm_about_cg(model, alpha + h, speed, altitude) - cm_about_cg(model, alpha - h, speed, altitude)) / (2 * h)
    return TrimPoint(alpha, speed, gamma, theta, float(cl), float(cd), float(cma), (u, w, 0.0, theta, 0.0, altitude),
                     float(max(abs(f[0]), abs(f[1]), abs(f[2]))))


def find_trims(model: FlightModel, alpha_grid_rad: np.ndarray, altitude_m: float,
               speed_guess_m_s: float) -> list[TrimPoint]:
    """Every steady glide whose angle of attack lies in ``alpha_grid_rad`` (the table's grid),
    sorted by |alpha|; empty when Cm about the cg has no zero there (a zero where CL = CD = 0
    holds no weight and is left out).

    The Reynolds number follows the trim speed: roots are found at ``speed_guess_m_s``, then each
    is re-found at its own glide speed until the speed settles (at most :data:`SPEED_ITERATIONS` times).
    """
    grid = np.asarray(alpha_grid_rad, dtype=float)
    trims = []
    for alpha in _roots(model, grid, speed_guess_m_s, altitude_m):
        if not math.isfinite(glide_speed_m_s(model, alpha, speed_guess_m_s, altitude_m)):
            continue  # CL = CD = 0 there: no aerodynamic force can hold the weight
        speed = speed_guess_m_s
        for _ in range(SPEED_ITERATIONS):
            new_speed = glide_speed_m_s(model, alpha, speed, altitude_m)
            i = int(np.clip(np.searchsorted(grid, alpha) - 1, 0, grid.size - 2))
            near = _roots(model, grid[max(i - 2, 0):i + 4], new_speed, altitude_m)
            converged = abs(new_speed - speed) <= 1e-13 * speed
            speed = new_speed
            if not near or converged:
                break
            alpha = min(near, key=lambda r: abs(r - alpha))
        trims.append(_equilibrium(model, alpha, speed, altitude_m))
    unique: list[TrimPoint] = []
    for t in sorted(trims, key=lambda t: abs(t.alpha_rad)):
        if all(abs(t.alpha_rad - o.alpha_rad) > 1e-9 for o in unique):
            unique.append(t)
    return unique


def jacobian(model: FlightModel, state) -> np.ndarray:
    """d(du, dw, dq, dtheta)/dt over (u, w, q, theta) at ``state`` (u, w, q, theta, x, h), height
    held [SI units of each entry]: the (u, w, q) block is the time-step rule's
    :func:`~tailglide.flight.stability.rate_jacobian` (central differences of the compiled
    right-hand side; at a node of the table's angle grid, where the interpolated coefficients have
    a kink, the mean of the slopes on either side), the theta column the weight's components
    (-g cos theta, -g sin theta, 0), and dtheta/dt = q."""
    y = np.asarray(state, dtype=float)
    g, theta = model.params[P_G], y[3]
    jac = np.zeros((4, 4))
    jac[:3, :3] = rate_jacobian(model, y)
    jac[0, 3], jac[1, 3] = -g * math.cos(theta), -g * math.sin(theta)
    jac[3, 2] = 1.0
    return jac


def classify_mode(name: str, pair) -> Mode:
    """Frequency, damping, period and time to half or double amplitude of an eigenvalue pair."""
    l1, l2 = (complex(e) for e in pair)
    oscillatory = abs(l1.imag) > 1e-12 * max(abs(l1), 1e-300)
    if oscillatory:
        wn = abs(l1)
        zeta = -l1.real / wn
        period = 2.0 * math.pi / abs(l1.imag)
    else:
        prod = l1.real * l2.real
        wn = math.sqrt(prod) if prod > 0 else math.nan
        zeta = -(l1.real + l2.real) / (2.0 * wn) if prod > 0 else math.nan
        period = math.inf
    re = [l1.real, l2.real]
    half = math.log(2.0) / abs(max(re)) if max(re) < 0 else math.nan
    double = math.log(2.0) / max(re) if max(re) > 0 else math.nan
    return Mode(name, (l1, l2), oscillatory, float(wn), float(zeta), float(period), float(half), float(double))


def longitudinal_modes(jac: np.ndarray) -> tuple[Mode, Mode]:
    """(short period, phugoid) of a 4 x 4 longitudinal Jacobian.

    Complex conjugates stay paired; the remaining real roots pair by modulus. The pair of larger
    geometric-mean modulus is the short period."""
    eig = np.linalg.eigvals(np.asarray(jac, dtype=float))
    cplx = sorted((e for e in eig if e.imag > 0), key=abs)
    real = sorted((e for e in eig if e.imag == 0), key=abs)
    pairs = [(e, e.conjugate()) for e in cplx] + [tuple(real[i:i + 2]) for i in range(0, len(real), 2)]
    pairs.sort(key=lambda p: abs(p[0] * p[1]))
    return classify_mode("short period", pairs[1]), classify_mode("phugoid", pairs[0])

"""Longitudinal rigid-body dynamics of the gliding tail (paper's eq 1–4), solver-agnostic.

State ``(u, w, q, theta, x, h)``: body-axis velocities (x forward along the chord, z down) [m/s],
pitch rate [rad/s], pitch angle of the chord to the horizontal [rad], range and height [m].

    du/dt = -w q - g sin(theta) + X/m          dx/dt = u cos(theta) + w sin(theta)
    dw/dt =  u q + g cos(theta) + Z/m          dh/dt = u sin(theta) - w cos(theta)
    dq/dt = M / I_y                            dtheta/dt = q

(u, w) is the inertial velocity. The air moves with the wind (w_x along the range, w_h up), in body
axes u_W = w_x cos(theta) + w_h sin(theta), w_W = w_x sin(theta) - w_h cos(theta); the air-relative
velocity u_a = u - u_W, w_a = w - w_W gives alpha = atan2(w_a, u_a), the airspeed
V = sqrt(u_a^2 + w_a^2), the dynamic pressure and the Reynolds number, and lift and drag rotated from
wind to body axes: X = L sin(alpha) - D cos(alpha), Z = -L cos(alpha) - D sin(alpha). The
kinematics (dx/dt, dh/dt) use the inertial velocity. With w_x = w_h = 0 this is exactly the
still-air model (u_a = u - 0.0 is u to the bit). The pitching moment about the
centre of gravity is M = qbar S c (Cm + Cm_q q c / 2V) + (dz X - dx Z), where (dx, dz) is the
table's moment reference point relative to the centre of gravity in body axes.

:func:`derivatives` is compiled scalar code; the fixed-step batch integrator and the SciPy
reference solver both call it, so there is exactly one right-hand side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from tailglide import numba_cache  # noqa: F401  (registers the cache key over every kernel file)
from tailglide.aero.lookup import lookup
from tailglide.aero.table import AeroTable
from tailglide.atmosphere import AtmosphereTable

# Layout of the parameter vector ``P`` shared by all kernels (reciprocals where the kernels divide).
P_INV_MASS, P_INV_IY, P_AREA, P_CHORD, P_G, P_DXB, P_DZB, P_CMQ = 0, 1, 2, 3, 4, 5, 6, 7
P_A0, P_INV_DA, P_R0, P_INV_DR, P_H0, P_INV_DH = 8, 9, 10, 11, 12, 13
N_PARAMS = 14


@dataclass(frozen=True, eq=False)
class FlightModel:
    """Everything the right-hand side needs, in the flat form the compiled kernels take.

    Build it with :meth:`build`. ``params`` follows the ``P_*`` layout of this module; ``coef`` is
    the table's ``(n_re, n_alpha, 3)`` interleaved (CL, CD, Cm); ``air`` is ``(n_h, 3)``: density
    [kg/m^3], its standard deviation sigma_rho(h) rho [kg/m^3] and density * chord / viscosity
    [s/m] (Reynolds number per unit airspeed).
    """

    params: np.ndarray
    coef: np.ndarray
    air: np.ndarray

    @classmethod
    def build(
        cls,
        table: AeroTable,
        atmosphere: AtmosphereTable,
        *,
        mass_kg: float,
        iy_kg_m2: float,
        cg_m: tuple[float, float],
        gravity_m_s2: float,
    ) -> "FlightModel":
        """Pack a table, an atmosphere and mass properties.

        ``cg_m`` is the centre of gravity in the tail frame (x aft, z up) [m].
        """
        if not (mass_kg > 0 and iy_kg_m2 > 0 and gravity_m_s2 > 0):
            raise ValueError("mass_kg, iy_kg_m2 and gravity_m_s2 must be > 0")
        ref = table.moment_reference_m
        p = np.zeros(N_PARAMS)
        p[P_INV_MASS], p[P_INV_IY], p[P_G] = 1.0 / mass_kg, 1.0 / iy_kg_m2, gravity_m_s2
        p[P_AREA], p[P_CHORD], p[P_CMQ] = table.reference_area_m2, table.reference_chord_m, table.cmq_per_rad
        # reference point minus cg, in body axes (x forward = -x_tail, z down = -z_tail)
        p[P_DXB] = -(ref[0] - cg_m[0])
        p[P_DZB] = -(ref[1] - cg_m[1])
        p[P_A0], p[P_INV_DA] = table.alpha_rad[0], 1.0 / table.alpha_step_rad
        p[P_R0], p[P_INV_DR] = table.log10_reynolds[0], 1.0 / table.log10_reynolds_step
        p[P_H0], p[P_INV_DH] = atmosphere.height0_m, 1.0 / atmosphere.step_m
        rho = atmosphere.density_kg_m3
        air = np.ascontiguousarray(np.column_stack([
            rho, rho * atmosphere.density_sigma, rho * table.reference_chord_m / atmosphere.dynamic_viscosity_pa_s,
        ]))
        return cls(p, table.interleaved, air)

    @property
    def kernel_args(self) -> tuple:
        """Positional arguments after the state for :func:`derivatives`."""
        return (self.params, self.coef, self.air)


@njit(cache=True, inline="always", error_model="numpy")
def _air(air, h0, inv_dh, h):
    """Density, its standard deviation and Reynolds number per unit speed at height ``h``
    (linear, clamped)."""
    s = (h - h0) * inv_dh
    n = air.shape[0]
    if s <= 0.0:
        i, f = 0, 0.0
    elif s >= n - 1:
        i, f = n - 2, 1.0
    else:
        i = int(s)
        f = s - i
    g = 1.0 - f
    return (g * air[i, 0] + f * air[i + 1, 0], g * air[i, 1] + f * air[i + 1, 1], g * air[i, 2] + f * air[i + 1, 2])


@njit(cache=True, inline="always", error_model="numpy")
def air_and_coefficients(u, w, h, P, coef, air, k_cl, k_cd, k_cm, n_rho):
    """Airspeed [m/s], angle of attack [rad], density [kg/m^3], Reynolds number and the flown
    (deviation-scaled) ``CL, CD, Cm`` at one state.

    ``k_cl, k_cd, k_cm`` multiply the coefficients; ``n_rho`` is the flight's density deviate, so
    rho = rho_N (1 + n_rho sigma_rho(h)) (paper's eq 10); 0 for the standard atmosphere.
    """
    v = math.sqrt(u * u + w * w)
    alpha = math.atan2(w, u)
    rho_n, rho_sigma, re_per_v = _air(air, P[P_H0], P[P_INV_DH], h)
    rho = rho_n + n_rho * rho_sigma
    re = re_per_v * v * (rho / rho_n)
    logre = math.log10(re) if re > 1.0 else 0.0
    c_l, c_d, c_m = lookup(alpha, logre, P[P_A0], P[P_INV_DA], P[P_R0], P[P_INV_DR], coef)
    return v, alpha, rho, re, k_cl * c_l, k_cd * c_d, k_cm * c_m


@njit(cache=True, inline="always", error_model="numpy")
def derivatives_sc(u, w, q, st, ct, h, P, coef, air, k_cl, k_cd, k_cm, n_rho, wx, wh):
    """:func:`derivatives_wind` with the pitch angle given as its sine ``st`` and cosine ``ct``
    (the integrator updates them by rotation instead of calling sin and cos at every stage)."""
    return derivatives_air(u, w, u - (wx * ct + wh * st), w - (wx * st - wh * ct), q, st, ct, h, P, coef, air, k_cl,
                           k_cd, k_cm, n_rho)


@njit(cache=True, inline="always", error_model="numpy")
def derivatives_air(u, w, ua, wa, q, st, ct, h, P, coef, air, k_cl, k_cd, k_cm, n_rho):
    """:func:`derivatives_sc` given the air-relative body velocities ``ua, wa`` [m/s] (the inertial
    ones in calm air, so that still air costs nothing extra)."""
    v, alpha, rho, re, c_l, c_d, c_m = air_and_coefficients(ua, wa, h, P, coef, air, k_cl, k_cd, k_cm, n_rho)
    g, inv_m = P[P_G], P[P_INV_MASS]
    if v > 1e-9:
        inv_v = 1.0 / v
        qbar_s = 0.5 * rho * v * v * P[P_AREA]
        sa, ca = wa * inv_v, ua * inv_v
        lift, drag = qbar_s * c_l, qbar_s * c_d
        fx = lift * sa - drag * ca
        fz = -lift * ca - drag * sa
        c = P[P_CHORD]
        moment = qbar_s * c * (c_m + P[P_CMQ] * q * c * 0.5 * inv_v) + P[P_DZB] * fx - P[P_DXB] * fz
    else:
        fx = fz = moment = 0.0
    du = -w * q - g * st + fx * inv_m
    dw = u * q + g * ct + fz * inv_m
    dq = moment * P[P_INV_IY]
    dx = u * ct + w * st
    dh = u * st - w * ct
    return du, dw, dq, q, dx, dh


@njit(cache=True, inline="always", error_model="numpy")
def derivatives(u, w, q, theta, h, P, coef, air, k_cl, k_cd, k_cm, n_rho):
    """Time derivatives ``(du, dw, dq, dtheta, dx, dh)`` of the state in still air (range does
    not enter).

    ``k_cl, k_cd, k_cm`` multiply the coefficients (1.0 nominal); ``n_rho`` is the density deviate
    (0.0 nominal), see :func:`air_and_coefficients`.
    """
    return derivatives_sc(u, w, q, math.sin(theta), math.cos(theta), h, P, coef, air, k_cl, k_cd, k_cm, n_rho,
                          0.0, 0.0)


@njit(cache=True, inline="always", error_model="numpy")
def derivatives_wind(u, w, q, theta, h, P, coef, air, k_cl, k_cd, k_cm, n_rho, wx, wh):
    """:func:`derivatives` in a wind of ``wx`` [m/s] along the range and ``wh`` [m/s] up."""
    return derivatives_sc(u, w, q, math.sin(theta), math.cos(theta), h, P, coef, air, k_cl, k_cd, k_cm, n_rho,
                          wx, wh)


def air_relative(u, w, theta, wx, wh):
    """Air-relative body velocities (u_a, w_a) [m/s] from the inertial ones and the wind
    (``wx`` along the range, ``wh`` up) [m/s]; arrays broadcast."""
    st, ct = np.sin(theta), np.cos(theta)
    return u - (wx * ct + wh * st), w - (wx * st - wh * ct)


def initial_state(speed_m_s: float, posture_rad: float, flight_path_rad: float, pitch_rate_rad_s: float,
                  altitude_m: float) -> np.ndarray:
    """State at release: velocity of magnitude ``speed_m_s`` at ``flight_path_rad`` above the
    horizontal, chord at ``posture_rad``, so alpha0 = posture - flight path."""
    alpha0 = posture_rad - flight_path_rad
    return np.array([speed_m_s * math.cos(alpha0), speed_m_s * math.sin(alpha0), pitch_rate_rad_s, posture_rad, 0.0,
                     altitude_m])

"""The pair's profile-drag ratio (tailglide.aero.viscous): the integral boundary layer against the
turbulent flat plate, and the far-apart limit.

References: Prandtl's turbulent flat-plate drag Cf = 0.074 Re^-1/5 (one face; Schlichting &
Gersten 2017, eq. 21.15 with the 1/5-power law), and the isolated section (a pair 20 chords apart
is two sections).
"""

from __future__ import annotations

import numpy as np
import pytest

from tailglide.aero.panel import solve_elements
from tailglide.aero.viscous import X_CUT, pair_drag_ratio, squire_young_cd
from tailglide.geometry import DuctedTail

C = 0.2


def _thin_plate(n: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """A 0.1 %-thick elliptic plate in Selig order with the uniform speed of a flat plate at zero
    incidence: -1 on the upper surface (against the point order), +1 on the lower."""
    x = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, n)))
    z = 2e-3 * np.sqrt(x * (1.0 - x))
    nodes = np.vstack([np.column_stack([x[::-1], z[::-1]]), np.column_stack([x[1:], -z[1:]])])
    speed = np.concatenate([-np.ones(n), np.ones(n - 1)])
    speed[n - 1] = 0.0  # the leading-edge node: the stagnation point
    return nodes, speed


def test_flat_plate_is_prandtl():
    """Both faces over X_CUT of the chord: 2 x 0.074 X_CUT^(4/5) Re^-1/5 within 1.5 % (the power
    law Cf = 0.0256 Re_theta^-1/4 behind the integral gives 0.0732 for 0.074)."""
    nodes, speed = _thin_plate()
    got = float(squire_young_cd(nodes, speed)[0])
    assert got == pytest.approx(2 * 0.074 * X_CUT**0.8, rel=0.015)


def test_far_apart_pair_has_the_isolated_drag():
    """L1 = 20 c: each element's drag ratio to the isolated section at its lift-equivalent angle
    is 1 within 1.5 %, at -8..12 deg (measured: at most 1.2 %, the upper element at 12 deg, where
    the other element's induced flow is still about 1 % of the stream)."""
    tail = DuctedTail(gap_m=20 * C)
    contours = tail.element_coordinates_m(80)
    alpha = np.radians(np.arange(-8.0, 12.1, 4.0))
    pair = solve_elements(contours, alpha, chords_m=(C, C), moment_points_m=tail.quarter_chord_points_m())
    iso_contour = contours[0] - contours[0][0] + np.array([C, 0.0])
    iso = solve_elements([iso_contour], 0.0, chords_m=(C,), moment_points_m=[[0.75 * C, 0.0]])
    a_iso = float(iso.coefficients(np.radians([1.0]))[0][0, 0] / np.radians(1.0))
    ratio = pair_drag_ratio(pair, iso, alpha, pair.cl / a_iso)
    np.testing.assert_allclose(ratio, 1.0, atol=0.015)


def test_the_channel_of_a_close_pair_adds_drag():
    """L1 = 0.5 c, alpha = 0: the flow speeds up between the elements (the RANS of the campaign
    has CD 0.0249 there against 0.0226 for L1 = c), so each element's ratio exceeds 1 and exceeds
    that at L1 = c."""
    ratios = []
    for gap in (0.5, 1.0):
        tail = DuctedTail(gap_m=gap * C)
        contours = tail.element_coordinates_m(80)
        pair = solve_elements(contours, np.zeros(1), chords_m=(C, C), moment_points_m=tail.quarter_chord_points_m())
        iso_contour = contours[0] - contours[0][0] + np.array([C, 0.0])
        iso = solve_elements([iso_contour], 0.0, chords_m=(C,), moment_points_m=[[0.75 * C, 0.0]])
        a_iso = float(iso.coefficients(np.radians([1.0]))[0][0, 0] / np.radians(1.0))
        ratios.append(pair_drag_ratio(pair, iso, np.zeros(1), pair.cl / a_iso)[0])
    assert np.all(ratios[0] > ratios[1]) and np.all(ratios[1] > 1.0)

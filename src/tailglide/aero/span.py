"""From 2-D (per unit span) element data to the finite-span tail: the built-in model's 3-D
correction applied to other 2-D data (2-D CFD).

The built-in ``span_model = "3d"`` (:mod:`tailglide.aero.builtin`) differs from its ``"2d"`` mode in
three ways, all applied here in the same way:

1. **Span factor.** Element i carries, at the tail's angle alpha, the section data at the
   effective angle ``alpha_eff = alpha_0 + kappa_i cl_inv,i(alpha) / a_iso`` (``kappa_i`` from the
   vortex lattice of the box, 0.362 for the baseline), where in 2-D it is
   ``alpha_0 + cl_inv,i(alpha) / a_iso``. So the 3-D element at alpha is the 2-D element at the
   angle alpha'_i with the same effective angle: alpha_eff,2d,i(alpha'_i) = alpha_eff,3d,i(alpha)
   (found by inverting the built-in model's own effective angles; the panel lift is nearly linear
   in alpha, so alpha'_i ~ alpha_0,i + kappa_i (alpha - alpha_0,i) with alpha_0,i the element's
   zero-lift angle in the pair). Lift and profile drag of
   each element are those of the 2-D data at alpha'_i (lift normal to the flight direction, as in
   the built-in model).
2. **Induced drag** from the lattice's Trefftz plane: CDi = k CL^2 on the total lift (k = 0.115
   for the baseline).
3. **Side-plate friction**, :func:`tailglide.aero.builtin.side_plate_cd`.

The moment is taken as the 2-D element moments at alpha'_i (about the tail reference point); the
built-in model scales the interference part by kappa and puts the forces at alpha, so this is
approximate for Cm (the arms of the rotated forces differ by alpha - alpha'_i).

Coefficients: the input is per element on its own chord per unit span (what ``forceCoeffs``
reports per element); the output is the whole tail on S = b c and c, as the simulator's tables.
"""

from __future__ import annotations

import numpy as np

from tailglide.geometry import DuctedTail


def span_mapping(tail: DuctedTail) -> dict:
    """The built-in model's finite-span quantities of ``tail``: ``kappa`` (2,), ``k_induced``,
    and the 2-D angle [rad] equivalent to each tail angle, ``alpha_rad`` -> ``alpha2d_rad`` (n, 2)."""
    from tailglide.aero.builtin import builtin_aero

    two, three = builtin_aero(tail, span_model="2d"), builtin_aero(tail, span_model="3d")
    alpha = two.table.alpha_rad
    eff2, eff3 = two.element_alpha_eff_rad[0], three.element_alpha_eff_rad[0]  # (n_alpha, 2), same at every Re
    equiv = np.column_stack([np.interp(eff3[:, i], eff2[:, i], alpha) for i in range(2)])
    from tailglide.aero.vlm import box_wing

    box = box_wing(tail.chord_m, tail.span_m, tail.gap_m, tail.stagger_m, side_plates=True, near_field=False)
    return {"kappa": np.asarray(three.span_factor, dtype=float), "k_induced": float(box.induced_drag_factor),
            "alpha_rad": alpha, "alpha2d_rad": equiv}


def finite_span(tail: DuctedTail, alpha_rad, elements: dict, reynolds: float) -> dict:
    """Finite-span CL, CD, Cm of the tail (on S = b c, chord c) at ``alpha_rad`` from 2-D element
    data ``elements = {"upper": (alpha_rad, CL, CD, Cm), "lower": (...)}`` (per unit span, each on
    its own chord; interpolated linearly, so their angles must cover the equivalent 2-D angles).

    Returns ``{"CL", "CD", "Cm", "alpha2d_rad" (n, 2), "kappa", "k_induced", "CD_induced", "CD_plates"}``.
    """
    from tailglide.aero.builtin import side_plate_cd

    m = span_mapping(tail)
    alpha = np.atleast_1d(np.asarray(alpha_rad, dtype=float))
    equiv = np.column_stack([np.interp(alpha, m["alpha_rad"], m["alpha2d_rad"][:, i]) for i in range(2)])
    cl, cd, cm = (np.zeros((alpha.size, 2)) for _ in range(3))
    for i, name in enumerate(("upper", "lower")):
        a, c_l, c_d, c_m = (np.asarray(v, dtype=float) for v in elements[name])
        if equiv[:, i].min() < a.min() - 1e-9 or equiv[:, i].max() > a.max() + 1e-9:
            raise ValueError(f"elements[{name!r}]: angles {np.degrees(a.min()):.3g}..{np.degrees(a.max()):.3g} deg; "
                             f"allowed: covering the equivalent 2-D angles {np.degrees(equiv[:, i].min()):.3g}.."
                             f"{np.degrees(equiv[:, i].max()):.3g} deg")
        order = np.argsort(a)
        cl[:, i], cd[:, i], cm[:, i] = (np.interp(equiv[:, i], a[order], v[order]) for v in (c_l, c_d, c_m))
    cl_total = cl.sum(axis=1)
    cd_induced = m["k_induced"] * cl_total ** 2
    cd_plates = side_plate_cd(tail, reynolds)
    plate_x = 0.25  # [chords] the plates' centroid aft of the reference point (as in builtin.py)
    return {"CL": cl_total, "CD": cd.sum(axis=1) + cd_induced + cd_plates,
            "Cm": cm.sum(axis=1) - plate_x * cd_plates * np.sin(alpha), "alpha2d_rad": equiv, "kappa": m["kappa"],
            "k_induced": m["k_induced"], "CD_induced": cd_induced, "CD_plates": cd_plates}


def polar_elements(polar_dir) -> tuple[DuctedTail, dict, float]:
    """``(tail, elements, reynolds)`` of a ``tailglide cfd run`` polar of the pair, its converged
    points' per-element coefficients in the form :func:`finite_span` takes."""
    import json
    from pathlib import Path

    summary = json.loads((Path(polar_dir) / "summary.json").read_text())
    tail = DuctedTail(**summary["geometry"]["tail"])
    pts = sorted((p for p in summary["points"] if p["status"] == "converged"), key=lambda p: p["alpha_deg"])
    elements = {name: (np.radians([p["alpha_deg"] for p in pts]), *(np.array([p["elements"][name][k] for p in pts])
                                                                     for k in ("CL", "CD", "Cm")))
                for name in ("upper", "lower")}
    return tail, elements, float(pts[0]["reynolds"])

"""The built-in aerodynamic model of the ducted tail: no CFD needed.

For each element (upper, lower) of the pair, at each angle of attack alpha and Reynolds number:

1. **Interference** — a 2-D multi-element panel method (:mod:`tailglide.aero.panel`) gives the
   element's inviscid lift ``cl_inv`` in the presence of the other one, so gap and stagger change
   lift, moment and the lift at zero alpha (the duct effect of the paper's Figure 12a).
2. **Finite span** — in the ``"3d"`` mode a vortex lattice of the box (two wings joined by the
   side plates, :mod:`tailglide.aero.vlm`) gives each element's ratio ``kappa`` of 3-D to 2-D
   lift slope; ``"2d"`` uses ``kappa = 1`` (flow per unit span).
3. **Effective angle** — the angle at which the isolated section carries that lift,
   ``alpha_eff = alpha_0 + kappa cl_inv / a_iso``, with ``a_iso`` the isolated section's inviscid
   slope and ``alpha_0`` its zero-lift angle.
4. **Viscous section data** (NeuralFoil tables, :mod:`tailglide.aero.sections`, free or
   turbulent transition; with ``section_data = "rans"`` the turbulent ones corrected to the
   project's own RANS of the isolated section, :mod:`tailglide.aero.sections_rans`) at
   ``alpha_eff``: lift, profile drag, moment, stall and post-stall. With
   turbulent sections each element's profile drag is multiplied by the ratio of its Squire-Young
   drag in the pair to the isolated section's at the same inviscid lift
   (:mod:`tailglide.aero.viscous`; the channel flow between close elements), faded out over the
   4 deg below the section's stall.
   With ``coupling = "circulation"`` (:mod:`tailglide.aero.coupling`) steps 3-4 are solved
   together with the pair: each element's viscous lift loss reduces its circulation in the panel
   solution, which changes the other's effective angle and interference moment, and each
   element's streamwise pressure force in that state (the pair's couple) is added to its drag.
   With ``coupling = "viscous"`` (turbulent transition only) each element gets, on top of the
   model without coupling, what the pair's boundary layers and wakes add to its lift, drag (with
   the couple) and moment: a viscous-inviscid interaction of the pair against the isolated
   section at the same inviscid lift (:mod:`tailglide.aero.interaction_tables`), scaled by
   ``kappa`` and faded out over the 4 deg beyond the section's stall.
5. **Induced drag** (3-D only) from the same lattice's Trefftz plane, CDi = k CL^2 on the total
   lift, shared between the elements in proportion to their lift. (Tilting each section force by
   its induced angle — lifting-line reasoning — overstates it by ~40 % at aspect ratio 1.) The
   inviscid interference moment of each element — its moment in the pair less the isolated
   section's inviscid moment at the angle where that carries the same inviscid lift — is scaled by
   ``kappa`` like its lift. The side
   plates add turbulent skin friction, Cf = 0.074 Re^-0.2 on both faces.

Reference-area convention: coefficients are of the whole tail (both elements, side plates) on
S = b c, one element's planform — the paper's S = 0.04 m^2 — and chord c. Cm is about the tail
frame's reference point (midway between the quarter-chord points), nose-up positive.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from tailglide.aero.settings import check_options, options_note
from tailglide.aero.table import AeroTable
from tailglide.aero.threads import single_threaded_blas
from tailglide.geometry import DuctedTail

#: Angle-of-attack grid of built-in tables [deg].
ALPHA_RANGE_DEG = (-20.0, 30.0)
ALPHA_STEP_DEG = 0.5
#: Reynolds grid of built-in tables (log-uniform).
REYNOLDS_RANGE = (3.0e4, 5.0e6)
N_REYNOLDS = 13
#: Bumped whenever the model changes, so cached tables are rebuilt.
MODEL_VERSION = "4"
PANELS_PER_SIDE = 80
_PACKAGE = Path(__file__).resolve().parent.parent


@dataclass(frozen=True, eq=False)
class BuiltinAero:
    """Result of the built-in model for one shape.

    ``table`` holds the totals (Cm about the reference point, ``cmq_per_rad`` = 0 until
    :func:`pitch_damping_per_rad` is applied); the ``element_*`` arrays ``(n_re, n_alpha, 2)`` hold
    each element's lift and drag on its own area, its effective angle [rad] and its moment about its
    own quarter chord (section and interference; on S c).
    """

    tail: DuctedTail
    span_model: str
    table: AeroTable
    span_factor: np.ndarray
    element_cl: np.ndarray
    element_cd: np.ndarray
    element_alpha_eff_rad: np.ndarray
    transition: str = "free"
    coupling: str = "none"
    element_cm: np.ndarray | None = None  # each element's moment about its quarter chord (n_re, n_alpha, 2)
    section_data: str = "neuralfoil"


def builtin_aero(tail: DuctedTail, *, span_model: str = "3d", transition: str = "free",
                 coupling: str = "none", section_data: str = "neuralfoil", use_cache: bool = True) -> BuiltinAero:
    """Aerodynamic table of ``tail`` from the built-in model (cached in memory and on disk).

    ``transition``: boundary-layer transition of the section data, ``"free"`` or ``"turbulent"``
    (:data:`tailglide.aero.sections.TRANSITIONS`); ``coupling``: ``"none"``, ``"circulation"``
    (the elements' viscous circulation loss felt by the other, :mod:`tailglide.aero.coupling`) or
    ``"viscous"`` (the pair's viscous-inviscid interaction, turbulent only, ~20-50 s a table);
    ``section_data``: ``"neuralfoil"`` or ``"rans"`` (turbulent sections corrected to the project's
    own RANS of the isolated section, :mod:`tailglide.aero.sections_rans`)."""
    check_options(span_model, transition, coupling, section_data)
    tail.check_clearance()
    if not use_cache:
        return _build(tail, span_model, transition, coupling, section_data)
    return _cached(tail, span_model, transition, coupling, section_data)


@lru_cache(maxsize=64)
def _cached(tail: DuctedTail, span_model: str, transition: str, coupling: str = "none",
            section_data: str = "neuralfoil") -> BuiltinAero:
    try:
        path = _cache_dir() / f"{_cache_key(tail, span_model, transition, coupling, section_data)}.npz"
    except OSError as exc:  # the cache is an optimisation: a run never fails for it
        _cache_warning("cannot create the cache directory", exc)
        return _build(tail, span_model, transition, coupling, section_data)
    if path.exists():
        try:
            return _from_npz(tail, span_model, transition, path, coupling, section_data)
        except (OSError, KeyError, ValueError):
            try:
                path.unlink(missing_ok=True)  # unreadable cache entry: rebuild it
            except OSError:
                pass
    aero = _build(tail, span_model, transition, coupling, section_data)
    try:
        _to_npz(aero, path)
    except OSError as exc:  # a full disk, a read-only cache: the table is kept in memory
        _cache_warning(f"cannot write {str(path)!r}", exc)
    return aero


def _cache_warning(what: str, exc: OSError) -> None:
    import warnings

    reason = exc.strerror or str(exc)
    warnings.warn(f"aerodynamic table cache: {what} ({reason}); the table is built in memory for this run "
                  "(set TAILGLIDE_CACHE_DIR to a writable directory to keep it)", UserWarning, stacklevel=3)


def _build(tail: DuctedTail, span_model: str, transition: str, coupling: str = "none",
           section_data: str = "neuralfoil") -> BuiltinAero:
    with single_threaded_blas():
        return _build_tables(tail, span_model, transition, coupling, section_data)


def _build_tables(tail: DuctedTail, span_model: str, transition: str, coupling: str = "none",
                  section_data: str = "neuralfoil") -> BuiltinAero:
    from tailglide.aero.panel import solve_elements
    from tailglide.aero.sections_rans import section_data_polar

    c, b = tail.chord_m, tail.span_m
    alpha = np.radians(np.arange(ALPHA_RANGE_DEG[0], ALPHA_RANGE_DEG[1] + 1e-9, ALPHA_STEP_DEG))
    reynolds = np.geomspace(*REYNOLDS_RANGE, N_REYNOLDS)
    contours = tail.element_coordinates_m(PANELS_PER_SIDE)
    qc = tail.quarter_chord_points_m()

    pair = solve_elements(contours, alpha, chords_m=(c, c), moment_points_m=qc)
    iso, a_iso = _isolated_section(contours[0], c)
    alpha0 = -float(iso.cl[0, 0]) / a_iso  # zero-lift angle of the section

    if span_model == "3d":
        from tailglide.aero.vlm import box_wing

        box = box_wing(c, b, tail.gap_m, tail.stagger_m, side_plates=True, near_field=False)
        kappa, k_induced = np.asarray(box.span_factor, dtype=float), float(box.induced_drag_factor)
    else:
        kappa, k_induced = np.ones(2), 0.0

    alpha_eff = alpha0 + kappa[None, :] * pair.cl / a_iso  # (n_alpha, 2)
    # inviscid moment change from the other element: the pair's element moment less the isolated
    # section's at the angle where it carries the same inviscid lift (its moment about c/4 is not
    # constant: -0.011 cl for NACA 0012, the thickness moves the inviscid aerodynamic centre aft)
    alpha_eff_2d = alpha0 + pair.cl / a_iso
    cm_iso_eff = iso.coefficients(alpha_eff_2d.ravel())[2].reshape(alpha_eff_2d.shape)
    cm_interference = kappa[None, :] * (pair.cm - cm_iso_eff)
    polar = section_data_polar(tail.airfoil, transition, section_data)
    n_re, n_a = reynolds.size, alpha.size
    cd_couple = 0.0
    if coupling == "none":
        drag_ratio = _pair_drag_ratio(pair, iso, alpha, alpha_eff_2d, alpha_eff) if transition == "turbulent" else None
    elif coupling == "viscous":  # the interaction's increments replace the drag ratio (below)
        drag_ratio = None
    else:
        alpha_eff, cm_interference, drag_ratio, cd_couple = _coupled(
            contours, qc, c, alpha, reynolds, polar, iso, a_iso, alpha0, kappa, pair, alpha_eff_2d, transition,
            section_data)
    sa, ca = np.sin(alpha), np.cos(alpha)
    lift_dir = np.stack([-sa, ca], axis=-1)  # tail frame (x aft, z up)
    drag_dir = np.stack([ca, sa], axis=-1)
    plate_x = 0.25 * c  # centroid of the side plates, aft of the reference point
    # every Reynolds number at once: axes (Re, alpha, element)
    cl_v, cd_v, cm_v = polar.coefficients(alpha_eff if alpha_eff.ndim == 3 else alpha_eff[None],
                                          reynolds[:, None, None])
    if coupling == "viscous":
        from tailglide.aero.interaction_tables import table_increments

        dcl, dcd, dcm = table_increments(tail, alpha, reynolds, alpha_eff, alpha0,
                                         _stall_angles_rad(tail.airfoil, transition, reynolds, section_data), kappa)
        cl_v, cd_v, cm_v = cl_v + dcl, cd_v + dcd, cm_v + dcm
    lift = cl_v  # on own area S_i = b c = S
    if drag_ratio is not None:  # attached flow only: faded out over 4 deg below the section's stall
        stall = _stall_angles_rad(tail.airfoil, transition, reynolds, section_data)
        fade = np.clip((stall[:, None, None] - np.abs(alpha_eff - alpha0)) / math.radians(4.0), 0.0, 1.0)
        cd_v = cd_v * (1.0 + fade * (drag_ratio - 1.0))
    drag = cd_v + k_induced * lift.sum(axis=2, keepdims=True) * lift + cd_couple  # sums to cd + k CL^2
    moment = cm_v + cm_interference
    el_cm = moment.copy()
    for i in range(2):
        force = lift[:, :, i, None] * lift_dir + drag[:, :, i, None] * drag_dir
        r = qc[i] / c
        moment[:, :, i] += r[1] * force[..., 0] - r[0] * force[..., 1]
    cd_plates = (np.array([side_plate_cd(tail, re) for re in reynolds]) if span_model == "3d"
                 else np.zeros(n_re))[:, None]
    cl_tot = lift.sum(axis=2)
    cd_tot = drag.sum(axis=2) + cd_plates
    # plate friction acts along the airspeed at the plates' centroid (plate_x, 0)
    cm_tot = moment.sum(axis=2) - (plate_x / c) * cd_plates * sa
    el_cl, el_cd = lift, drag
    table = AeroTable(
        alpha, np.log10(reynolds), cl_tot, cd_tot, cm_tot, 0.0, tail.reference_area_m2, c,
        moment_reference_m=np.zeros(2),
        source=f"built-in ({span_model}, {options_note(transition, coupling, section_data)}NACA {tail.airfoil}, "
               f"L1 = {tail.gap_chords:.4g} c, L2 = {tail.stagger_chords:.4g} c)",
    )
    return BuiltinAero(tail, span_model, table, kappa, el_cl, el_cd, np.broadcast_to(alpha_eff, (n_re, n_a, 2)).copy(),
                       transition, coupling, el_cm, section_data)


def _coupled(contours, qc, c, alpha, reynolds, polar, iso, a_iso, alpha0, kappa, pair, alpha_eff_2d, transition,
             section_data="neuralfoil"):
    """Effective angles (n_re, n_alpha, 2), interference moment, drag ratio and the elements'
    streamwise pressure forces (the pair's couple; they sum to zero) of the coupled pair
    (:mod:`tailglide.aero.coupling`)."""
    from tailglide.aero.coupling import coupled_pair
    from tailglide.aero.panel import solve_kutta_modes

    forms = solve_kutta_modes(contours, chords_m=(c, c), moment_points_m=qc)
    state = coupled_pair(forms, (c, c), alpha, lambda a, j: polar.coefficients(a, reynolds[j][:, None])[0],
                         a_iso, alpha0, kappa, _stall_angles_rad(polar.airfoil, transition, reynolds, section_data))
    eq = alpha0 + state.cl_equivalent / a_iso  # the isolated section's angle for the same 2-D lift
    cm_iso_eq = iso.coefficients(eq.ravel())[2].reshape(eq.shape)
    cm_interference = kappa * (state.cm_equivalent - cm_iso_eq)
    drag_ratio = None
    if transition == "turbulent":
        from tailglide.aero.viscous import pair_drag_ratio

        ratio = pair_drag_ratio(pair, iso, alpha, alpha_eff_2d)
        drag_ratio = np.empty_like(eq)
        for i in range(2):  # the inviscid pair's ratio at the same equivalent angle
            drag_ratio[..., i] = np.interp(eq[..., i], alpha_eff_2d[:, i], ratio[:, i])
    return state.alpha_eff_rad, cm_interference, drag_ratio, float(np.prod(kappa)) * state.cd_pressure


def _isolated_section(upper_contour: np.ndarray, chord_m: float):
    """The isolated section's panel solution at alpha = 0 (moment about its quarter chord) and its
    inviscid lift slope [1/rad] (:func:`~tailglide.aero.panel.isolated_lift_slope_per_rad`'s
    formula on the same solution: the force forms do not depend on the moment point, so one solve
    serves both).

    The section is the upper element's contour moved to put its trailing edge at (c, 0), so its
    coordinates (hence the tables, to the last bits) are those of the model before; one solution
    per airfoil would move the coordinates by rounding and the flights by ~6e-12 relative."""
    from tailglide.aero.panel import solve_elements

    c = chord_m
    contour = upper_contour - upper_contour[0] + np.array([c, 0.0])

    iso = solve_elements([contour], np.array([0.0]), chords_m=(c,),
                         moment_points_m=[contour[0] - np.array([0.75 * c, 0.0])])
    qx, qz = iso.force_forms_m[0]
    # cl = (-sin a Fx + cos a Fz) / c  ->  d/da at a = 0: (dFz/da - Fx) / c
    return iso, float((2.0 * qz[0, 1] - qx[0, 0]) / iso.chords_m[0])


def _stall_angles_rad(airfoil: str, transition: str, reynolds: np.ndarray,
                      section_data: str = "neuralfoil") -> np.ndarray:
    """The section's stall angle at each of the table's Reynolds numbers [rad] (the same for every
    shape of one airfoil: kept)."""
    return np.array(_stall_angles_cached(airfoil, transition, tuple(float(re) for re in reynolds), section_data))


@lru_cache(maxsize=8)
def _stall_angles_cached(airfoil: str, transition: str, reynolds: tuple, section_data: str = "neuralfoil") -> tuple:
    from tailglide.aero.sections_rans import section_data_polar

    polar = section_data_polar(airfoil, transition, section_data)
    return tuple(polar.alpha_stall_rad(re) for re in reynolds)


def _pair_drag_ratio(pair, iso, alpha, alpha_eff_2d, alpha_eff) -> np.ndarray:
    """Profile-drag ratio of each element, pair to isolated section at the same inviscid lift
    (:mod:`tailglide.aero.viscous`), at each element's effective angle ``alpha_eff`` (n_alpha, 2):
    in 3-D that of the 2-D pair at the angle with the same effective angle."""
    from tailglide.aero.viscous import pair_drag_ratio

    ratio = pair_drag_ratio(pair, iso, alpha, alpha_eff_2d)
    return np.column_stack([np.interp(alpha_eff[:, i], alpha_eff_2d[:, i], ratio[:, i]) for i in range(2)])


def side_plate_cd(tail: DuctedTail, reynolds: float) -> float:
    """Skin-friction drag of the two side plates (both faces) on S = b c: turbulent flat plate,
    Cf = 0.074 Re^-0.2 (Prandtl's 1/5-power law), Re on the chord."""
    return 4.0 * tail.side_plate_area_m2() * 0.074 * float(reynolds) ** -0.2 / tail.reference_area_m2


def pitch_damping_per_rad(aero: BuiltinAero, cg_m, reynolds: float) -> float:
    """Pitch damping dCm/d(q c / 2V) about the cg ``(x, z)`` of the tail frame [1/rad].

    Quasi-steady thin-airfoil theory per element (its lift slope ``a_i`` taken from the model at
    ``reynolds`` near alpha = 0, including the span factor): a pitch rate q changes the element's
    angle at its three-quarter-chord point by q d34 / V and its lift acts at the quarter chord,
    d14 aft of the cg; the element's own rotation adds -pi/4 (a_i / 2 pi) about its quarter chord:

        Cm_q = sum_i [ -2 a_i (d34_i / c) (d14_i / c) - (pi / 4) a_i / (2 pi) ]

    The change of local airspeed from the elements' heights above the cg is second order and
    neglected.
    """
    return pitch_damping_from_slopes(aero.tail, element_lift_slopes_per_rad(aero, reynolds), cg_m)


def element_lift_slopes_per_rad(aero: BuiltinAero, reynolds: float) -> np.ndarray:
    """Each element's lift slope dC_L,i/dalpha (on S) over +-2 deg around alpha = 0 at
    ``reynolds`` (log-linear between the table's Reynolds numbers) [1/rad], shape (2,)."""
    alpha = aero.table.alpha_rad
    logre = np.log10(reynolds)
    j = int(np.clip(np.searchsorted(aero.table.log10_reynolds, logre), 1, aero.table.log10_reynolds.size - 1))
    w = (logre - aero.table.log10_reynolds[j - 1]) / (aero.table.log10_reynolds[j] - aero.table.log10_reynolds[j - 1])
    w = float(np.clip(w, 0.0, 1.0))
    cl = (1 - w) * aero.element_cl[j - 1] + w * aero.element_cl[j]  # (n_alpha, 2)
    win = math.radians(2.0)
    return np.array([(np.interp(win, alpha, cl[:, i]) - np.interp(-win, alpha, cl[:, i])) / (2 * win)
                     for i in range(2)])


def split_lift_slope(tail: DuctedTail, normal_slope_per_rad: float, moment_slope_per_rad: float,
                     moment_reference_x_m: float = 0.0) -> np.ndarray:
    """Each element's lift slope [1/rad], shape (2,), from the totals alone: the normal-force
    slope A = a_1 + a_2 and the moment slope dCm/dalpha about ``moment_reference_x_m``, taking
    each element's lift at its quarter chord x_i (thin-airfoil theory), so that
    a_1 x_1 + a_2 x_2 = x_ref A - c dCm/dalpha. Unstaggered (x_1 = x_2): half each, which is all
    the pitch damping needs then. Each share is clipped to [0, A]."""
    x = tail.quarter_chord_points_m()[:, 0]
    total = float(normal_slope_per_rad)
    if abs(x[0] - x[1]) < 1e-6 * tail.chord_m:
        return np.full(2, 0.5 * total)
    first = (moment_reference_x_m * total - tail.chord_m * float(moment_slope_per_rad) - total * x[1]) / (x[0] - x[1])
    first = float(np.clip(first, min(0.0, total), max(0.0, total)))
    return np.array([first, total - first])


def pitch_damping_from_slopes(tail: DuctedTail, slopes_per_rad, cg_m) -> float:
    """Cm_q about the cg of :func:`pitch_damping_per_rad` from the elements' lift slopes [1/rad]."""
    slopes = np.asarray(slopes_per_rad, dtype=float)
    c = tail.chord_m
    x_cg = float(cg_m[0])
    d14 = tail.quarter_chord_points_m()[:, 0] - x_cg
    d34 = d14 + 0.5 * c
    return float(np.sum(-2.0 * slopes * (d34 / c) * (d14 / c) - 0.125 * slopes))


# -- disk cache ----------------------------------------------------------------------------------
def _cache_dir() -> Path:
    root = os.environ.get("TAILGLIDE_CACHE_DIR")
    base = Path(root) if root else Path.home() / ".cache" / "tailglide"
    path = base / "aero"
    path.mkdir(parents=True, exist_ok=True)
    return path


def _cache_key(tail: DuctedTail, span_model: str, transition: str, coupling: str = "none",
               section_data: str = "neuralfoil") -> str:
    from tailglide.aero import sections, sections_rans

    data_file = sections.DATA_FILES[transition]
    stamp = data_file.stat().st_mtime_ns if data_file.exists() else 0
    extra = ([] if section_data == "neuralfoil" else
             [section_data, sections_rans.VERSION, sections_rans.DATA_FILE.stat().st_mtime_ns])
    key = json.dumps([MODEL_VERSION, source_digest(), tail.airfoil, tail.chord_m, tail.span_m, tail.gap_m,
                      tail.stagger_m, span_model, transition, *([coupling] if coupling != "none" else []), *extra,
                      ALPHA_RANGE_DEG, ALPHA_STEP_DEG, REYNOLDS_RANGE, N_REYNOLDS, PANELS_PER_SIDE, stamp])
    return hashlib.sha256(key.encode()).hexdigest()[:24]


def source_digest() -> str:
    """SHA-256 (hex) over the sources the model is built from: the files of ``tailglide.aero`` and
    ``tailglide.geometry``. In the cache key, so that a table written by other code is never served,
    not even one that differs by rounding only (an edit that left MODEL_VERSION alone once gave
    tables 7e-15 apart, and a Monte Carlo worker reading the disk cache then flew other bits than the
    process that had built its table)."""
    files = sorted((*_PACKAGE.joinpath("aero").glob("*.py"), *_PACKAGE.joinpath("geometry").glob("*.py")))
    return _digest(tuple((str(f), f.stat().st_mtime_ns, f.stat().st_size) for f in files))


@lru_cache(maxsize=8)
def _digest(files: tuple) -> str:  # keyed on (path, mtime, size): an edit while a process runs is seen
    digest = hashlib.sha256()
    for name, _, _ in files:
        digest.update(Path(name).name.encode())
        digest.update(Path(name).read_bytes())
    return digest.hexdigest()


def _to_npz(aero: BuiltinAero, path: Path) -> None:
    import io

    from tailglide.io import save_bytes

    t = aero.table
    buf = io.BytesIO()
    np.savez(buf, alpha=t.alpha_rad, logre=t.log10_reynolds, cl=t.cl, cd=t.cd, cm=t.cm,
             kappa=aero.span_factor, el_cl=aero.element_cl, el_cd=aero.element_cd,
             el_alpha=aero.element_alpha_eff_rad, el_cm=aero.element_cm, source=np.array(t.source))
    save_bytes(path, buf.getbuffer())


def _from_npz(tail: DuctedTail, span_model: str, transition: str, path: Path, coupling: str = "none",
              section_data: str = "neuralfoil") -> BuiltinAero:
    with np.load(path, allow_pickle=False) as z:
        table = AeroTable(z["alpha"], z["logre"], z["cl"], z["cd"], z["cm"], 0.0, tail.reference_area_m2,
                          tail.chord_m, moment_reference_m=np.zeros(2), source=str(z["source"]))
        return BuiltinAero(tail, span_model, table, z["kappa"], z["el_cl"], z["el_cd"], z["el_alpha"], transition,
                           coupling, z["el_cm"], section_data)

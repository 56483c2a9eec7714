"""The built-in model's settings: the allowed values, their check and their description.

The settings are those of :func:`tailglide.aero.builtin.builtin_aero` and of ``[aero]`` in a
scenario (``Aero.builtin_options``): ``span_model``, ``transition``, ``coupling`` and
``section_data``. Callers that check or name them before any table is built (a design of
experiments, the optimisation summary, the GUI preview, ``tailglide cfd mfk``) use this module.
"""

from __future__ import annotations

#: Span models of the built-in model: the finite duct (vortex lattice) or sections per unit span.
SPAN_MODELS = ("3d", "2d")


def check_options(span_model: str = "3d", transition: str = "free", coupling: str = "none",
                  section_data: str = "neuralfoil") -> None:
    """Refuse a setting of the built-in model outside the allowed ones (ValueError naming it)."""
    from tailglide.aero.coupling import COUPLINGS
    from tailglide.aero.sections import TRANSITIONS
    from tailglide.aero.sections_rans import check_setting

    if span_model not in SPAN_MODELS:
        raise ValueError(f"span_model = {span_model!r}: allowed: {', '.join(SPAN_MODELS)}")
    if transition not in TRANSITIONS:
        raise ValueError(f"transition = {transition!r}: allowed: {', '.join(TRANSITIONS)}")
    if coupling not in COUPLINGS:
        raise ValueError(f"coupling = {coupling!r}: allowed: {', '.join(COUPLINGS)}")
    if coupling == "viscous" and transition != "turbulent":
        raise ValueError(f"coupling = 'viscous' with transition = {transition!r}: the interaction's boundary layers "
                         "are fully turbulent; allowed: transition = 'turbulent'")
    check_setting(section_data, transition)


def _notes(transition: str, coupling: str, section_data: str) -> list[str]:
    """The settings that differ from the defaults, in words."""
    return [note for note, default in ((f"{transition} transition", transition == "free"),
                                       (f"{coupling} coupling", coupling == "none"),
                                       (f"{section_data} sections", section_data == "neuralfoil")) if not default]


def options_note(transition: str = "free", coupling: str = "none", section_data: str = "neuralfoil") -> str:
    """The settings that differ from the defaults, each followed by ", " (e.g. "turbulent
    transition, circulation coupling, "; "" for the defaults)."""
    return "".join(f"{note}, " for note in _notes(transition, coupling, section_data))


def describe_options(span_model: str = "3d", transition: str = "free", coupling: str = "none",
                     section_data: str = "neuralfoil") -> str:
    """The span model and the settings that differ from the defaults: "3d", "2d, turbulent transition"."""
    return ", ".join([span_model, *_notes(transition, coupling, section_data)])

"""What a run would check before it flies, done while the user edits (no Qt): the flight's own
set-up (:func:`tailglide.flight.setup.prepare`: the aerodynamic data, the neutral point, the step),
its messages put in the user's words and at the fields they concern, and the values the model
computes for the keys left "auto"."""

from __future__ import annotations

import re

from tailglide.config.scenario import Scenario
from tailglide.errors import TailglideError

#: The loader's message for a reference value the caller must pass (a CSV carries none).
_NOT_GIVEN = re.compile(r"^(?P<file>.*): (?P<key>\w+) is not given and the file has no \w+ attribute")
#: What the loader's keyword arguments are in the window.
_FIELD_OF = {"cmq_per_rad": ("aero.cmq_per_rad", "Cm_q", "the pitch damping dCm/d(q c/2V) about the cg, "
                             "in 1/rad, -10000 to 0")}


def in_user_words(message: str) -> tuple[str, list[str]]:
    """The message a run's set-up raised, as the window says it, and the fields it concerns
    (besides the ones it names). The loader's "cmq_per_rad is not given ...; allowed: pass
    cmq_per_rad=..." becomes what to do in the form."""
    m = _NOT_GIVEN.match(message)
    if m and m["key"] in _FIELD_OF:
        key, label, what = _FIELD_OF[m["key"]]
        return (f"{m['file']}: the table has no {label} (a CSV file cannot carry it); tick \"set\" at {label} "
                f"and give {what}, or use a NetCDF table with a {m['key']} attribute"), [key, "aero.table"]
    return message, []


def keys_named(message: str, editors) -> list[str]:
    """The form's dotted keys a message names (``solver.dt_s = 0.5 s: ...``, ``give mass.cg_x_m``)."""
    return [key for key in editors if "." in key and re.search(rf"(?<![\w.]){re.escape(key)}(?![\w])", message)]


def automatic_values(setup) -> dict[str, float]:
    """The values a flight uses for the keys the scenario leaves out: step, end time, I_y, cg x,
    Cm_q (of a :class:`tailglide.flight.setup.FlightSetup`)."""
    sc = setup.scenario
    return {"solver.dt_s": setup.dt_s, "solver.t_end_s": sc.t_end_s, "mass.iy_kg_m2": setup.iy_kg_m2,
            "mass.cg_x_m": setup.cg_m[0], "aero.cmq_per_rad": setup.table.cmq_per_rad}


def check_flight(scenario: Scenario) -> tuple[str, list[str], dict[str, float]]:
    """Run the flight's set-up as a run would: ``("", [], automatic values)`` when it would fly,
    else ``(message in the user's words, fields it concerns, {})``."""
    from tailglide.flight.setup import prepare

    try:
        setup = prepare(scenario)
    except TailglideError as exc:
        message, keys = in_user_words(str(exc))
        return message, keys, {}
    return "", [], automatic_values(setup)

"""The stability report (:func:`tailglide.studies.stability.stability_report`, as its
``to_dict()``) as table rows and as CSV, without Qt. The modes are found generically: every
entry of the report that has eigenvalues is a mode (the short period and the phugoid today, the
lateral modes of a 6-DOF report when it lists them), wherever the report puts it."""

from __future__ import annotations

import csv
import io
import math

#: Trim quantities: report key -> (label, unit, format). Keys not listed are shown by name.
TRIM_ROWS = {
    "alpha_deg": ("trim angle of attack α", "deg", ".3f"), "speed_m_s": ("trim speed", "m/s", ".2f"),
    "flight_path_deg": ("glide angle (flight path; -90 is a vertical dive)", "deg", ".2f"),
    "pitch_deg": ("pitch angle", "deg", ".2f"), "cl": ("CL", "", ".4f"), "cd": ("CD", "", ".4f"),
    "lift_to_drag": ("L/D", "", ".3f"), "cm_alpha_per_rad": ("dCm/dα about the cg", "1/rad", ".4f"),
    "cn_alpha_per_rad": ("dCN/dα", "1/rad", ".4f"), "static_margin_c": ("static margin", "c", ".4f"),
    "neutral_point_x_m": ("neutral point x", "m", ".4f"), "residual": ("trim residual", "", ".2e"),
}
#: Mode quantities: key -> (column header, format); eigenvalues and flags are added around them.
MODE_COLUMNS = {
    "natural_frequency_rad_s": ("natural frequency [rad/s]", ".4g"), "damping_ratio": ("damping ratio", ".4f"),
    "period_s": ("period [s]", ".4g"), "time_to_half_s": ("time to half [s]", ".4g"),
    "time_to_double_s": ("time to double [s]", ".4g"),
}


def number(value, fmt: str = ".4g") -> str:
    """``value`` formatted; "-" for None, NaN or infinite (JSON has none of them); a rounded
    negative zero as 0."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    text = format(value, fmt)
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def _is_mode(value) -> bool:
    return isinstance(value, dict) and isinstance(value.get("eigenvalues"), list) and bool(value["eigenvalues"])


def find_modes(report: dict) -> list[dict]:
    """Every mode of the report (an entry with eigenvalues), in the report's order, each once
    (by name); a mode without a name is named by its key."""
    found: dict[str, dict] = {}

    def walk(value, key: str) -> None:
        if _is_mode(value):
            found.setdefault(str(value.get("name") or key.replace("_", " ")), value)
        elif isinstance(value, dict):
            for k, v in value.items():
                if k != "jacobian":
                    walk(v, k)
        elif isinstance(value, list):
            for i, v in enumerate(value):
                walk(v, f"{key} {i + 1}")

    walk(report, "")
    return [{**mode, "name": name} for name, mode in found.items()]


def eigenvalues(mode: dict) -> list[complex]:
    """A mode's eigenvalues [1/s] as complex numbers (the report writes ``[re, im]``)."""
    out = []
    for e in mode["eigenvalues"]:
        re_, im = (e if isinstance(e, (list, tuple)) else (e, 0.0))
        out.append(complex(math.nan if re_ is None else re_, math.nan if im is None else im))
    return out


def mode_stable(mode: dict) -> bool:
    return all(e.real < 0 for e in eigenvalues(mode))


def mode_rows(report: dict) -> list[dict]:
    """One row per mode: name, eigenvalues, kind, the quantities of :data:`MODE_COLUMNS` and any
    other number the mode gives, stable."""
    rows = []
    for mode in find_modes(report):
        roots = ", ".join(f"{number(e.real)}{'+' if e.imag >= 0 else '-'}{number(abs(e.imag))}j"
                          for e in eigenvalues(mode))
        row = {"mode": mode["name"], "eigenvalues [1/s]": roots,
               "kind": "oscillatory" if mode.get("oscillatory") else "real roots"}
        row.update({header: number(mode.get(key), fmt) for key, (header, fmt) in MODE_COLUMNS.items()})
        row.update({key.replace("_", " "): number(v) for key, v in mode.items()
                    if key not in MODE_COLUMNS and key not in ("name", "eigenvalues", "oscillatory")
                    and isinstance(v, (int, float)) and not isinstance(v, bool)})
        row["stable"] = "yes" if mode_stable(mode) else "NO"
        rows.append(row)
    return rows


def statically_stable(report: dict) -> bool | None:
    """Whether the trim shown is statically stable (None without a trim)."""
    trim = report.get("trim")
    if trim is None:
        return None
    alpha = trim.get("alpha_deg")
    flags = [s for a, s in report.get("all_trims_deg", []) if a is not None and alpha is not None
             and abs(a - alpha) < 1e-6]
    if flags:
        return bool(flags[0])
    margin = trim.get("static_margin_c")
    return bool(margin is not None and margin > 0)


def trim_rows(report: dict) -> list[dict]:
    """The trim point: quantity, value, unit (an empty list without a trim)."""
    trim = report.get("trim")
    if trim is None:
        return []
    rows = []
    for key, value in trim.items():
        label, unit, fmt = TRIM_ROWS.get(key, (key.replace("_", " "), "", ".4g"))
        rows.append({"quantity": label, "value": number(value, fmt), "unit": unit})
    stable = statically_stable(report)
    rows.append({"quantity": "statically stable", "value": "yes" if stable else "NO", "unit": ""})
    return rows


def lateral_rows(report: dict) -> list[dict]:
    """The lateral-directional derivatives (and any other number the ``lateral`` entry gives)."""
    lateral = report.get("lateral") or {}
    return [{"derivative": key, "value": number(value, "+.4f")} for key, value in lateral.items()
            if isinstance(value, (int, float)) and not isinstance(value, bool)]


def csv_text(report: dict) -> str:
    """The report as CSV, one number a line: ``part,name,quantity,value,unit`` (the trim, each
    mode with its eigenvalues' real and imaginary parts, the lateral derivatives, the set-up)."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["part", "name", "quantity", "value", "unit"])
    for key in ("scenario_name", "altitude_m", "iy_kg_m2", "reason"):
        if key in report:
            w.writerow(["scenario", "", key, _plain(report[key]), "m" if key == "altitude_m" else
                        "kg m^2" if key == "iy_kg_m2" else ""])
    for axis, value in zip(("x", "z"), report.get("cg_m") or ()):
        w.writerow(["scenario", "", f"cg_{axis}_m", _plain(value), "m"])
    for key, value in (report.get("trim") or {}).items():
        w.writerow(["trim", "", key, _plain(value), TRIM_ROWS.get(key, ("", "", ""))[1]])
    for mode in find_modes(report):
        for i, e in enumerate(eigenvalues(mode)):
            w.writerow(["mode", mode["name"], f"eigenvalue_{i + 1}_real", _plain(e.real), "1/s"])
            w.writerow(["mode", mode["name"], f"eigenvalue_{i + 1}_imag", _plain(e.imag), "rad/s"])
        for key, value in mode.items():
            if key not in ("name", "eigenvalues"):
                w.writerow(["mode", mode["name"], key, _plain(value), _unit(key)])
    for key, value in (report.get("lateral") or {}).items():
        w.writerow(["lateral", "", key, _plain(value), "deg" if key.endswith("_deg") else ""])
    return out.getvalue()


def _plain(value) -> str:
    """A value as CSV text: numbers in full (repr), None/NaN as empty."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    return repr(float(value)) if isinstance(value, float) else str(value)


def _unit(key: str) -> str:
    for suffix, unit in (("_rad_s", "rad/s"), ("_s", "s")):
        if key.endswith(suffix):
            return unit
    return ""

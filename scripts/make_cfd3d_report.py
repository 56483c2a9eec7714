"""Turn the 3-D runs (``run_study.sh``: mesh study + 3-D polars) into the shipped data and figures.

    python scripts/make_cfd3d_report.py --runs /work/runs/cfd3d [--out docs]

Reads ``RUNS/study/<level>/summary.json`` (the mesh study of ``tailglide cfd mesh-study
--dimension 3``) and the 3-D polars ``RUNS/polar_<shape>_<level>/`` (``tailglide cfd run
--dimension 3``) that exist; writes

* ``OUT/data/cfd3d/mesh_levels.csv``, ``mesh_study.csv``, ``mesh_study_gci.json`` (the study's
  ``--summary``: cells, checkMesh, layers, y+, s/iteration, wall time per level; Richardson/GCI
  beside the paper's Table 4, when all three levels converged);
* ``OUT/data/cfd3d/polar_<shape>_<level>.csv`` (every point, per element) and
  ``..._table.csv`` (the flyable table, ``[aero] source = "table"``);
* ``OUT/cfd3d_fields_<shape>_<level>_<alpha>deg.png`` (the paper's Figures 12-13: |U| at mid-span
  and near the plate, the cross-flow plane, the wall pressure) for 8 deg of the finest converged
  study level and every polar point;
* ``OUT/cfd3d_vs_builtin.png``: CL, CD, Cm against alpha of the 3-D RANS polars beside the
  built-in model (span_model 3d and 2d) and the shipped 2-D RANS polars, and prints the table;
* ``OUT/data/cfd3d/polar_baseline_<level>_mirrored_table.csv`` and the baseline flown on it and
  on the built-in model (range and height at T_b, printed); the paper's optimum flown likewise on
  its finest 3-D polar (no mirror: the staggered pair is not symmetric);
* ``OUT/data/cfd3d/polar_<shape>_<level>_<alpha>deg_history.csv``: the force history of a point
  that did not converge (so that what it did is on record);
* ``OUT/data/cfd3d/sideslip_<shape>_<level>.csv`` and ``..._derivatives.csv`` from the full model
  in sideslip (``RUNS/sideslip_<shape>_<level>/``, ``tailglide cfd run --dimension 3 --beta``),
  the derivatives beside the vortex lattice's about the same point.
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
from pathlib import Path

import numpy as np

from tailglide.aero.builtin import builtin_aero
from tailglide.cfd.study3d import STUDY_LEVELS, summarize_study3d
from tailglide.geometry import DuctedTail
from tailglide.io import save_figure

ROOT = Path(__file__).resolve().parents[1]
PAPER = {"CL": 0.7596, "CD": 0.0384}  # Table 4, medium mesh, alpha = 8 deg (3-D Fluent on S = b c)


def _fields(case: Path, png: Path, summary: dict, alpha: float) -> None:
    from tailglide.plots.cfd3d import fields_figure

    tail = DuctedTail(**summary["geometry"]["tail"])
    title = f"3-D RANS, alpha = {alpha:g} deg, L1 = {tail.gap_chords:.3g} c, L2 = {tail.stagger_chords:.3g} c"
    fields_figure(case, png, tail, speed_m_s=float(summary["freestream"]["speed_m_s"]), alpha_deg=alpha, title=title)
    print(f"wrote {png}")


def _converged(summary: dict) -> list[dict]:
    return sorted((p for p in summary["points"] if p["status"] == "converged"), key=lambda p: p["alpha_deg"])


def study(runs: Path, out: Path) -> None:
    root = runs / "study"
    if not root.is_dir():
        print(f"{root}: no study")
        return
    result = summarize_study3d(root, data_dir=out / "data" / "cfd3d")
    for row in result["levels"]:
        print(", ".join(f"{k} {v:.5g}" if isinstance(v, float) else f"{k} {v}" for k, v in row.items()))
    for row in result["rows"]:
        print(" | ".join(row))
    done = [lvl for lvl in STUDY_LEVELS if (root / lvl / "summary.json").is_file()]
    for lvl in reversed(done):
        summary = json.loads((root / lvl / "summary.json").read_text())
        points = _converged(summary)
        if points:
            _fields(Path(points[0]["case_dir"]), out / f"cfd3d_fields_study_{lvl}_8deg.png", summary, 8.0)
            break


def polars(runs: Path, out: Path) -> dict:
    found = {}
    for d in sorted(runs.glob("polar_*")):
        path = d / "summary.json"
        if not path.is_file():
            continue
        summary = json.loads(path.read_text())
        name = d.name.removeprefix("polar_")
        dest = out / "data" / "cfd3d"
        dest.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(d / "points.csv", dest / f"polar_{name}.csv")
        shutil.copyfile(d / "table.csv", dest / f"polar_{name}_table.csv")
        print(f"wrote {dest / f'polar_{name}.csv'}, {dest / f'polar_{name}_table.csv'}")
        for p in _converged(summary):
            _fields(Path(p["case_dir"]), out / f"cfd3d_fields_{name}_{p['alpha_deg']:g}deg.png", summary,
                    float(p["alpha_deg"]))
        found[name] = summary
    return found


def _rows(path: Path) -> dict:
    with open(path) as fh:
        rows = [r for r in csv.DictReader(fh) if r["status"] == "converged"]
    return {k: np.array([float(r[k]) for r in rows]) for k in ("alpha_deg", "CL", "CD", "Cm")} if rows else {}


def comparison(found: dict, out: Path) -> None:
    if not found:
        print("no 3-D polar yet: no comparison figure")
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, len(found), figsize=(5.5 * len(found), 10), sharex=True, squeeze=False)
    for col, (name, summary) in enumerate(found.items()):
        tail = DuctedTail(**summary["geometry"]["tail"])
        p3 = _converged(summary)
        if not p3:
            continue
        a3 = np.array([p["alpha_deg"] for p in p3])
        re = float(p3[0]["reynolds"])
        fine = np.radians(np.linspace(a3.min(), a3.max(), 41))
        built = {m: builtin_aero(tail, span_model=m).table.coefficients(fine, np.full(fine.size, re))
                 for m in ("3d", "2d")}
        shape = "baseline" if abs(tail.stagger_m) < 1e-9 else "optimum"
        rans2d = _rows(ROOT / "docs" / "data" / f"cfd_polar_{shape}.csv")
        for row, key in enumerate(("CL", "CD", "Cm")):
            ax = axes[row, col]
            ax.plot(a3, [p[key] for p in p3], "o-", color="C3", label="3-D RANS (this study), whole tail")
            ax.plot(np.degrees(fine), built["3d"][row], "--", color="C2", label="built-in, span_model 3d")
            ax.plot(np.degrees(fine), built["2d"][row], "-", color="C1", label="built-in, span_model 2d")
            if rans2d:
                ax.plot(rans2d["alpha_deg"], rans2d[key], "s", mfc="none", color="C0", label="2-D RANS, per unit span")
            if shape == "baseline" and key in PAPER:
                ax.plot([8.0], [PAPER[key]], "*", ms=14, color="k", label="paper, 3-D Fluent (Table 4)")
            ax.set_ylabel(f"{key} on S = b c")
            ax.grid(alpha=0.3)
        axes[0, col].set_title(f"{name}: L1 = {tail.gap_chords:.3g} c, L2 = {tail.stagger_chords:.3g} c")
        axes[-1, col].set_xlabel("alpha [deg]")
        for p in p3:
            i = int(np.argmin(np.abs(np.degrees(fine) - p["alpha_deg"])))
            print(f"{name} alpha {p['alpha_deg']:g}: 3-D RANS CL {p['CL']:.4f} CD {p['CD']:.4f} Cm {p['Cm']:.4f}; "
                  f"built-in 3d CL {built['3d'][0][i]:.4f} CD {built['3d'][1][i]:.4f}; "
                  f"2d CL {built['2d'][0][i]:.4f} CD {built['2d'][1][i]:.4f}")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    path = save_figure(fig, out / "cfd3d_vs_builtin.png", dpi=110)
    plt.close(fig)
    print(f"wrote {path}")


def mirrored_table(points: Path, dest: Path) -> Path:
    """The symmetric baseline's table over -alpha..alpha from its converged points at alpha >= 0:
    CL and Cm odd, CD even in alpha (exact for a symmetric section pair without stagger)."""
    r = _rows(points)
    keep = r["alpha_deg"] > 0
    alpha = np.concatenate([-r["alpha_deg"][keep][::-1], r["alpha_deg"]])
    cl = np.concatenate([-r["CL"][keep][::-1], r["CL"]])
    cd = np.concatenate([r["CD"][keep][::-1], r["CD"]])
    cm = np.concatenate([-r["Cm"][keep][::-1], r["Cm"]])
    lines = ["# 3-D RANS of the baseline duct (whole tail on S = b c, Cm about the reference point), mirrored to",
             "# negative angles by symmetry (CL, Cm odd; CD even); from " + points.name, "alpha_deg,CL,CD,Cm"]
    lines += [",".join(repr(float(v)) for v in row) for row in zip(alpha, cl, cd, cm)]
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_text("\n".join(lines) + "\n")
    return dest


def fly_baseline(out: Path, found: dict) -> None:
    """The paper's baseline (examples/paper_baseline.toml) flown on the 3-D RANS table and on the
    built-in model in 3-D and 2-D: range and height at the crossing time T_b. The table flight uses
    the built-in 3-D model's pitch damping (steady RANS gives none), so only the static
    coefficients differ."""
    import tailglide
    from tailglide.flight.setup import resolve_aero

    name = next((n for n in found if n.startswith("baseline")), None)
    if name is None:
        print("no 3-D baseline polar: no flight")
        return
    table = mirrored_table(out / "data" / "cfd3d" / f"polar_{name}.csv",
                           out / "data" / "cfd3d" / f"polar_{name}_mirrored_table.csv")
    sc = tailglide.load_scenario(ROOT / "examples" / "paper_baseline.toml")
    cmq = resolve_aero(sc.replace(aero={"span_model": "3d"}))[0].cmq_per_rad
    runs = {"3-D RANS table": sc.replace(aero={"source": "table", "table": str(table.resolve()), "cmq_per_rad": cmq}),
            "built-in 3d": sc.replace(aero={"span_model": "3d"}), "built-in 2d": sc.replace(aero={"span_model": "2d"})}
    for label, scenario in runs.items():
        a = tailglide.simulate(scenario).attrs
        print(f"baseline flown on {label}: range {a['range_at_crossing_m']:.1f} m, height "
              f"{a['height_at_crossing_m']:.1f} m at T_b = {a['crossing_time_s']:.3f} s (Cm_q {cmq:.4g} /rad)")


def histories(runs: Path, out: Path) -> None:
    """The coefficient history of every polar case that has one but no converged result."""
    from tailglide.cfd.results import last_residuals, read_coefficients

    for case in sorted(runs.glob("polar_*/alpha_*")):
        result = case / "result.json"
        if result.is_file() and json.loads(result.read_text()).get("status") == "converged":
            continue
        hist = read_coefficients(case, "coeffs_total")
        if hist is None or not len(hist["iteration"]):
            continue
        alpha = float(case.name.removeprefix("alpha_"))
        dest = out / "data" / "cfd3d" / f"{case.parent.name}_{alpha:g}deg_history.csv"
        res = last_residuals(case / "log.simpleFoam")
        lines = [f"# {case.parent.name}, alpha = {alpha:g} deg: not converged; force coefficients (whole tail on "
                 "S = b c) per iteration",
                 "# initial residuals at the last iteration: " + ", ".join(f"{k} {v:.3g}" for k, v in res.items()),
                 "iteration,CL,CD,Cm"]
        lines += [f"{int(i)},{cl:.6g},{cd:.6g},{cm:.6g}" for i, cl, cd, cm in
                  zip(hist["iteration"], hist["Cl"], hist["Cd"], hist["CmPitch"])]
        dest.write_text("\n".join(lines) + "\n")
        last = slice(-1000, None)
        print(f"wrote {dest}: {len(hist['iteration'])} iterations; last 1000: CL {hist['Cl'][last].mean():.4f} "
              f"({hist['Cl'][last].min():.4f} to {hist['Cl'][last].max():.4f}), CD {hist['Cd'][last].mean():.4f} "
              f"({hist['Cd'][last].min():.4f} to {hist['Cd'][last].max():.4f})")


def fly_optimum(out: Path, found: dict) -> None:
    """The paper's optimum (the baseline scenario with L1 = 0.389 c, L2 = -0.848 c) flown on its
    finest 3-D RANS table (0..8 deg; a flight beyond is clamped, the largest |alpha| is printed)
    and on the built-in model in 3-D and 2-D, the built-in 3-D model's pitch damping for the table."""
    import tailglide
    from tailglide.flight.setup import resolve_aero

    name = next((f"optimum_{lvl}" for lvl in ("fine", "medium", "coarse") if f"optimum_{lvl}" in found), None)
    if name is None:
        print("no 3-D optimum polar: no flight")
        return
    table = out / "data" / "cfd3d" / f"polar_{name}_table.csv"
    sc = tailglide.load_scenario(ROOT / "examples" / "paper_baseline.toml").replace(
        shape={"l1_c": 0.389, "l2_c": -0.848})
    cmq = resolve_aero(sc.replace(aero={"span_model": "3d"}))[0].cmq_per_rad
    runs = {"3-D RANS table": sc.replace(aero={"source": "table", "table": str(table.resolve()), "cmq_per_rad": cmq}),
            "built-in 3d": sc.replace(aero={"span_model": "3d"}), "built-in 2d": sc.replace(aero={"span_model": "2d"})}
    for label, scenario in runs.items():
        ds = tailglide.simulate(scenario)
        a = ds.attrs
        print(f"optimum ({name}) flown on {label}: range {a['range_at_crossing_m']:.1f} m, height "
              f"{a['height_at_crossing_m']:.1f} m at T_b = {a['crossing_time_s']:.3f} s; alpha "
              f"{float(np.degrees(ds['alpha'].min())):.2f} to {float(np.degrees(ds['alpha'].max())):.2f} deg")


def sideslip(runs: Path, out: Path) -> None:
    """Copy the full model's sideslip points and derivatives; the derivatives file gets the
    vortex lattice's values about the same point beside the RANS ones."""
    for d in sorted(runs.glob("sideslip_*")):
        path = d / "summary.json"
        if not path.is_file():
            continue
        summary = json.loads(path.read_text())
        dest = out / "data" / "cfd3d"
        shutil.copyfile(d / "lateral.csv", dest / f"{d.name}.csv")
        import math

        import tailglide
        from tailglide.aero.lateral import duct_lateral_derivatives
        from tailglide.cfd.sideslip3d import about_point, derivatives
        from tailglide.studies.stability import stability_report

        tail = DuctedTail(**summary["geometry"]["tail"])
        report = stability_report(tailglide.load_scenario(ROOT / "examples" / "paper_baseline.toml"), lateral=True)
        lines = ["# sideslip derivatives [1/rad], body axes on S = b c and b: 3-D RANS (full model) and the vortex "
                 "lattice (tailglide.aero.lateral) at the same alpha, about the reference point (x_m = z_m = 0) and "
                 "about the cg of examples/paper_baseline.toml (the point tailglide stability --lateral uses)",
                 "reference,x_m,z_m,alpha_deg,beta_low_deg,beta_high_deg,mirrored,CY_beta,Cl_beta,Cn_beta,"
                 "CY_beta_lattice,Cl_beta_lattice,Cn_beta_lattice"]
        for r in derivatives(summary["points"]):  # the current rule (mirror image when one beta only)
            lat = summary["lattice"][f"{r['alpha_deg']:g}"]
            at_cg = duct_lateral_derivatives(tail, report.cg_m, math.radians(r["alpha_deg"]))
            for ref, point, rr, ll in (("origin", (0.0, 0.0), r, lat),
                                       ("cg", report.cg_m, about_point(r, report.cg_m, tail), at_cg)):
                lines.append(",".join([ref, f"{point[0]:.6g}", f"{point[1]:.6g}", f"{r['alpha_deg']:g}",
                                       f"{r['beta_low_deg']:g}", f"{r['beta_high_deg']:g}", str(r["mirrored"]).lower()]
                                      + [f"{v:.6g}" for v in (rr["CY_beta"], rr["Cl_beta"], rr["Cn_beta"],
                                                              ll["CY_beta"], ll["Cl_beta"], ll["Cn_beta"])]))
        (dest / f"{d.name}_derivatives.csv").write_text("\n".join(lines) + "\n")
        print(f"wrote {dest / f'{d.name}.csv'}, {dest / f'{d.name}_derivatives.csv'}")
        for line in lines[2:]:
            print(line)


RUN_COLUMNS = ("run", "alpha_deg", "beta_deg", "status", "iterations", "cells", "checkMesh", "max_skewness",
               "max_non_orthogonality_deg", "layer_coverage_upper_pct", "layer_coverage_lower_pct",
               "layer_coverage_plate_pct", "y_plus_mean", "y_plus_max", "s_per_iteration", "solver_time_s",
               "mesh_time_s")


def runs_table(runs: Path, out: Path) -> None:
    """``OUT/data/cfd3d/runs.csv``: every case of every 3-D polar and sideslip run with its mesh (cells,
    checkMesh verdict and numbers, layer coverage), y+ (mean over the walls' faces, max), seconds per
    iteration and solver wall time (both on the shared 2-core machine, under other jobs' load)."""
    rows = []
    for d in sorted([*runs.glob("polar_*"), *runs.glob("sideslip_*")]):
        if not (d / "summary.json").is_file():
            continue
        summary = json.loads((d / "summary.json").read_text())
        mesh = summary["mesh"]
        q, layers = mesh["quality"], mesh["layers"]
        for p in summary["points"]:
            yp = p.get("y_plus") or {}
            it = int(p["iterations"])
            rows.append([d.name, f"{p['alpha_deg']:g}", f"{p.get('beta_deg', 0.0):g}", p["status"], it, q.get("cells"),
                         "OK" if q.get("ok") else "failed", f"{q.get('max_skewness', float('nan')):.3g}",
                         f"{q.get('max_non_orthogonality_deg', float('nan')):.3g}",
                         *(f"{layers.get(w, {}).get('coverage_pct', float('nan')):.3g}"
                           for w in ("upper", "lower", "plate")),
                         f"{np.mean([v['mean'] for v in yp.values()]):.3g}" if yp else "",
                         f"{max(v['max'] for v in yp.values()):.3g}" if yp else "",
                         f"{p['wall_time_s'] / max(it, 1):.3g}", f"{p['wall_time_s']:.0f}",
                         f"{mesh['mesh_time_s']:.0f}"])
    dest = out / "data" / "cfd3d" / "runs.csv"
    dest.write_text(",".join(RUN_COLUMNS) + "\n" + "".join(",".join(str(v) for v in r) + "\n" for r in rows))
    print(f"wrote {dest} ({len(rows)} cases)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, required=True, help="folder of run_study.sh (study/, polar_*/)")
    parser.add_argument("--out", type=Path, default=ROOT / "docs")
    args = parser.parse_args()
    study(args.runs, args.out)
    found = polars(args.runs, args.out)
    comparison(found, args.out)
    fly_baseline(args.out, found)
    fly_optimum(args.out, found)
    histories(args.runs, args.out)
    sideslip(args.runs, args.out)
    runs_table(args.runs, args.out)


if __name__ == "__main__":
    main()

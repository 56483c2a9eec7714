"""README numbers of the 3-D CFD (section "3-D RANS of the duct") against the shipped data in
docs/data/cfd3d (written by scripts/make_cfd3d_report.py from the runs): the optimum's medium
polar and its flight, the medium 12 deg point that did not converge, the runs table, and the
full model's sideslip derivatives beside the vortex lattice (recomputed here, so a change of the
lattice shows)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "docs" / "data" / "cfd3d"
README = " ".join((ROOT / "README.md").read_text().split()).replace("−", "-")


def _rows(name: str) -> list[dict]:
    with open(DATA / name) as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def test_optimum_medium_polar_rows():
    rows = {float(r["alpha_deg"]): r for r in _rows("polar_optimum_medium.csv")}
    for alpha in (-8.0, -4.0, 0.0, 4.0, 8.0):
        r = rows[alpha]
        assert r["status"] == "converged"
        cells = " | ".join(f"{float(r[k]):.4f}" for k in ("CL", "CD", "Cm"))
        assert f"| {alpha:g}° | {cells} |" in README


def test_optimum_medium_mesh_passes_checkmesh():
    rows = [r for r in _rows("runs.csv") if r["run"] == "polar_optimum_medium"]
    assert rows and all(r["checkMesh"] == "OK" for r in rows)
    r = rows[0]
    assert float(r["max_skewness"]) <= 4.0
    assert (f"{int(r['cells']):,} cells, checkMesh OK (max skewness {float(r['max_skewness']):.2f}" in README)


def test_optimum_flown_on_its_medium_table():
    import tailglide
    from tailglide.flight.setup import resolve_aero

    sc = tailglide.load_scenario(ROOT / "examples" / "paper_baseline.toml").replace(
        shape={"l1_c": 0.389, "l2_c": -0.848})
    cmq = resolve_aero(sc.replace(aero={"span_model": "3d"}))[0].cmq_per_rad
    table = DATA / "polar_optimum_medium_table.csv"
    a = tailglide.simulate(sc.replace(aero={"source": "table", "table": str(table), "cmq_per_rad": cmq})).attrs
    assert (f"**{a['range_at_crossing_m']:.1f} m / {a['height_at_crossing_m']:.1f} m** on its medium 3-D RANS "
            "table") in README


def test_medium_12deg_history():
    rows = _rows("polar_baseline_medium_12deg_history.csv")
    cl = np.array([float(r["CL"]) for r in rows])[-1000:]
    cd = np.array([float(r["CD"]) for r in rows])[-1000:]
    assert len(rows) > 1500
    assert (f"CL {cl.mean():.3f} (between {cl.min():.3f} and {cl.max():.3f}) and CD {cd.mean():.3f} "
            f"({cd.min():.3f} to {cd.max():.3f}) over the last 1000 of {len(rows)} iterations") in README


@pytest.mark.parametrize("run", ["sideslip_baseline_coarse", "sideslip_baseline_coarse_alpha8"])
def test_sideslip_derivatives_beside_the_lattice(run):
    """README table "lattice vs RANS": the RANS derivatives of the shipped file, and the lattice's
    solved again here about the same two points (the reference point, and the baseline's cg)."""
    from tailglide.aero.lateral import duct_lateral_derivatives
    from tailglide.geometry import DuctedTail

    rows = {r["reference"]: r for r in _rows(f"{run}_derivatives.csv")}
    assert set(rows) == {"origin", "cg"}
    cells = {}
    for r in (rows["origin"], rows["cg"]):
        lattice = duct_lateral_derivatives(DuctedTail(), (float(r["x_m"]), float(r["z_m"])),
                                           math.radians(float(r["alpha_deg"])))
        for key in ("CY_beta", "Cl_beta", "Cn_beta"):
            assert float(r[f"{key}_lattice"]) == pytest.approx(lattice[key], rel=1e-5, abs=1e-6)  # 6 digits
            lat = lattice[key]
            cells.setdefault(key, []).extend([float(r[key]), 0.0 if abs(lat) < 5e-4 else lat])
    alpha = float(rows["origin"]["alpha_deg"])
    for key, (o_rans, o_lat, g_rans, g_lat) in cells.items():
        name = key.replace("_beta", "_β")
        assert f"| {name} | {alpha:g}° | {o_rans:+.3f} | {o_lat:+.3f} | {g_rans:+.3f} | {g_lat:+.3f} |" in README
    for p in _rows(f"{run}.csv"):
        if p["status"] == "converged":
            assert (f"α = {float(p['alpha_deg']):g}°, β = {float(p['beta_deg']):+g}°: CY {float(p['CY']):+.4f}, "
                    f"Cl {float(p['Cl']):+.5f}, Cn {float(p['Cn']):+.4f}") in README
    assert float(rows["origin"]["CY_beta"]) < 0

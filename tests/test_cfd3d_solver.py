"""The 3-D smoke case through the real CLI (marker ``cfd``, opt-in: ``python -m pytest -m cfd``).

``tailglide cfd run --dimension 3 --level smoke`` on the baseline duct at 8 deg: gmsh solid ->
STL -> blockMesh -> surfaceFeatureExtract -> snappyHexMesh (castellation, snapping, layers) ->
checkMesh -> decomposePar -> ``mpirun -np 2 simpleFoam -parallel`` for a few dozen iterations ->
force files per element parsed -> table and points written. A few dozen iterations do not
converge, so the point is reported "not converged" (exit code 1) and left out of table.csv, as
the 2-D rule says; the test checks the chain, the per-element forces adding up to the total, the
mesh report (cells, checkMesh verdict, layers) and then resumes the stopped case to go on from its
last written iteration.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from cfd_support import _cfd_gate  # noqa: F401  (autouse gate)
from tailglide.cli.app import app

pytestmark = pytest.mark.cfd


def _procs() -> int:
    import os

    return 2 if (os.cpu_count() or 1) >= 2 else 1


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke3d") / "run"
    args = ["cfd", "run", "--dimension", "3", "--level", "smoke", "--alpha", "8", "--max-iter", "40", "--window", "20",
            "--procs", str(_procs()), "--out", str(out)]
    result = CliRunner().invoke(app, args)
    return out, result, args


def test_smoke_chain_writes_mesh_forces_and_tables(smoke):
    from tailglide.cfd.results import read_coefficients

    out, result, _ = smoke
    assert result.exit_code == 1, result.output  # 40 iterations: not converged, reported, not tabled
    mesh = json.loads((out / "mesh" / "mesh.json").read_text())
    assert mesh["quality"]["ok"] and 1000 < mesh["quality"]["cells"] < 60_000
    assert set(mesh["walls"]) == {"upper", "lower", "plate"}
    case = out / "alpha_+08.00"
    total = read_coefficients(case, "coeffs_total")
    assert total is not None and total["iteration"][-1] == 40
    parts = [read_coefficients(case, f"coeffs_{w}") for w in ("upper", "lower", "plate")]
    for key in ("Cl", "Cd"):
        assert np.allclose(sum(p[key] for p in parts), total[key], rtol=1e-6, atol=1e-9)
    assert total["Cl"][-1] > 0.1 and 0 < total["Cd"][-1] < 1.0  # lift up, drag aft at 8 deg
    table = (out / "table.csv").read_text()
    assert "3-D RANS" in table and "left out: alpha_deg = 8" in table and "on S = b c" in table
    points = (out / "points.csv").read_text().splitlines()
    assert points[0].startswith("alpha_deg,status") and "not converged" in points[1]
    assert "not converged" in result.output or "not converged" in (result.stderr if result.stderr_bytes else "")


def test_smoke_resumes_from_its_last_iteration(smoke):
    from tailglide.cfd.results import read_coefficients

    out, _, args = smoke
    more = [a if a != "40" else "60" for a in args] + ["--resume"]
    result = CliRunner().invoke(app, more)
    assert result.exit_code == 1, result.output
    hist = read_coefficients(out / "alpha_+08.00", "coeffs_total")
    it = hist["iteration"]
    assert it[0] == 1 and it[-1] == 60 and np.all(np.diff(it) == 1)  # one history across the two runs
    assert (out / "alpha_+08.00" / "log.simpleFoam.1").is_file()


def test_3d_case_through_the_dask_campaign(tmp_path):
    """One 3-D smoke case as a campaign on a Dask LocalCluster (the 2-D machinery, the 3-D runner):
    meshed per shape, run on the worker with MPI ranks, recorded, and in samples.nc when converged
    (a loose tolerance: 10 % over 10 iterations, enough to judge a few dozen iterations)."""
    import warnings

    from distributed import Client, LocalCluster

    from tailglide.cfd.campaign import Settings, run_campaign
    from tailglide.cfd.campaign3d import OpenFoam3DRunner
    from tailglide.cfd.campaign_data import grid_design

    design = grid_design([(1.0, 0.0)], [8.0], [60.0], 500.0)
    settings = Settings(level="coarse", max_iterations=40, window=10, tolerance=0.1, procs=_procs())
    with warnings.catch_warnings(action="ignore", category=UserWarning):
        cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None)
    records = []
    with cluster, Client(cluster) as client:
        ds = run_campaign(tmp_path, design, settings=settings, runner=OpenFoam3DRunner(level="smoke"),
                          scheduler=client, on_case=records.append)
    assert [r["status"] for r in records] == ["converged"]
    assert ds.sizes["sample"] == 1 and 0.1 < float(ds["CL"].values[0]) < 1.5
    mesh = next(tmp_path.glob("**/mesh/mesh.json"))
    assert '"level": "smoke"' in mesh.read_text()


def test_full_model_in_sideslip_through_the_cli(tmp_path):
    """The full model (both plates, no symmetry plane) at beta = +4 and -4 deg on the smoke level: a
    loose tolerance lets 40 iterations count as converged, so that the lateral files are written.
    Check: the mirror images carry side forces of opposite sign (the duct is left-right symmetric;
    40 iterations on the 13k-cell smoke mesh are far from converged, so no more than the sign)."""
    import csv

    out = tmp_path / "ss"
    result = CliRunner().invoke(app, ["cfd", "run", "--dimension", "3", "--level", "smoke", "--alpha", "0", "--beta",
                                      "4,-4", "--max-iter", "40", "--window", "10", "--tol", "0.9", "--procs",
                                      str(_procs()), "--out", str(out)])
    assert result.exit_code == 0, result.output
    mesh = json.loads((out / "mesh" / "mesh.json").read_text())
    assert mesh["info"]["full"] and mesh["quality"]["ok"]
    rows = {float(r["beta_deg"]): r for r in csv.DictReader((out / "lateral.csv").open())}
    plus, minus = rows[4.0], rows[-4.0]
    assert float(plus["CY"]) < 0 < float(minus["CY"])  # wind from the right pushes the duct left
    deriv = list(csv.DictReader((out / "derivatives.csv").open()))
    assert len(deriv) == 1 and float(deriv[0]["CY_beta"]) < 0 and "lattice" in result.output

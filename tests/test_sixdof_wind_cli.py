"""``tailglide simulate examples/crosswind_6dof.toml`` end to end through the real command line,
from a copy of the examples folder (as in a fresh clone); the numbers are the README's ("Wind and
turbulence"): the 3-DOF crosswind example flown in 6-DOF drifts with the air."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]


def _console(*args, cwd):
    exe = shutil.which("tailglide")
    cmd = [exe] if exe else [sys.executable, "-c", "from tailglide.cli import app; app()"]
    return subprocess.run([*cmd, *args], capture_output=True, text=True, timeout=600, cwd=cwd)


def test_crosswind_6dof_example_drifts_with_the_air(tmp_path):
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    p = _console("simulate", "examples/crosswind_6dof.toml", "--out", "out", cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "Traceback" not in p.stdout + p.stderr
    for line in ("range at T_b        522.8 m", "altitude at T_b     88.8 m", "drift at T_b        +78.70 m",
                 "+3.70 m/s along the track at release",
                 "crosswind           7.93 m/s from the left at release (flown by the 6-DOF model)"):
        assert line in p.stdout, p.stdout
    ds = xr.open_dataset(tmp_path / "out" / "trajectory.nc")
    assert ds.wind_y.attrs["units"] == "m s-1" and "flown" in ds.wind_y.attrs["long_name"]
    assert "turbulence_y" in ds and ds.attrs["dynamics_model"] == "6dof"
    # the drift is the crosswind carried over the flight: between W(h at T_b) T_b and W(500 m) T_b
    tb = ds.attrs["crossing_time_s"]
    k = int(np.argmin(np.abs(ds.time.values - tb)))
    assert ds.wind_y.values[k] * tb < ds.attrs["drift_at_crossing_m"] < ds.wind_y.values[0] * tb
    assert round(float(np.degrees(ds.psi.values[k])), 1) == 2.2  # the nose turned 2.2 deg to the right
    assert round(float(ds.wind_y.values[k]), 2) == 6.19 and round(ds.attrs["beta_max_deg"], 3) == 0.003
    assert (tmp_path / "out" / "trajectory.png").is_file()


def test_crosswind_6dof_campaign_through_the_cli(tmp_path):
    """``tailglide montecarlo examples/crosswind_6dof.toml -n 10000``: the README's drift
    statistics and P(success) with the 50 m track margin (from statistics.json)."""
    import json

    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    p = _console("montecarlo", "examples/crosswind_6dof.toml", "-n", "10000", "--out", "mc", "--scheduler",
                 "inprocess", cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    stats = json.loads((tmp_path / "mc" / "statistics.json").read_text())
    drift = stats["quantities"]["drift_at_crossing_m"]
    assert [round(drift[k], 2) for k in ("mean", "std", "p5", "p95")] == [76.21, 18.28, 46.19, 106.62]
    ok = stats["probabilities"]["mission_success"]
    assert (round(ok["probability"], 4), round(ok["wilson_low"], 4), round(ok["wilson_high"], 4)) == (
        0.9232, 0.9178, 0.9283)
    assert stats["probabilities"]["inside_footprint"]["successes"] == 10000
    ds = xr.open_dataset(tmp_path / "mc" / "montecarlo.nc")
    assert ds.y.attrs["units"] == "m" and ds.drift_at_crossing_m.attrs["units"] == "m"
    assert (tmp_path / "mc" / "footprint.png").is_file()

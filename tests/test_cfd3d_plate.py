"""The side plate of the 3-D CFD as scenario keys (``[shape] plate_thickness_m``, ``plate_edge``):
validated on load (a plate as thick as the gap it closes is refused, naming the key), written back
by the scenario dump, and taken by ``tailglide cfd ... --dimension 3`` unless a CLI option says
otherwise. Reference for the limit: the sections' smallest clearance of
:meth:`tailglide.geometry.DuctedTail.min_clearance_m`, checked here against the NACA 0012 closed form
(the baseline's clearance is L1 minus one thickness, 1 c - 0.12 c, at 30 % chord)."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from tailglide.cfd.geometry3d import Plate
from tailglide.cli.app import app
from tailglide.cli.cfd3d import plate_for
from tailglide.config import load_scenario, scenario_from_dict
from tailglide.errors import ScenarioError

runner = CliRunner()


def test_baseline_clearance_is_the_closed_form():
    tail = scenario_from_dict({}).shape.tail()
    assert tail.min_clearance_m() == pytest.approx((1.0 - 0.12) * 0.2, rel=2e-3)


@pytest.mark.parametrize("shape, words", [
    ({"plate_thickness_m": 0.18}, "plate_thickness_m = 0.18 m with l1_c = 1, l2_c = 0: allowed: below the "
                                  "sections' smallest clearance (0.176 m)"),
    ({"l1_c": 0.2, "plate_thickness_m": 0.02}, "plate_thickness_m = 0.02 m with l1_c = 0.2"),
    ({"plate_thickness_m": 0.0}, "shape.plate_thickness_m"),
    ({"plate_edge": "bevel"}, "shape.plate_edge = \"bevel\""),
])
def test_bad_plate_keys_are_refused_naming_the_key(shape, words):
    with pytest.raises(ScenarioError) as err:
        scenario_from_dict({"shape": shape})
    assert words in str(err.value)


def test_scenario_plate_is_used_unless_an_option_overrides():
    shape = scenario_from_dict({"shape": {"plate_thickness_m": 0.003, "plate_edge": "square"}}).shape
    tail = shape.tail()
    assert plate_for(tail, None, None, shape) == Plate(0.003, 0.0015, "square")
    assert plate_for(tail, 4.0, None, shape) == Plate(0.004, 0.002, "square")
    assert plate_for(tail, None, "round", shape) == Plate(0.003, 0.0015, "round")
    default = scenario_from_dict({}).shape
    assert plate_for(tail, None, None, default) == Plate(0.025 * 0.2, 0.0125 * 0.2, "round")  # 0.025 c, round


def test_plate_keys_survive_the_dump(tmp_path):
    from tailglide.config.dump import save_scenario

    sc = scenario_from_dict({"shape": {"plate_thickness_m": 0.004, "plate_edge": "square"}})
    save_scenario(sc, tmp_path / "s.toml")
    assert load_scenario(tmp_path / "s.toml").shape == sc.shape
    save_scenario(scenario_from_dict({}), tmp_path / "d.toml")
    text = (tmp_path / "d.toml").read_text()
    assert "plate_thickness_m" not in text and 'plate_edge = "round"' in text  # unset thickness: not written


def test_cli_refuses_a_scenario_plate_thicker_than_the_gap(tmp_path):
    path = tmp_path / "thick.toml"
    path.write_text("[shape]\nl1_c = 0.3\nplate_thickness_m = 0.05\n")
    out = tmp_path / "run"
    result = runner.invoke(app, ["cfd", "run", str(path), "--dimension", "3", "--out", str(out)])
    assert result.exit_code == 2, result.output
    assert "[shape] plate_thickness_m = 0.05 m" in result.output and result.output.count("error:") == 1
    assert not out.exists()


def test_cli_option_beyond_the_scenario_plate_names_the_option(tmp_path):
    path = tmp_path / "plate.toml"
    path.write_text("[shape]\nplate_thickness_m = 0.004\n")
    out = tmp_path / "run"
    result = runner.invoke(app, ["cfd", "mesh", str(path), "--dimension", "3", "--plate-thickness", "500",
                                 "--out", str(out)])
    assert result.exit_code == 2 and "--plate-thickness / --plate-edge: plate thickness = 500 mm" in result.output
    assert not out.exists()

"""``tailglide cfd campaign --dimension 3``: the side plate of the scenario's ``[shape]
plate_thickness_m`` / ``plate_edge`` (or of ``--plate-thickness`` / ``--plate-edge``, which win)
reaches the mesh of every shape of the campaign, and a plate that does not fit a shape of the
design is refused before anything is written.

No OpenFOAM: the CLI runs the campaign in this process with the real 3-D runner
(:class:`tailglide.cfd.campaign3d.OpenFoam3DRunner`), whose mesher (snappyHexMesh) and solver are
replaced by recorders of what they were asked to build and run.
"""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from tailglide.cfd.geometry3d import Plate
from tailglide.cli.app import app

cli = CliRunner()
SHAPES = "1,0;0.6,-0.5"


@pytest.fixture
def recorded(monkeypatch):
    """The plates and tails the mesher gets, the cases the solver gets."""
    import tailglide.cfd.polar3d as polar3d
    import tailglide.cfd.snappy as snappy
    import tailglide.cli.cfd as cli_cfd
    from tailglide.cfd.results import CaseResult

    calls = {"mesh": [], "case": []}

    def fake_mesh(mesh_dir, tail, spec, plate):
        calls["mesh"].append((tail.gap_chords, tail.stagger_chords, plate, spec.level))
        return snappy.Mesh3DReport(str(mesh_dir), ["upper", "lower", "plate"], {"level": spec.level}, {"ok": True},
                                   {}, 0.0, 0.0, 0.5 * tail.span_m)

    def fake_case(case_dir, mesh, fs, tail, **kw):
        calls["case"].append((tail.gap_chords, fs.alpha_deg, mesh.mesh_dir))
        return CaseResult(fs.alpha_deg, "converged", "recorded", 1, 0.06 * fs.alpha_deg, 0.08, 0.0,
                          reynolds=fs.reynolds, wall_time_s=0.0)

    monkeypatch.setattr(snappy, "build_mesh3d", fake_mesh)
    monkeypatch.setattr(polar3d, "run_case3d", fake_case)
    monkeypatch.setattr(cli_cfd, "_require_tools", lambda *a, **k: None)
    return calls


def _scenario(tmp_path, thickness_m=0.003, edge="square"):
    path = tmp_path / "plate.toml"
    path.write_text(f'[shape]\nplate_thickness_m = {thickness_m}\nplate_edge = "{edge}"\n')
    return path


def _campaign(out, *args):
    return cli.invoke(app, ["cfd", "campaign", *args, "--dimension", "3", "--shapes", SHAPES, "--alpha", "0,4",
                            "--scheduler", "inprocess", "--procs", "1", "--out", str(out)])


def test_scenario_plate_reaches_every_shape_and_case(tmp_path, recorded):
    out = tmp_path / "c"
    result = _campaign(out, str(_scenario(tmp_path)))
    assert result.exit_code == 0, result.output
    plates = {(round(l1, 9), round(l2, 9)): plate for l1, l2, plate, _ in recorded["mesh"]}
    assert set(plates) == {(1.0, 0.0), (0.6, -0.5)}
    for plate in plates.values():  # 3 mm, square rim, grown by half its thickness (default_plate)
        assert plate == Plate(pytest.approx(0.003, rel=1e-12), pytest.approx(0.0015, rel=1e-12), "square")
    assert len(recorded["case"]) == 4  # 2 shapes x 2 angles, each on its shape's mesh
    identity = json.loads((out / "campaign.json").read_text())["identity"]["runner"]
    assert identity["plate_edge"] == "square" and identity["plate_thickness_chords"] == pytest.approx(0.015)


def test_cli_options_win_over_the_scenario(tmp_path, recorded):
    result = _campaign(tmp_path / "c", str(_scenario(tmp_path)), "--plate-thickness", "2", "--plate-edge", "round")
    assert result.exit_code == 0, result.output
    got = [(p.thickness_m, p.edge) for *_, p, _ in recorded["mesh"]]
    assert got == [(pytest.approx(0.002, rel=1e-12), "round")] * 2


def test_default_plate_without_scenario_or_options(tmp_path, recorded):
    result = _campaign(tmp_path / "c")
    assert result.exit_code == 0, result.output
    # the documented default: 0.025 c = 5 mm, round rim
    got = [(p.thickness_m, p.edge) for *_, p, _ in recorded["mesh"]]
    assert got == [(pytest.approx(0.005, rel=1e-12), "round")] * 2


@pytest.mark.parametrize("source, words", [
    ("cli", "--plate-thickness / --plate-edge: plate thickness = 20 mm: allowed: > 0 and below the sections' "
            "clearance"),
    ("scenario", "[shape] plate_thickness_m / plate_edge: plate thickness = 20 mm"),
])
def test_plate_thicker_than_a_design_shape_allows_is_refused(tmp_path, recorded, source, words):
    """L1 = 0.2 c: the sections clear by 16 mm, so a 20 mm plate fits the scenario's own shape
    (L1 = c) but not this shape of the design: exit 2, nothing written, nothing meshed."""
    out = tmp_path / "c"
    args = ([str(_scenario(tmp_path, 0.02, "round"))] if source == "scenario" else ["--plate-thickness", "20"])
    result = cli.invoke(app, ["cfd", "campaign", *args, "--dimension", "3", "--shapes", "1,0;0.2,0", "--alpha", "0",
                              "--scheduler", "inprocess", "--out", str(out)])
    assert result.exit_code == 2, result.output
    assert words in result.output and result.output.count("error:") == 1
    assert not out.exists() and not recorded["mesh"]


def test_plate_options_need_dimension_3(tmp_path):
    result = cli.invoke(app, ["cfd", "campaign", "--shapes", "1,0", "--alpha", "0", "--plate-thickness", "3",
                              "--out", str(tmp_path / "c")])
    assert result.exit_code == 2 and "allowed only with --dimension 3" in result.output
    assert not (tmp_path / "c").exists()


def test_library_runner_refuses_a_plate_that_does_not_fit(tmp_path):
    """run_campaign with an OpenFoam3DRunner: the plan checks the plate against each shape."""
    from tailglide.cfd.campaign import Settings, run_campaign
    from tailglide.cfd.campaign3d import OpenFoam3DRunner
    from tailglide.cfd.campaign_data import grid_design
    from tailglide.errors import CampaignError

    design = grid_design([(1.0, 0.0), (0.2, 0.0)], [0.0], [60.0], 500.0)
    with pytest.raises(CampaignError, match=r"L1 = 0\.2 c, L2 = 0 c: plate thickness = 20 mm"):
        run_campaign(tmp_path / "c", design, settings=Settings(procs=1), runner=OpenFoam3DRunner(0.1),
                     scheduler="inprocess")
    assert not (tmp_path / "c").exists()


def test_3d_campaign_samples_are_high_fidelity_for_the_3d_mfk(tmp_path, recorded):
    """The samples.nc of a 3-D campaign carries dimension 3: ``cfd mfk --dimension 3`` takes it
    beside a shipped 3-D polar table; ``--dimension 2`` refuses it, naming the directory."""
    from pathlib import Path

    out = tmp_path / "c"
    assert _campaign(out).exit_code == 0
    polar = Path(__file__).resolve().parents[1] / "docs" / "data" / "cfd3d" / "polar_optimum_medium.csv"
    small = ["--lf-shapes", "4", "--lf-flow-points", "2", "--n-start", "1"]
    result = cli.invoke(app, ["cfd", "mfk", "--dimension", "3", str(out), str(polar), *small,
                              "--out", str(tmp_path / "m.nc")])
    assert result.exit_code == 0, result.output
    assert "built-in (3d) + 9 CFD samples" in result.output  # 2 shapes x 2 angles + 5 angles
    result = cli.invoke(app, ["cfd", "mfk", str(out), *small, "--out", str(tmp_path / "m2.nc")])
    assert result.exit_code == 2 and f"{out}: 3-D CFD samples; allowed with --dimension 2" in result.output
    assert not (tmp_path / "m2.nc").exists()

"""One built-in model per scenario: a flight, the surrogate an optimisation searches on, the
``tailglide surrogate`` file and the multi-fidelity low fidelity all take the [aero] settings
(span model, transition, coupling, section data) from ``Aero.builtin_options``.

Before, the search's surrogate and ``tailglide surrogate`` sampled the default model (free
transition, no coupling, NeuralFoil sections) whatever the scenario said, and a surrogate fitted
for one setting was reused for another: these tests fail on that code.
"""

from __future__ import annotations

import numpy as np
import pytest

from tailglide.config import Scenario
from tailglide.studies.optimize import infill
from tailglide.surrogate.doe import DesignBounds, builtin_source, evaluate, latin_hypercube

SETTINGS = {"transition": "turbulent", "coupling": "circulation", "section_data": "rans"}
BOUNDS = DesignBounds(l1_c=(0.6, 0.8), l2_c=(-0.2, 0.2), alpha_deg=(0.0, 8.0), speed_m_s=(50.0, 70.0),
                      altitude_m=(0.0, 500.0))


@pytest.fixture(scope="module")
def design():
    return latin_hypercube(BOUNDS, 2, flow_points=3, seed=0)


def test_the_search_surrogate_samples_the_scenarios_model(design):
    sc = Scenario().replace(aero={**SETTINGS, "span_model": "2d"})
    got = infill._evaluate(sc, design)
    want = evaluate(design, builtin_source("2d", **SETTINGS))
    default = infill._evaluate(Scenario().replace(aero={"span_model": "2d"}), design)
    assert got.attrs["source"] == "built-in (2d, turbulent transition, circulation coupling, rans sections)"
    for name in ("CL", "CD", "Cm"):
        np.testing.assert_array_equal(got[name].values, want[name].values)
    # the settings matter at the level a range hangs on (Cm ~1e-3 sets the trim angle)
    assert np.max(np.abs(got["Cm"].values - default["Cm"].values)) > 1e-3


def test_a_surrogate_fitted_for_one_setting_is_not_reused_for_another():
    base = Scenario()
    identities = {infill._identity(base.replace(aero={key: value, **({"transition": "turbulent"}
                                                                      if key == "section_data" else {})}), [])
                  for key, value in SETTINGS.items()}
    assert len(identities | {infill._identity(base, [])}) == 4


def test_the_flight_and_the_source_fly_one_table():
    sc = Scenario().replace(aero={**SETTINGS, "span_model": "2d"})
    from tailglide.flight.setup import resolve_aero

    flown = resolve_aero(sc, use_cache=False)[0]
    sampled = builtin_source(**sc.aero.builtin_options())(sc.shape.tail())
    np.testing.assert_array_equal(flown.cl, sampled.cl)
    np.testing.assert_array_equal(flown.cm, sampled.cm)


@pytest.mark.parametrize(("options", "named"), [
    ({"transition": "laminar"}, "transition = 'laminar'"),
    ({"coupling": "full"}, "coupling = 'full'"),
    ({"section_data": "rans"}, "section_data = 'rans' with transition = 'free'"),
    ({"span_model": "1d"}, "span_model = '1d'"),
])
def test_a_bad_setting_is_refused_before_any_shape_is_evaluated(options, named):
    with pytest.raises(ValueError, match=named.replace("(", r"\(")):
        builtin_source(**options)


def test_multifidelity_low_fidelity_keeps_its_settings(design):
    from tailglide.surrogate.multifidelity import low_fidelity_samples

    high = evaluate(design, builtin_source("2d")).assign_attrs(dimension=2)
    low = low_fidelity_samples(high, n_shapes=2, flow_points=2, span_model="2d", **SETTINGS)
    assert {k: low.attrs[k] for k in ("span_model", *SETTINGS)} == {"span_model": "2d", **SETTINGS}
    assert low.attrs["source"].startswith("built-in (2d, turbulent transition, circulation coupling")


def test_cli_surrogate_fits_the_scenarios_model(tmp_path):
    from typer.testing import CliRunner

    from tailglide.cli import app
    from tailglide.surrogate.kriging import load_surrogate

    scenario = tmp_path / "turbulent.toml"
    scenario.write_text('[aero]\nspan_model = "2d"\ntransition = "turbulent"\n')
    out = tmp_path / "k.nc"
    result = CliRunner().invoke(app, ["surrogate", str(scenario), "--shapes", "4", "--flow-points", "3",
                                      "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert load_surrogate(out).samples.attrs["source"] == "built-in (2d, turbulent transition)"


@pytest.mark.parametrize(("option", "named"), [
    (["--coupling", "full"], "--coupling = 'full': allowed: none, circulation"),
    (["--section-data", "rans"], "--section-data = 'rans' with transition = 'free'"),
])
def test_cli_mfk_names_a_bad_builtin_setting(tmp_path, option, named):
    from typer.testing import CliRunner

    from tailglide.cli import app

    result = CliRunner().invoke(app, ["cfd", "mfk", str(tmp_path), *option, "--out", str(tmp_path / "m.nc")])
    assert result.exit_code != 0 and named in " ".join(result.output.split())
    assert not (tmp_path / "m.nc").exists()


def test_the_gui_preview_names_the_settings_it_plotted():
    pytest.importorskip("PySide6")
    from tailglide.gui.preview import table_preview

    turbulent = table_preview(Scenario().replace(aero={**SETTINGS, "span_model": "2d"}))
    assert turbulent.summary.startswith(
        "built-in model (2d, turbulent transition, circulation coupling, rans sections), ")
    assert table_preview(Scenario()).summary.startswith("built-in model (3d, free transition), ")

"""The scenario form is built from the pydantic models alone: a section added to the scenario, a
sub-section added to a section (``[environment.wind]``), an optional sub-section, ``Literal`` keys
(strings or numbers) and lists of numbers get their fields without a change to the window, are
validated with the command line's messages at the field, and round-trip through TOML. Each test
failed before the form was made generic (the form took no model; a new top-level section was kept
but not shown; an optional section or a numeric choice could not be edited)."""

import tomllib
from typing import Annotated, Literal

import pytest
from pydantic import BaseModel, ConfigDict, Field

from tailglide.config import Scenario
from tailglide.config.dump import scenario_to_toml
from tailglide.config.scenario import Deployment, Deviations, Environment
from test_gui import _answers, _private_cache, _private_settings  # noqa: F401

pytest.importorskip("pytestqt", reason="GUI tests need pytest-qt")

from tailglide.gui.forms import MORE_PAGE, ScenarioForm  # noqa: E402


class Wind(BaseModel):
    """Steady wind with a height profile."""

    model_config = ConfigDict(extra="forbid")
    speed_m_s: Annotated[float, Field(ge=0, le=100)] = 0.0
    profile: Literal["uniform", "power", "table"] = "uniform"
    direction_deg: Annotated[float, Field(ge=0, lt=360)] = 270.0
    exponent: Annotated[float, Field(gt=0, le=1)] | None = None
    heights_m: list[float] = [10.0, 100.0]


class Gust(BaseModel):
    """A discrete 1-cosine gust."""

    model_config = ConfigDict(extra="forbid")
    amplitude_m_s: Annotated[float, Field(ge=0, le=50)] = 5.0
    start_s: Annotated[float, Field(ge=0)] = 1.0


class WindDeviation(BaseModel):
    model_config = ConfigDict(extra="forbid")
    enabled: bool = False
    sigma_m_s: Annotated[float, Field(ge=0, le=20)] = 1.0


class WindyEnvironment(Environment):
    wind: Wind = Wind()
    gust: Gust | None = None
    severity: Literal[1, 2, 3] = 1


class WindyDeployment(Deployment):
    heading_deg: Annotated[float, Field(ge=-180, le=180)] = 0.0


class WindyDeviations(Deviations):
    wind: WindDeviation = WindDeviation()


class Dynamics(BaseModel):
    """Equations of motion."""

    model_config = ConfigDict(extra="forbid")
    model: Literal["3dof", "6dof"] = "3dof"


class WindyScenario(Scenario):
    environment: WindyEnvironment = WindyEnvironment()
    deployment: WindyDeployment = WindyDeployment()
    deviations: WindyDeviations = WindyDeviations()
    dynamics: Dynamics = Dynamics()


@pytest.fixture
def form(qtbot):
    f = ScenarioForm(model=WindyScenario)
    qtbot.addWidget(f)
    return f


def test_new_keys_and_sections_get_fields(form):
    keys = form.editors()
    for key in ("environment.wind.speed_m_s", "environment.wind.profile", "environment.wind.heights_m",
                "environment.gust.amplitude_m_s", "environment.severity", "deployment.heading_deg",
                "deviations.wind.sigma_m_s", "dynamics.model"):
        assert key in keys, key
    combo = form.editor("environment.wind.profile").combo
    assert [combo.itemText(i) for i in range(combo.count())] == ["uniform", "power", "table"]
    assert form.editor("environment.wind.speed_m_s").spin.suffix() == " m/s"
    assert form.editor("environment.wind.speed_m_s").spin.maximum() == 100
    titles = [form.tabs.tabText(i) for i in range(form.tabs.count())]
    assert titles[-1] == MORE_PAGE and form._page_of["dynamics"] == titles.index(MORE_PAGE)
    assert "Equations of motion" in form.sections["dynamics"].title()
    assert form.scenario == WindyScenario(name="paper_baseline")


def test_edits_round_trip_through_toml(form, tmp_path):
    form.editor("environment.wind.speed_m_s").set_value(5.0)
    form.editor("environment.wind.profile").set_value("power")
    form.editor("environment.wind.exponent").given.setChecked(True)
    form.editor("environment.wind.exponent").set_value(0.143)
    form.editor("environment.wind.heights_m").edit.setText("0, 50, 250.5")
    form.editor("environment.severity").set_value(3)
    form.editor("deployment.heading_deg").set_value(-45.0)
    form.editor("deviations.wind.enabled").set_value(True)
    form.editor("dynamics.model").set_value("6dof")
    gust = next(s for s in form.sections["environment"].subforms if s.path == "environment.gust")
    assert form.data()["environment"]["gust"] is None  # optional, absent: unticked
    gust.setChecked(True)
    form.editor("environment.gust.amplitude_m_s").set_value(7.5)
    scenario = form.validate()
    assert scenario is not None, form.errors
    expected = WindyScenario(name="paper_baseline").model_copy(deep=True)
    assert scenario.environment.wind == Wind(speed_m_s=5.0, profile="power", exponent=0.143,
                                             heights_m=[0.0, 50.0, 250.5])
    assert scenario.environment.gust == Gust(amplitude_m_s=7.5)
    assert scenario.environment.severity == 3 and isinstance(scenario.environment.severity, int)
    assert scenario.deployment.heading_deg == -45.0 and scenario.dynamics.model == "6dof"
    assert scenario.deviations.wind.enabled and scenario.shape == expected.shape
    text = scenario_to_toml(scenario)
    assert "[environment.wind]" in text and "[environment.gust]" in text and "[dynamics]" in text
    loaded = WindyScenario.model_validate(tomllib.loads(text))
    assert loaded == scenario
    # and back into a fresh form: every field shows what the file says
    again = ScenarioForm(model=WindyScenario)
    again.set_scenario(loaded)
    assert again.validate() == loaded
    assert again.editor("environment.wind.heights_m").edit.text() == "0.0, 50.0, 250.5"
    gust.setChecked(False)  # unticked again: the key leaves the scenario and the file
    assert form.validate().environment.gust is None and "[environment.gust]" not in scenario_to_toml(form.scenario)


def test_bad_nested_value_is_marked_at_its_field(form):
    form.editor("environment.wind.heights_m").edit.setText("10, ten")
    form.editor("environment.wind.direction_deg").set_value(360.0)
    assert form.validate() is None
    direction = form.editor("environment.wind.direction_deg").error
    assert direction and "environment.wind.direction_deg = 360" in direction and "< 360" in direction
    assert form.editor("environment.wind.heights_m").error
    assert form.editor("environment.wind.speed_m_s").error is None

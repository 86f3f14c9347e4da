"""Scenario: YAML defaults, overrides and clear errors."""

import pytest

from atlas_drake.control.config import GAIN_GROUPS
from atlas_drake.sim.scenario import Scenario, ScenarioError, dump_scenario, load_scenario


def test_defaults_round_trip_through_yaml():
    text = dump_scenario(Scenario())
    again = load_scenario(data=text)
    assert dump_scenario(again) == text
    assert set(again.controller.gains) == set(GAIN_GROUPS)


def test_override_keeps_other_fields(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("controller:\n  mode: pd_gravity\n  gains: {legs: {kp: 5.0}}\nrandom_seed: 7\n")
    s = load_scenario(path)
    assert s.controller.mode == "pd_gravity"
    assert s.controller.gains["legs"].kp == 5.0
    assert s.controller.gains["legs"].kd == pytest.approx(Scenario().controller.gains["legs"].kd)
    assert s.controller.gains["arms"].kp == Scenario().controller.gains["arms"].kp
    assert s.random_seed == 7
    assert s.plant_config.time_step == 1e-3


def test_caller_defaults_are_not_modified():
    base = Scenario()
    load_scenario(data="controller: {mode: pd_gravity}", defaults=base)
    assert base.controller.mode == "computed_torque"


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("controler: {}", "unknown"),
        ("controller: {mode: foo}", "controller.mode"),
        ("stand_duration: abc", "bad scenario"),
        ("plant_config: {time_step: -1}", "time_step"),
        ("controller: {gains: {hands: {kp: 1}}}", "gains"),
        ("ground_static_friction: 0.1", "friction"),
        ("[1, 2", "bad scenario"),
    ],
)
def test_bad_input_is_one_line_error(text, fragment):
    with pytest.raises(ScenarioError) as e:
        load_scenario(data=text)
    assert fragment in str(e.value)
    assert "\n" not in str(e.value)


def test_missing_file():
    with pytest.raises(ScenarioError, match="not found"):
        load_scenario("/nonexistent/scenario.yaml")


def test_example_scenarios_load():
    from pathlib import Path

    examples = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.yaml"))
    assert examples
    for path in examples:
        load_scenario(path)

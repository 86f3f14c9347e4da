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
    assert base.controller.mode == "whole_body_qp"  # the default, not pd_gravity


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


def _numeric_fields(config, path=""):
    """(path, object, field name) of every numeric field of a config tree."""
    from dataclasses import fields, is_dataclass

    for f in fields(config):
        value = getattr(config, f.name)
        name = f"{path}.{f.name}" if path else f.name
        if is_dataclass(value) and hasattr(value, "RANGES"):
            yield from _numeric_fields(value, name)
        elif isinstance(value, dict):
            for key, item in value.items():
                if is_dataclass(item):
                    yield from _numeric_fields(item, f"{name}.{key}")
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            yield name, config, f.name


def _set(scenario, path, value):
    import copy

    out = copy.deepcopy(scenario)
    *parents, last = path.split(".")
    obj = out
    for part in parents:
        obj = obj[part] if isinstance(obj, dict) else getattr(obj, part)
    setattr(obj, last, value)
    return out


FIELDS = [name for name, _, _ in _numeric_fields(Scenario())]


def test_every_numeric_field_is_checked():
    assert len(FIELDS) > 60  # the whole tree is walked
    assert "gait.swing.touchdown_force" in FIELDS and "controller.gains.legs.kp" in FIELDS


@pytest.mark.parametrize("path", FIELDS)
def test_each_numeric_field_rejects_bad_values(path):
    base = Scenario()
    *_, last = path.split(".")
    for bad in (float("inf"), float("nan"), -1e9, 1e12):
        with pytest.raises(ScenarioError) as e:
            _set(base, path, bad).validate()
        message = str(e.value)
        assert last in message and "\n" not in message, message


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("model_url: /nonexistent.urdf", "model_url: no such file"),
        ("model_url: package://atlas_drake_models/urdf/nope.urdf", "no such file"),
        (
            "controller: {gains: {legs: {kp: .inf, kd: 1}}}",
            "controller.gains.legs.kp must be finite",
        ),
        ("random_seed: -5", "random_seed must be in [0, 4294967295], got -5"),
        ("gait: {planner_period: 1e-9}", "gait.planner_period must be in [0.001, 1] s"),
        ("safety: {update_period: 0.005}", "must equal gait.planner_period"),
        (
            "{gait: {planner_period: 0.0015}, safety: {update_period: 0.0015}}",
            "safety.update_period (0.0015 s) must be a whole multiple of plant_config.time_step",
        ),
        (
            "{gait: {planner_period: 0.014}, safety: {update_period: 0.014}}",
            "gait.planner_period (0.014 s) must be a whole multiple of "
            "controller.whole_body_qp.solve_period",
        ),
        ("plant_config: {time_step: 0.01}", "plant_config.time_step"),
    ],
)
def test_bad_values_found_as_a_new_user_would(text, fragment):
    with pytest.raises(ScenarioError) as e:
        load_scenario(data=text)
    assert fragment in str(e.value), str(e.value)


def test_scenario_text_overrides_the_file(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("gait: {steps: 3, step_length: 0.1}\n")
    s = load_scenario(path, data="gait: {steps: 2}")
    assert (s.gait.steps, s.gait.step_length) == (2, 0.1)

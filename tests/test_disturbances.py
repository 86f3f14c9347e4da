"""Disturbances: the scenario's pushes, their validation and what the plant receives."""

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from atlas_drake.robot import model as robot
from atlas_drake.sim.disturbances import Disturbance, DisturbanceSource
from atlas_drake.sim.scenario import Scenario, ScenarioError, load_scenario
from atlas_drake.sim.station import build_station

PUSH = "disturbances: [{time: 1.0, duration: 0.1, body: utorso, force: [50, 0, 0]}]"


def test_a_disturbance_loads_from_yaml_with_its_defaults():
    (d,) = load_scenario(data=PUSH).disturbances
    assert (d.time, d.duration, d.body, d.force) == (1.0, 0.1, "utorso", [50.0, 0.0, 0.0])
    assert d.point == [0.0, 0.0, 0.0] and d.torque == [0.0, 0.0, 0.0]
    assert d.impulse == pytest.approx(5.0)
    assert Scenario().disturbances == []


@pytest.mark.parametrize(
    "item, message",
    [
        ("{time: 1.0, duration: 0.0, force: [1, 0, 0]}", r"disturbances\[0\]\.duration must be"),
        ("{time: 1.0, duration: .inf, force: [1, 0, 0]}", r"disturbances\[0\]\.duration must be"),
        ("{time: -1.0, duration: 0.1, force: [1, 0, 0]}", r"disturbances\[0\]\.time must be"),
        ("{time: 1.0, duration: 0.1, force: [1, 0]}", r"disturbances\[0\]\.force must have 3"),
        ("{time: 1.0, force: [.nan, 0, 0]}", r"disturbances\[0\]\.force\[0\] must be"),
        ("{time: 1, force: [1, 0, 0], point: [0, 0, .inf]}", r"disturbances\[0\]\.point\[2\] must"),
        (
            "{time: 1.0, force: [1, 0, 0], wrench: [0, 0, 0]}",
            r"unknown field 'disturbances\[0\]\.wrench' in section 'disturbances\[0\]'",
        ),
    ],
)
def test_bad_disturbances_are_one_line_scenario_errors(item, message):
    with pytest.raises(ScenarioError, match=message) as info:
        load_scenario(data=f"disturbances: [{item}]")
    assert "\n" not in str(info.value)


def test_a_disturbance_on_an_unknown_body_fails_at_build():
    scenario = load_scenario(data="disturbances: [{time: 1.0, body: no_such_link}]")
    with pytest.raises(ScenarioError, match="disturbances\\[0\\].body: .*no_such_link"):
        build_station(scenario)


def test_the_pushed_bodies_are_checked_before_any_build():
    """check_disturbance_bodies asks the scenario's own world (the payload is a body
    once there is one), as walk() does before its pre-training."""
    from atlas_drake.sim.station import check_disturbance_bodies

    push = "disturbances: [{time: 1.0, body: payload}]"
    with pytest.raises(ScenarioError, match="no body named 'payload'"):
        check_disturbance_bodies(load_scenario(data=push))
    check_disturbance_bodies(load_scenario(data=push + "\nmodel_error: {payload_mass: 5}"))
    check_disturbance_bodies(load_scenario(data="disturbances: [{time: 1.0, body: l_foot}]"))


def _free_atlas_with(disturbances):
    """Atlas floating with no ground, zero torques, the pushes connected."""
    scenario = Scenario()
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(scenario.plant_config, builder)
    model = robot.add_atlas(plant, scenario.model_url, with_ground=False)
    plant.Finalize()
    model.finalize(plant)
    source = builder.AddSystem(DisturbanceSource(plant, disturbances))
    builder.Connect(
        source.GetOutputPort("applied_spatial_force"), plant.get_applied_spatial_force_input_port()
    )
    zeros = builder.AddSystem(ConstantVectorSource(np.zeros(30)))
    builder.Connect(zeros.get_output_port(), plant.get_actuation_input_port(model.instance))
    return builder.Build(), plant, source, model


def test_source_outputs_the_push_only_inside_its_window():
    push = Disturbance(
        time=1.0, duration=0.1, body="utorso", force=[50, 0, 0], point=[0, 0, 0.2], torque=[1, 2, 3]
    )
    _, plant, source, _ = _free_atlas_with([push])
    ctx = source.CreateDefaultContext()
    forces, wrench = (
        source.GetOutputPort("applied_spatial_force"),
        source.GetOutputPort("disturbance_wrench"),
    )
    for t, active in ((0.999, False), (1.0, True), (1.05, True), (1.0999, True), (1.1, False)):
        ctx.SetTime(t)
        out = forces.Eval(ctx)
        assert len(out) == int(active), t
        np.testing.assert_array_equal(wrench.Eval(ctx), [1, 2, 3, 50, 0, 0] if active else 0)
    ctx.SetTime(1.05)
    (f,) = forces.Eval(ctx)
    assert f.body_index == plant.GetBodyByName("utorso").index()
    np.testing.assert_array_equal(f.p_BoBq_B, [0, 0, 0.2])
    np.testing.assert_array_equal(f.F_Bq_W.translational(), [50, 0, 0])
    np.testing.assert_array_equal(f.F_Bq_W.rotational(), [1, 2, 3])


def test_the_plant_receives_the_impulse():
    """A 100 N, 0.1 s push on a floating Atlas (no ground) gives it 10 N s of forward
    momentum (its CoM 10 N s / m of velocity)."""
    push = Disturbance(time=0.05, duration=0.1, body="utorso", force=[100, 0, 0])
    diagram, plant, _, model = _free_atlas_with([push])
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.2)
    ctx = plant.GetMyContextFromRoot(simulator.get_context())
    mass = plant.CalcTotalMass(ctx, [model.instance])
    v_com = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx, [model.instance])
    assert mass * v_com[0] == pytest.approx(10.0, rel=1e-3)
    assert abs(mass * v_com[1]) < 1e-2

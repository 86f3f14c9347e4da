"""The instruments and the state estimator, each on its own (FixValue, Eval), then in the
station; model error in the simulated plant only."""

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults

from atlas_drake.sensing.config import SensorsConfig
from atlas_drake.sensing.estimator import StateEstimator
from atlas_drake.sensing.sensors import NOISE_SIZE, Instruments
from atlas_drake.sim.scenario import Scenario, load_scenario
from atlas_drake.sim.station import build_station, make_simulator

DT = 1e-3


def _x0(atlas):
    return np.concatenate([atlas.q_nominal, np.zeros(atlas.plant.num_velocities())])


def _instruments(atlas, config, noise):
    dut = Instruments(atlas.plant, atlas.model, config, DT)
    ctx = dut.CreateDefaultContext()
    dut.GetInputPort("true_state").FixValue(ctx, _x0(atlas))
    dut.GetInputPort("contact_results").FixValue(ctx, AbstractValue.Make(ContactResults()))
    dut.GetInputPort("gyro").FixValue(ctx, [0.1, -0.2, 0.3])
    dut.GetInputPort("accelerometer").FixValue(ctx, [0.0, 0.0, 9.81])
    dut.GetInputPort("noise").FixValue(ctx, noise)
    return dut, ctx


def test_instruments_without_noise_read_the_truth(atlas):
    config = SensorsConfig(noise_scale=0.0, encoder_resolution=0.0)
    dut, ctx = _instruments(atlas, config, np.ones(NOISE_SIZE))
    read = {p: dut.GetOutputPort(p).Eval(ctx) for p in ("joint_positions", "imu_orientation")}
    np.testing.assert_allclose(read["joint_positions"], atlas.q_nominal[atlas.model.q_index])
    np.testing.assert_allclose(read["imu_orientation"], atlas.q_nominal[:4], atol=1e-12)
    np.testing.assert_allclose(
        dut.GetOutputPort("imu_angular_velocity").Eval(ctx), [0.1, -0.2, 0.3]
    )
    np.testing.assert_allclose(dut.GetOutputPort("foot_wrenches").Eval(ctx), np.zeros(12))


def test_instruments_add_each_noise_with_its_level_and_quantise(atlas):
    config = SensorsConfig(noise_scale=2.0, encoder_resolution=0.0)
    dut, ctx = _instruments(atlas, config, np.ones(NOISE_SIZE))
    q = dut.GetOutputPort("joint_positions").Eval(ctx)
    np.testing.assert_allclose(q - atlas.q_nominal[atlas.model.q_index], 2 * config.encoder_noise)
    v = dut.GetOutputPort("joint_velocities").Eval(ctx)
    np.testing.assert_allclose(v, 2 * config.velocity_noise)
    f = dut.GetOutputPort("foot_wrenches").Eval(ctx)
    np.testing.assert_allclose(f[3:6], 2 * config.force_noise)
    np.testing.assert_allclose(f[0:3], 2 * config.torque_noise)
    np.testing.assert_allclose(dut.GetOutputPort("foot_normal_forces").Eval(ctx), f[[5, 11]])
    coarse = SensorsConfig(noise_scale=0.0, encoder_resolution=0.01)
    dut, ctx = _instruments(atlas, coarse, np.zeros(NOISE_SIZE))
    q = dut.GetOutputPort("joint_positions").Eval(ctx)
    np.testing.assert_allclose(q / 0.01, np.round(q / 0.01), atol=1e-9)
    assert np.max(np.abs(q - atlas.q_nominal[atlas.model.q_index])) <= 0.005 + 1e-12


def test_the_attitude_drift_is_a_random_walk_in_the_context(atlas):
    config = SensorsConfig(noise_scale=1.0)
    dut, ctx = _instruments(atlas, config, np.ones(NOISE_SIZE))
    for _ in range(4):
        ctx.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().get_value())
    step = config.attitude_drift * np.sqrt(DT)
    np.testing.assert_allclose(ctx.get_discrete_state().get_vector().get_value(), 4 * step)


def _estimator(atlas, standing=(True, True), accel=(0.0, 0.0, 9.81)):
    config = SensorsConfig()
    dut = StateEstimator(atlas.plant, atlas.model, config, DT, _x0(atlas))
    ctx = dut.CreateDefaultContext()
    qi = atlas.model.q_index
    dut.GetInputPort("joint_positions").FixValue(ctx, atlas.q_nominal[qi])
    dut.GetInputPort("joint_velocities").FixValue(ctx, np.zeros(30))
    dut.GetInputPort("imu_angular_velocity").FixValue(ctx, np.zeros(3))
    dut.GetInputPort("imu_linear_acceleration").FixValue(ctx, accel)
    dut.GetInputPort("imu_orientation").FixValue(ctx, atlas.q_nominal[:4])
    wrenches = np.zeros(12)
    wrenches[5], wrenches[11] = (860.0 if s else 0.0 for s in standing)
    dut.GetInputPort("foot_wrenches").FixValue(ctx, wrenches)
    return dut, ctx


def _steps(dut, ctx, n):
    for _ in range(n):
        ctx.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(ctx).Clone())
    return dut.GetOutputPort("estimated_state").Eval(ctx)


def test_leg_odometry_keeps_a_still_robot_where_it_is(atlas):
    dut, ctx = _estimator(atlas)
    x = _steps(dut, ctx, 20)
    np.testing.assert_allclose(x, _x0(atlas), atol=1e-9)


def test_without_contact_the_imu_carries_the_velocity(atlas):
    dut, ctx = _estimator(atlas, standing=(False, False), accel=(1.0, 0.0, 9.81))
    x = _steps(dut, ctx, 10)
    nq = atlas.plant.num_positions()
    np.testing.assert_allclose(x[nq + 3 : nq + 6], [10 * DT * 1.0, 0.0, 0.0], atol=1e-12)
    assert x[4] > atlas.q_nominal[4]  # and the position moves with it


def test_a_noisy_stand_is_estimated_and_seeded():
    scenario = load_scenario(data="sensors: {mode: noisy}")
    station = build_station(scenario)
    assert station.estimator is not None and "estimated_state" in station.loggers
    finals = []
    for _ in range(2):
        simulator = make_simulator(station)
        simulator.AdvanceTo(0.3)
        _, x = station.log("state", simulator.get_context())
        _, xe = station.log("estimated_state", simulator.get_context())
        finals.append(xe[-1])
        assert np.max(np.abs(xe[-1, 4:7] - x[-1, 4:7])) < 0.005  # pelvis within 5 mm
        forces = station.diagram.GetSubsystemByName("instruments").GetOutputPort(
            "foot_normal_forces"
        )
        total = forces.Eval(forces.get_system().GetMyContextFromRoot(simulator.get_context()))
        assert sum(total) == pytest.approx(175.118 * 9.81, rel=0.05)
    np.testing.assert_array_equal(finals[0], finals[1])  # the same seed, the same noise
    assert build_station(load_scenario(data="sensors: {mode: perfect}")).estimator is None


def test_model_error_changes_the_simulated_robot_only():
    text = "model_error: {payload_mass: 20, mass_scale: {legs: 1.1}}"
    station = build_station(load_scenario(data=text))
    ctx = station.plant.CreateDefaultContext()
    nominal = station.control_plant.CreateDefaultContext()
    instance = [station.model.instance]
    world_mass = station.plant.CalcTotalMass(ctx, instance)
    model_mass = station.control_plant.CalcTotalMass(nominal, instance)
    legs = sum(
        station.control_plant.GetBodyByName(f"{p}_{n}").default_mass()
        for p in "lr"
        for n in ("uglut", "lglut", "uleg", "lleg", "talus", "foot")
    )
    assert model_mass == pytest.approx(175.117964)
    assert world_mass == pytest.approx(model_mass + 20.0 + 0.1 * legs)
    assert Scenario().model_error.nominal
    plain = build_station(Scenario())
    assert plain.control_plant is plain.plant

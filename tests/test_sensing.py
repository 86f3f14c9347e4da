"""The instruments and the state estimator, each on its own (FixValue, Eval), then in the
station; model error in the simulated plant only."""

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce

from atlas_drake.robot.contact import SIDES
from atlas_drake.sensing.config import SensorsConfig
from atlas_drake.sensing.estimator import StateEstimator
from atlas_drake.sensing.sensors import (
    GRAVITY_W,
    NOISE_SIZE,
    AnkleForceTorque,
    Instruments,
)
from atlas_drake.sim.scenario import Scenario, load_scenario
from atlas_drake.sim.station import build_station, make_simulator

DT = 1e-3  # the plant step [s]
PERIOD = SensorsConfig().period  # the sensing cycle [s]


def _x0(atlas):
    return np.concatenate([atlas.q_nominal, np.zeros(atlas.plant.num_velocities())])


def _hanging_feet(atlas):
    """(reaction forces, body poses): every body at the world origin, each foot held
    still in the air by its ankle (the ankle's wrench balances the foot's weight)."""
    plant = atlas.plant
    reactions = [SpatialForce(np.zeros(6)) for _ in range(plant.num_joints())]
    for side in SIDES:
        foot = atlas.model.foot(plant, side)
        ankle = AnkleForceTorque(plant, atlas.model, side)
        weight = foot.default_mass() * GRAVITY_W
        reactions[ankle.joint_index] = SpatialForce(-np.cross(foot.default_com(), weight), -weight)
    return reactions, [RigidTransform() for _ in range(plant.num_bodies())]


def _instruments(atlas, config, noise):
    dut = Instruments(atlas.plant, atlas.model, config, DT)
    ctx = dut.CreateDefaultContext()
    _fix_inputs(atlas, dut, ctx, noise)
    dut.ExecuteForcedEvents(ctx)  # a sample at these inputs
    return dut, ctx


def _fix_inputs(atlas, dut, ctx, noise):
    dut.GetInputPort("true_state").FixValue(ctx, _x0(atlas))
    reactions, poses = _hanging_feet(atlas)
    for name, value in (("reaction_forces", reactions), ("body_poses", poses)):
        port = dut.GetInputPort(name)
        allocated = port.Allocate()
        allocated.set_value(value)
        port.FixValue(ctx, allocated)
    dut.GetInputPort("gyro").FixValue(ctx, [0.1, -0.2, 0.3])
    dut.GetInputPort("accelerometer").FixValue(ctx, [0.0, 0.0, 9.81])
    dut.GetInputPort("noise").FixValue(ctx, noise)


def test_instruments_without_noise_read_the_truth(atlas):
    config = SensorsConfig(noise_scale=0.0, encoder_resolution=0.0)
    dut, ctx = _instruments(atlas, config, np.ones(NOISE_SIZE))
    read = {p: dut.GetOutputPort(p).Eval(ctx) for p in ("joint_positions", "imu_orientation")}
    np.testing.assert_allclose(read["joint_positions"], atlas.q_nominal[atlas.model.q_index])
    np.testing.assert_allclose(read["imu_orientation"], atlas.q_nominal[:4], atol=1e-12)
    np.testing.assert_allclose(
        dut.GetOutputPort("imu_angular_velocity").Eval(ctx), [0.1, -0.2, 0.3]
    )
    # Feet in the air: the ankle sensors, weight compensated, read no ground wrench.
    np.testing.assert_allclose(
        dut.GetOutputPort("foot_wrenches").Eval(ctx), np.zeros(12), atol=1e-12
    )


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


def test_the_attitude_drift_is_a_random_walk_and_the_readings_are_held(atlas):
    from pydrake.systems.analysis import Simulator

    config = SensorsConfig(noise_scale=1.0, encoder_resolution=0.0)
    dut = Instruments(atlas.plant, atlas.model, config, DT)
    simulator = Simulator(dut)
    ctx = simulator.get_mutable_context()
    _fix_inputs(atlas, dut, ctx, np.ones(NOISE_SIZE))
    simulator.Initialize()  # a sample, the drift not stepped
    joints = dut.GetOutputPort("joint_positions")
    q0 = joints.Eval(ctx).copy()
    x = _x0(atlas)
    x[atlas.model.q_index[0]] += 0.1  # the first joint moves ...
    dut.GetInputPort("true_state").FixValue(ctx, x)
    simulator.AdvanceTo(PERIOD - DT)  # ... before the first sensing instant: held
    np.testing.assert_array_equal(joints.Eval(ctx), q0)
    simulator.AdvanceTo(4 * PERIOD - 0.5 * DT)  # 4 sensing instants
    assert joints.Eval(ctx)[0] == pytest.approx(q0[0] + 0.1)
    step = config.attitude_drift * np.sqrt(PERIOD)  # one random-walk step per cycle
    np.testing.assert_allclose(ctx.get_discrete_state(0).get_value(), 4 * step)


def _estimator(atlas, standing=(True, True), accel=(0.0, 0.0, 9.81)):
    config = SensorsConfig()
    dut = StateEstimator(atlas.plant, atlas.model, config, _x0(atlas), DT)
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
    """n sensing cycles: the estimator's update of each."""
    for k in range(n):
        ctx.SetTime((k + 1) * PERIOD - 0.75 * DT)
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
    np.testing.assert_allclose(x[nq + 3 : nq + 6], [10 * PERIOD * 1.0, 0.0, 0.0], atol=1e-12)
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


def test_each_cycle_senses_then_solves_between_two_plant_steps():
    """The pipeline of robot.cycle in the station: the estimate of the state the plant's
    step to k P gave, then the solve from that estimate, both before the step at k P."""
    scenario = load_scenario(data="sensors: {noise_scale: 0.0, encoder_resolution: 0.0}")
    station = build_station(scenario)
    simulator = make_simulator(station)
    root = simulator.get_context()
    plant, controller, estimator = station.plant, station.controller, station.estimator
    ctx = {s: s.GetMyContextFromRoot(root) for s in (plant, controller, estimator)}
    qi = station.model.q_index
    u_before = None
    for k in (3, 4):
        simulator.AdvanceTo(k * PERIOD - 0.5 * DT)  # sensed, not yet solved
        q = plant.GetPositions(ctx[plant], station.model.instance)
        estimate = estimator.GetOutputPort("estimated_state").Eval(ctx[estimator])
        np.testing.assert_array_equal(estimate[qi], q[qi])  # the joints, read exactly
        last = controller.last_solve(ctx[controller])
        assert last["solve_time"] == pytest.approx((k - 1) * PERIOD - 0.25 * DT)
        simulator.AdvanceTo(k * PERIOD - 0.125 * DT)  # solved, the plant not stepped
        assert np.array_equal(plant.GetPositions(ctx[plant], station.model.instance), q)
        last = controller.last_solve(ctx[controller])
        assert last["solve_time"] == pytest.approx(k * PERIOD - 0.25 * DT)
        np.testing.assert_array_equal(last["x"], estimate)
        u = plant.get_actuation_input_port(station.model.instance).Eval(ctx[plant]).copy()
        if u_before is not None:  # the plant steps on this cycle's torques, not the last's
            assert not np.array_equal(u, u_before)
        u_before = u
    with pytest.raises(Exception, match="sensors.period .* whole multiple"):
        load_scenario(data="sensors: {period: 0.0025}").validate()
    with pytest.raises(Exception, match="solve_period .* whole multiple of sensors.period"):
        load_scenario(data="sensors: {period: 0.003}").validate()


def _contact_wrenches_S(station, context) -> dict:
    """side -> the ground's wrench on the foot about So, in S, summed from the plant's
    point contacts (the truth the ankle sensors are checked against)."""
    plant, model = station.plant, station.model
    feet = {model.foot(plant, s).index(): s for s in SIDES}
    out = {s: np.zeros(6) for s in SIDES}
    X_WS = {s: model.sole_frame(plant, s).CalcPoseInWorld(context) for s in SIDES}
    results = plant.get_contact_results_output_port().Eval(context)
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        a, b = info.bodyA_index(), info.bodyB_index()
        side, sign = (feet[a], -1.0) if a in feet else (feet.get(b), 1.0)
        if side is None:
            continue
        f_W = sign * info.contact_force()
        r_W = info.contact_point() - X_WS[side].translation()
        R_SW = X_WS[side].rotation().matrix().T
        out[side] += np.concatenate([R_SW @ np.cross(r_W, f_W), R_SW @ f_W])
    return out


def test_the_ankle_sensors_read_the_ground_wrench_of_a_standing_robot():
    scenario = load_scenario(data="sensors: {mode: noisy, noise_scale: 0}")
    station = build_station(scenario)
    simulator = make_simulator(station)
    instruments = station.diagram.GetSubsystemByName("instruments")
    for t in (0.2, 0.6):
        simulator.AdvanceTo(t)
        root = simulator.get_context()
        read = instruments.GetOutputPort("foot_wrenches").Eval(
            instruments.GetMyContextFromRoot(root)
        )
        truth = _contact_wrenches_S(station, station.plant.GetMyContextFromRoot(root))
        for i, side in enumerate(SIDES):
            assert truth[side][5] > 300.0  # standing on it
            np.testing.assert_allclose(read[6 * i : 6 * i + 6], truth[side], atol=0.1)


@pytest.mark.parametrize("text, sigma", [("{}", 0.5), ("sensors: {noise_scale: 3}", 1.5)])
def test_the_walk_sets_the_touchdown_threshold_from_the_force_noise(text, sigma):
    """The planner of a walk confirms touch-down at five sigma of the F/T normal-force
    noise, or the configured 5 N where that is more."""
    from atlas_drake.sim.walk_diagram import walk_targets

    scenario = load_scenario(data=text)
    assert scenario.sensors.normal_force_noise() == pytest.approx(sigma)
    station = build_station(scenario, walk_targets({}, np.random.default_rng(0)))
    planner = station.targets.GetSubsystemByName("planner")
    assert planner.touchdown_force == pytest.approx(max(5.0, 5.0 * sigma))
    exact = load_scenario(data="sensors: {mode: perfect, noise_scale: 3}").sensors
    assert exact.normal_force_noise() == 0.0

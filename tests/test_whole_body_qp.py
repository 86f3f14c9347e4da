"""WholeBodyQpController on its own: FixValue the inputs, Eval, check the physics; and
its formulation and solver alone, on a hand-made robot without Drake.

The physics checks do not reuse the controller's algebra: the output torques are fed
to the constrained forward dynamics (stance soles held still) computed here from M,
C v - tau_g, the joint damping and the sole Jacobians; the formulation's QP is checked
against its cost as written and a KKT solve built here.
"""

import numpy as np
import pytest
from conftest import rolled_about_sole
from pydrake.multibody.tree import JacobianWrtVariable

from atlas_drake.control.qp_formulation import rotation_error
from atlas_drake.control.whole_body_qp import (
    DIAGNOSTIC_NAMES,
    SOLVER_QP,
    SOLVER_QP_FAILED,
    WholeBodyQpController,
    stance_wrench_feasible,
)
from atlas_drake.robot.contact import SOLE, SupportMode
from atlas_drake.sim.scenario import Scenario, ScenarioError, load_scenario

G = 9.81


def _diag(values):
    return dict(zip(DIAGNOSTIC_NAMES, values, strict=True))


def _make(atlas, scenario=None):
    config = (scenario or Scenario()).controller
    dut = WholeBodyQpController(atlas.plant, atlas.model, config, atlas.q_nominal)
    return dut, dut.CreateDefaultContext()


def _fix(dut, ctx, x, desired, support):
    """Fixes the inputs and solves at them (the controller's forced discrete update)."""
    dut.GetInputPort("estimated_state").FixValue(ctx, x)
    dut.GetInputPort("desired_state").FixValue(ctx, desired)
    dut.GetInputPort("support_mode").FixValue(ctx, [float(support)])
    _solve(dut, ctx)


def _solve(dut, ctx):
    """A solve at the context's inputs, applied to its state (torques, solve record)."""
    dut.ExecuteForcedEvents(ctx)


def _at_rest(atlas, q=None):
    q = atlas.q_nominal if q is None else q
    return np.concatenate([q, np.zeros(atlas.plant.num_velocities())])


def _hold(atlas, q=None):
    q = atlas.q_nominal if q is None else q
    return np.concatenate([q[atlas.model.q_index], np.zeros(30)])


def _forward_dynamics(atlas, x, u, stance):
    """(v', [F_S per stance sole, at So in S]) under torques u with the soles held."""
    plant, m = atlas.plant, atlas.model
    ctx = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(ctx, x)
    M = plant.CalcMassMatrix(ctx)
    v = x[plant.num_positions() :]
    h = plant.CalcBiasTerm(ctx) - plant.CalcGravityGeneralizedForces(ctx)
    for name in m.joint_names:
        joint = plant.GetJointByName(name, m.instance)
        h[joint.velocity_start()] += joint.default_damping() * v[joint.velocity_start()]
    kV, W = JacobianWrtVariable.kV, plant.world_frame()
    Js, bias = [], []
    for side in stance:
        S = m.sole_frame(plant, side)
        Js.append(plant.CalcJacobianSpatialVelocity(ctx, kV, S, np.zeros(3), W, S))
        bias.append(plant.CalcBiasSpatialAcceleration(ctx, kV, S, np.zeros(3), W, S).get_coeffs())
    nv, k = plant.num_velocities(), 6 * len(stance)
    Jc = np.vstack(Js)
    KKT = np.block([[M, -Jc.T], [Jc, np.zeros((k, k))]])
    rhs = np.concatenate([plant.MakeActuationMatrix() @ u - h, -np.concatenate(bias)])
    sol = np.linalg.solve(KKT, rhs)
    return sol[:nv], [sol[nv + 6 * i : nv + 6 * i + 6] for i in range(len(stance))]


def test_standing_torques_hold_the_robot_with_feasible_contact_wrenches(atlas):
    dut, ctx = _make(atlas)
    x = _at_rest(atlas)
    _fix(dut, ctx, x, _hold(atlas), SupportMode.DOUBLE)
    u = dut.GetOutputPort("actuation").Eval(ctx)
    d = _diag(dut.GetOutputPort("diagnostics").Eval(ctx))
    assert d["qp_status"] == 1 and d["solver"] == SOLVER_QP and d["feasible"] == 1.0
    assert d["qp_solve_failures"] == 0
    vdot, (F_l, F_r) = _forward_dynamics(atlas, x, u, ("left", "right"))
    # At the posture it is asked to hold, the robot does not accelerate...
    assert np.abs(vdot).max() < 1e-2  # [rad/s^2, m/s^2]: the regularisation's shrinkage
    # ... and the soles carry its weight, each with its CoP inside the sole.
    mass = atlas.plant.CalcTotalMass(atlas.plant.CreateDefaultContext())
    assert F_l[5] + F_r[5] == pytest.approx(mass * G, rel=1e-3)
    for F in (F_l, F_r):
        assert F[5] > 0.3 * mass * G
        cop_x, cop_y = -F[1] / F[5], F[0] / F[5]
        assert abs(cop_x) < 0.5 * SOLE.length and abs(cop_y) < 0.5 * SOLE.width
    # The diagnostics report the same implied wrenches (independent physics above).
    np.testing.assert_allclose([d[f"left_{c}"] for c in ("f_x", "f_y", "f_z")], F_l[3:], atol=1e-6)
    np.testing.assert_allclose([d[f"right_{c}"] for c in ("tau_x", "tau_y")], F_r[:2], atol=1e-6)
    assert d["com_error"] < 1e-9 and d["pelvis_orientation_error"] < 1e-9
    assert d["residual"] < 1e-6
    assert np.all(np.abs(u) <= atlas.model.effort_limits)


def test_single_support_moves_the_com_toward_the_stance_sole_within_the_sole(atlas):
    """Standing on the left sole with the CoM between the feet: the robot must fall
    toward the right; the QP asks for what the left sole can give (CoP inside it),
    so the implied wrench stays feasible and the CoM task reports what it misses."""
    x = _at_rest(atlas)
    cop_margin = Scenario().controller.whole_body_qp.cop_margin
    assert cop_margin > 0.0
    # With the default floor on the edge forces (min_normal_force spread over all the
    # corners) the CoP stays a little further in than the corners themselves.
    dut, ctx = _make(atlas)
    _fix(dut, ctx, x, _hold(atlas), SupportMode.LEFT)
    margin = _diag(dut.GetOutputPort("diagnostics").Eval(ctx))["left_cop_margin"]
    assert cop_margin < margin < cop_margin + 2e-3
    scenario = Scenario()
    scenario.controller.whole_body_qp.min_normal_force = 0.0
    dut, ctx = _make(atlas, scenario)
    _fix(dut, ctx, x, _hold(atlas), SupportMode.LEFT)
    u = dut.GetOutputPort("actuation").Eval(ctx)
    d = _diag(dut.GetOutputPort("diagnostics").Eval(ctx))
    assert d["qp_status"] == 1 and d["feasible"] == 1.0
    assert d["left_in_stance"] == 1.0 and d["right_in_stance"] == 0.0
    _, (F_l,) = _forward_dynamics(atlas, x, u, ("left",))
    # The CoP stays cop_margin inside the sole's edge, where the QP's corners are.
    assert d["left_cop_margin"] == pytest.approx(cop_margin, abs=1e-4)
    # The CoM cannot be held where it is: the CoM acceleration task is not met.
    assert d["com_accel_task_error"] > 0.1  # [m/s^2]
    assert -F_l[1] / F_l[5] == pytest.approx(d["left_cop_x"], abs=1e-6)
    # Without the margin the same demand puts the CoP on the edge itself.
    scenario.controller.whole_body_qp.cop_margin = 0.0
    dut, ctx = _make(atlas, scenario)
    _fix(dut, ctx, x, _hold(atlas), SupportMode.LEFT)
    assert _diag(dut.GetOutputPort("diagnostics").Eval(ctx))["left_cop_margin"] < 1e-4


@pytest.mark.parametrize("yaw", [0.0, 0.6])
def test_references_anchor_at_the_level_sole_when_the_stance_foot_rolls(atlas, yaw):
    """The robot (turned by yaw on its left sole) tipped 10 deg about that sole's x axis
    (a foot rolling onto its edge): the commanded CoM is where the posture puts it with
    that sole flat on the ground and its heading kept (the plan), not 0.15 m out with
    the tipped sole."""
    plant, model = atlas.plant, atlas.model
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, rolled_about_sole(plant, model, atlas.q_nominal, "left", 0.0, yaw))
    p_WCm_flat = plant.CalcCenterOfMassPositionInWorld(ctx)
    q = rolled_about_sole(plant, model, atlas.q_nominal, "left", np.radians(-10.0), yaw)
    plant.SetPositions(ctx, q)
    p_WCm_tipped = plant.CalcCenterOfMassPositionInWorld(ctx)
    assert np.linalg.norm(p_WCm_tipped[:2] - p_WCm_flat[:2]) > 0.1  # the tip moves the CoM
    dut, dctx = _make(atlas)
    _fix(dut, dctx, _at_rest(atlas, q), _hold(atlas), SupportMode.LEFT)
    d = _diag(dut.GetOutputPort("diagnostics").Eval(dctx))
    assert d["com_desired_x"] == pytest.approx(p_WCm_flat[0], abs=1e-9)
    assert d["com_desired_y"] == pytest.approx(p_WCm_flat[1], abs=1e-9)


def test_impossible_com_demand_is_reported_not_hidden(atlas):
    """A commanded CoM 0.3 m ahead (a torso bent far forward) with a heavy CoM weight:
    the contacts stay feasible, and the CoM error and unmet acceleration are reported."""
    scenario = Scenario()
    scenario.controller.whole_body_qp.com_weight = 1e4
    # No floor on the corners' forces, so the CoP can reach the corners' edge itself.
    scenario.controller.whole_body_qp.min_normal_force = 0.0
    dut, ctx = _make(atlas, scenario)
    q = atlas.q_nominal.copy()
    desired = _hold(atlas)
    desired[atlas.model.index("back_bky")] = 0.9  # torso pitched forward
    _fix(dut, ctx, _at_rest(atlas, q), desired, SupportMode.DOUBLE)
    d = _diag(dut.GetOutputPort("diagnostics").Eval(ctx))
    assert d["qp_status"] == 1
    assert d["com_error_x"] > 0.1
    assert d["com_accel_task_error"] > 1.0  # [m/s^2] asked and not given
    assert d["feasible"] == 1.0  # what it does give, the soles can give
    # At the toes' edge the QP allows: cop_margin inside the sole's.
    cop_margin = scenario.controller.whole_body_qp.cop_margin
    assert min(d["left_cop_margin"], d["right_cop_margin"]) == pytest.approx(cop_margin, abs=1e-4)


def test_infeasible_torque_limits_fail_the_solve_hold_the_last_torques_and_count(atlas):
    scenario = Scenario()
    scenario.controller.effort_limit_scale = 0.01  # cannot hold the robot up
    dut, ctx = _make(atlas, scenario)
    _fix(dut, ctx, _at_rest(atlas), _hold(atlas), SupportMode.DOUBLE)
    u = dut.GetOutputPort("actuation").Eval(ctx)
    d = _diag(dut.GetOutputPort("diagnostics").Eval(ctx))
    assert d["qp_status"] < 0 and d["solver"] == SOLVER_QP_FAILED
    assert d["qp_solve_failures"] == 1
    np.testing.assert_array_equal(u, np.zeros(30))  # no earlier torques: zeros held
    # The diagnostics judge the torques actually sent (zeros), not a QP solution.
    _, (F_l, F_r) = _forward_dynamics(atlas, _at_rest(atlas), u, ("left", "right"))
    np.testing.assert_allclose([d["left_f_z"], d["right_f_z"]], [F_l[5], F_r[5]], rtol=1e-9)
    assert d["residual"] != d["residual"]  # NaN: no QP solution this tick
    assert dut.solve_failures(ctx) == 1
    # A second solve fails too and is counted.
    x = _at_rest(atlas)
    x[-1] = 1e-3
    dut.GetInputPort("estimated_state").FixValue(ctx, x)
    _solve(dut, ctx)
    assert _diag(dut.GetOutputPort("diagnostics").Eval(ctx))["qp_solve_failures"] == 2


def test_rotation_error_is_the_rotation_vector():
    from pydrake.math import RotationMatrix

    for axis, angle in (([0, 0, 1], 0.3), ([1, 1, 0], 1.2), ([0, 1, 0], 3.0), ([1, 0, 0], 0.0)):
        a = np.array(axis, float) / np.linalg.norm(axis)
        from pydrake.common.eigen_geometry import AngleAxis

        R = RotationMatrix(AngleAxis(angle, a)).matrix()
        np.testing.assert_allclose(rotation_error(R), angle * a, atol=1e-9)


def test_whole_body_qp_is_the_default_and_its_config_is_validated():
    assert Scenario().controller.mode == "whole_body_qp"
    with pytest.raises(ScenarioError, match=r"whole_body_qp.com_weight must be in \[0, 10000\]"):
        load_scenario(data="controller: {whole_body_qp: {com_weight: -1.0}}")
    with pytest.raises(ScenarioError, match=r"whole_body_qp.force_weight must be in \(0, 1\]"):
        load_scenario(data="controller: {whole_body_qp: {force_weight: 0.0}}")
    with pytest.raises(ScenarioError, match="whole_body_qp.com_kp must be finite"):
        load_scenario(data="controller: {whole_body_qp: {com_kp: .nan}}")
    with pytest.raises(ScenarioError, match=r"whole_body_qp.cop_margin must be in \[0, 0.05\] m"):
        load_scenario(data="controller: {whole_body_qp: {cop_margin: 0.07}}")
    # The default penalty band is 0.03 m: a CoP margin of 0.04 m exceeds it.
    with pytest.raises(ScenarioError, match="cop_margin .* must not exceed safety.penalty_band"):
        load_scenario(data="controller: {whole_body_qp: {cop_margin: 0.04}}")
    # A wider penalty band admits it; so does a baseline controller (no QP).
    load_scenario(data="{controller: {whole_body_qp: {cop_margin: 0.04}}, "
                  "safety: {penalty_band_width: 0.04}}")  # fmt: skip
    load_scenario(data="controller: {mode: computed_torque, whole_body_qp: {cop_margin: 0.04}}")


def test_between_solves_the_torques_are_held_and_judged_at_the_later_estimate(atlas):
    dut, ctx = _make(atlas)
    x = _at_rest(atlas)
    _fix(dut, ctx, x, _hold(atlas), SupportMode.DOUBLE)
    diagnostics, actuation = dut.GetOutputPort("diagnostics"), dut.GetOutputPort("actuation")
    first = _diag(diagnostics.Eval(ctx))
    u = actuation.Eval(ctx).copy()
    assert first["qp_held"] == 0.0  # judged at the estimate it solved from
    x2 = x.copy()
    x2[-1] = 0.1  # a new estimate, not solved for yet
    dut.GetInputPort("estimated_state").FixValue(ctx, x2)
    held = _diag(diagnostics.Eval(ctx))
    assert held["qp_held"] == 1.0
    assert (
        held["qp_iterations"] == first["qp_iterations"] and held["com_error"] == first["com_error"]
    )
    np.testing.assert_array_equal(actuation.Eval(ctx), u)  # the state: no solve on a read
    # The held torques' wrench at the new estimate (independent physics), not the solve's.
    _, (F_l, F_r) = _forward_dynamics(atlas, x2, u, ("left", "right"))
    np.testing.assert_allclose([held["left_f_z"], held["right_f_z"]], [F_l[5], F_r[5]], rtol=1e-9)
    assert abs(held["left_f_z"] - first["left_f_z"]) > 1e-4  # [N]: 5e-4 measured
    assert len(dut.tick_times_us) == 1
    _solve(dut, ctx)  # solved again, for the new estimate
    assert _diag(diagnostics.Eval(ctx))["qp_held"] == 0.0
    assert not np.array_equal(actuation.Eval(ctx), u)
    assert len(dut.stage_times_us) == 2


def test_standing_robot_survives_a_25_n_s_push_on_the_torso():
    """Closed loop (build_station, the scenario's disturbance): 250 N for 0.1 s forward
    on the utorso; the robot stands, the CoM comes back near its target."""
    from atlas_drake.control.whole_body_qp import WholeBodyQpController as Dut
    from atlas_drake.sim.disturbances import Disturbance
    from atlas_drake.sim.station import build_station, make_simulator

    scenario = Scenario()
    scenario.disturbances = [
        Disturbance(time=0.2, duration=0.1, body="utorso", force=[250.0, 0.0, 0.0])
    ]
    station = build_station(scenario)
    assert isinstance(station.controller, Dut)
    simulator = make_simulator(station)
    simulator.AdvanceTo(1.5)
    context = simulator.get_context()
    _, x = station.log("state", context)
    t, d = station.log("diagnostics", context)
    _, wrench = station.log("disturbance_wrench", context)
    assert wrench[:, 3].max() == pytest.approx(250.0)  # the push was applied
    col = {n: i for i, n in enumerate(DIAGNOSTIC_NAMES)}
    assert x[:, 6].min() > 0.8  # the pelvis stays up
    assert d[:, col["com_error"]].max() > 0.005  # the push moved the CoM ...
    assert d[-1, col["com_error"]] < 0.01  # ... and it came back
    assert d[:, col["feasible"]].min() == 1.0
    assert d[-1, col["qp_solve_failures"]] == 0


def test_make_controller_picks_the_controller_by_mode(atlas):
    from atlas_drake.control.computed_torque import ComputedTorqueController
    from atlas_drake.sim.station import make_controller

    for mode, cls in (
        ("whole_body_qp", WholeBodyQpController),
        ("computed_torque", ComputedTorqueController),
        ("pd_gravity", ComputedTorqueController),
    ):
        config = Scenario().controller
        config.mode = mode
        dut = make_controller(atlas.plant, atlas.model, config, atlas.q_nominal)
        assert type(dut) is cls
        names = [dut.get_input_port(i).get_name() for i in range(dut.num_input_ports())]
        assert names == ["estimated_state", "desired_state", "desired_acceleration", "support_mode"]
        assert dut.GetOutputPort("diagnostics").size() == len(dut.diagnostic_names)


def test_double_support_with_the_com_over_one_sole_unloads_the_other_to_the_floor(atlas):
    """The CoM 4 cm outboard of the left sole's centre in double support: the right foot's force
    regularisation (its load share 0) unloads it (as before a lift-off) down to
    min_normal_force, which keeps it pressed on the ground (without the floor it gets
    no force at all, and nothing holds it), and the left one carries the weight; the
    implied wrenches are feasible."""
    from atlas_drake.kinematics.posture import PostureSolver, PostureTasks, sole_poses

    plant, m = atlas.plant, atlas.model
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, atlas.q_nominal)
    soles = sole_poses(plant, ctx, m)
    q = PostureSolver(plant, m).solve(
        atlas.q_nominal, PostureTasks(soles, soles["left"].translation()[:2] + [0.0, 0.04])
    )
    x = _at_rest(atlas, q)
    mass = plant.CalcTotalMass(ctx)
    f_min = Scenario().controller.whole_body_qp.min_normal_force
    assert f_min > 0.0
    right_forces = []
    for floor in (f_min, 0.0):
        scenario = Scenario()
        scenario.controller.whole_body_qp.min_normal_force = floor
        dut, dctx = _make(atlas, scenario)
        _fix(dut, dctx, x, _hold(atlas, q), SupportMode.DOUBLE)
        u = dut.GetOutputPort("actuation").Eval(dctx)
        d = _diag(dut.GetOutputPort("diagnostics").Eval(dctx))
        _, (F_l, F_r) = _forward_dynamics(atlas, x, u, ("left", "right"))
        assert F_l[5] > 0.97 * mass * G
        assert d["feasible"] == 1.0
        right_forces.append(F_r[5])
    assert right_forces[0] == pytest.approx(f_min, abs=0.1 * f_min)
    assert abs(right_forces[1]) < 0.1 * f_min


def test_stance_wrench_feasibility():
    mu = 0.7
    assert stance_wrench_feasible(np.zeros(6), mu)  # unloaded: the cone's apex
    assert stance_wrench_feasible(np.array([0, 0, 0, 0, 0, -1e-4]), mu)  # round-off
    assert not stance_wrench_feasible(np.array([0, 0, 0, 0, 0, -1.0]), mu)  # pulls
    assert not stance_wrench_feasible(np.array([0, 0, 0, 0.5, 0, 1e-4]), mu)  # slides
    hx = 0.5 * SOLE.length
    on_toe = np.array([0, -hx * 100.0, 0, 0, 0, 100.0])  # CoP on the toe edge
    assert stance_wrench_feasible(on_toe, mu)
    assert not stance_wrench_feasible(on_toe * [1, 1.001, 1, 1, 1, 1], mu)  # beyond it
    assert stance_wrench_feasible(np.array([0, -hx * 0.005, 0, 0.0035, 0, 0.005]), mu)
    assert not stance_wrench_feasible(np.array([0, 0, 0, 71.0, 0, 100.0]), mu)  # mu


def test_solves_fall_a_quarter_plant_step_before_each_cycle_and_at_initialization(atlas):
    from pydrake.systems.analysis import Simulator

    dut, ctx = _make(atlas)  # the default: a 10 ms cycle, a 1 ms plant step
    period, dt = 0.01, atlas.plant.time_step()
    assert Scenario().controller.whole_body_qp.solve_period == pytest.approx(period)
    event = dut.GetUniquePeriodicDiscreteUpdateAttribute()
    assert event.period_sec() == pytest.approx(period)
    assert event.offset_sec() == pytest.approx(period - 0.25 * dt)
    simulator = Simulator(dut)
    ctx = simulator.get_mutable_context()
    for name, value in (
        ("estimated_state", _at_rest(atlas)),
        ("desired_state", _hold(atlas)),
        ("support_mode", [float(SupportMode.DOUBLE)]),
    ):
        dut.GetInputPort(name).FixValue(ctx, value)
    simulator.Initialize()  # the first solve
    assert dut.last_solve(ctx)["solve_time"] == 0.0
    u0 = dut.GetOutputPort("actuation").Eval(ctx).copy()
    assert np.abs(u0).max() > 10.0  # [N m]: holding the robot up from the start
    dut.GetInputPort("support_mode").FixValue(ctx, [float(SupportMode.LEFT)])
    simulator.AdvanceTo(period - 0.5 * dt)  # a new mode, not solved for yet
    np.testing.assert_array_equal(dut.GetOutputPort("actuation").Eval(ctx), u0)
    simulator.AdvanceTo(2.2 * period)
    assert dut.last_solve(ctx)["solve_time"] == pytest.approx(2 * period - 0.25 * dt)
    assert dut.last_solve(ctx)["mode"] == float(SupportMode.LEFT)
    assert len(dut.tick_times_us) == 3  # at 0, 9.75 ms and 19.75 ms only
    with pytest.raises(ValueError, match="too short"):
        scenario = Scenario()
        scenario.controller.whole_body_qp.solve_period = 0.2 * dt
        _make(atlas, scenario)


def test_the_first_solve_at_initialization_reads_the_initialized_smoother():
    """In the walk, the controller's first solve (a discrete update at initialization)
    follows the smoother's initialization (an unrestricted one): it tracks the measured
    posture, not the smoother's unset state (zeros: a CoM error of about a metre)."""
    from atlas_drake.control.whole_body_qp import TASK_NAMES
    from atlas_drake.sim.controller_exams import walk_station
    from atlas_drake.sim.station import make_simulator

    scenario = Scenario()
    scenario.gait.steps = 1
    station = walk_station(scenario)
    simulator = make_simulator(station)
    context = station.controller.GetMyContextFromRoot(simulator.get_context())
    last = station.controller.last_solve(context)
    assert last["solve_time"] == 0.0 and last["status"] == 1.0
    assert last["task"][TASK_NAMES.index("com_error")] < 0.005  # [m]


def _smoothed_first_cycle(atlas, step: float) -> np.ndarray:
    """The controller's torques after the first cycle's solve, fed by a TargetSmoother
    whose approved targets are the measured posture plus ``step`` [rad] on every joint
    (at rest, double support, the default 10 ms cycle)."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from atlas_drake.control.smoother import TargetSmoother

    period, dt = Scenario().controller.whole_body_qp.solve_period, atlas.plant.time_step()
    builder = DiagramBuilder()
    qp = builder.AddSystem(
        WholeBodyQpController(atlas.plant, atlas.model, Scenario().controller, atlas.q_nominal)
    )
    smoother = builder.AddSystem(
        TargetSmoother(atlas.model, 10.0, period, atlas.plant.num_positions(), dt)
    )
    builder.Connect(smoother.GetOutputPort("desired_state"), qp.GetInputPort("desired_state"))
    builder.Connect(
        smoother.GetOutputPort("desired_acceleration"), qp.GetInputPort("desired_acceleration")
    )
    for port in ("estimated_state", "support_mode"):
        builder.ExportInput(qp.GetInputPort(port), port)
    builder.ConnectInput("estimated_state", smoother.GetInputPort("estimated_state"))
    builder.ExportInput(smoother.GetInputPort("approved_joint_targets"), "approved")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ctx = simulator.get_mutable_context()
    diagram.GetInputPort("estimated_state").FixValue(ctx, _at_rest(atlas))
    diagram.GetInputPort("support_mode").FixValue(ctx, [float(SupportMode.DOUBLE)])
    targets = _hold(atlas)
    targets[:30] += step
    diagram.GetInputPort("approved").FixValue(ctx, targets)
    simulator.Initialize()  # the smoother starts at the measured posture: no step yet
    simulator.AdvanceTo(period)  # past the first cycle's CONTROL instant, period - dt / 4
    qp_ctx = qp.GetMyContextFromRoot(ctx)
    assert qp.last_solve(qp_ctx)["solve_time"] == pytest.approx(period - 0.25 * dt)
    smoother_time = smoother.GetMyContextFromRoot(ctx).get_discrete_state(0).get_value()[-1]
    assert smoother_time == qp.last_solve(qp_ctx)["solve_time"]  # one instant, exactly
    return qp.GetOutputPort("actuation").Eval(qp_ctx).copy()


def test_a_cycle_solves_for_the_targets_the_smoother_took_at_the_same_instant(atlas):
    """At the CONTROL instant the smoother takes the approval (an unrestricted update)
    before the solve (a discrete one): a new approval moves that cycle's torques. Were
    the solve first, it would see the filter at rest at the measured posture and the
    two torques below would be equal."""
    held = _smoothed_first_cycle(atlas, 0.0)
    moved = _smoothed_first_cycle(atlas, 0.02)
    assert np.abs(moved - held).max() > 1.0  # [N m]: w^2 d = 2 rad/s^2 on every joint


# ------------------------------------------------- the formulation and the solver alone
# A hand-made floating robot, no Drake: the base (6 velocities) and a 6-joint leg to one
# sole, J_S = [I L]; a random SPD mass matrix, so the formulation's algebra is checked
# against an independent KKT solve of the QP as written (module docstring of
# control.qp_formulation).
MU = 0.5


def _edge_wrenches() -> np.ndarray:
    """E (6, 16): unit pyramid edges (mu = MU) at the corners of a 0.2 x 0.1 m sole."""
    columns = []
    for cx, cy in ((0.1, 0.05), (0.1, -0.05), (-0.1, 0.05), (-0.1, -0.05)):
        for tx, ty in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            d = np.array([MU * tx, MU * ty, 1.0]) / np.hypot(MU, 1.0)
            columns.append(np.concatenate([np.cross([cx, cy, 0.0], d), d]))
    return np.array(columns).T


def _toy(limit=1e4, floor=-1e3, com_weight=10.0):
    """(formulation, terms) of the hand-made robot (mass 20 kg, at rest in gravity)."""
    from atlas_drake.control.qp_formulation import AccelerationTask, QpFormulation, QpTerms

    rng = np.random.default_rng(3)
    nv = 12
    B = rng.normal(size=(nv, nv))
    M = B @ B.T + nv * np.eye(nv)
    h = np.zeros(nv)
    h[5] = 20.0 * G  # the base held against gravity
    h[6:] = rng.normal(size=6)
    J_S = np.hstack([np.eye(6), rng.normal(size=(6, 6))])
    tasks = (
        AccelerationTask(1.0, rng.normal(size=3), J=rng.normal(size=(3, nv)), bias=np.ones(3)),
        AccelerationTask(0.1, rng.normal(size=6), rows=slice(6, 12)),
    )
    terms = QpTerms(
        M=M,
        h=h,
        J_S=(J_S,),
        Jdot_v_S=(0.1 * rng.normal(size=6),),
        R_WS=(np.eye(3),),
        shares=(1.0,),
        a_com=np.array([0.2, 0.0, 0.0]),
        tasks=tasks,
    )
    formulation = QpFormulation(
        _edge_wrenches(),
        mass=20.0,
        gravity=np.array([0.0, 0.0, -G]),
        limits_v=np.full(6, limit),
        beta_floor=floor,
        com_weight=com_weight,
        force_weight=1e-3,
        share_floor=0.02,
        acceleration_weight=1e-4,
    )
    return formulation, terms


def _cost(formulation, terms, beta, vdot) -> float:
    """The QP's cost as written (tasks, CoM by Newton's law, regularisations)."""
    F, cost = formulation, 0.0
    for task in terms.tasks:
        Jv = vdot[task.rows] if task.J is None else task.J @ vdot
        bias = 0.0 if task.bias is None else task.bias
        cost += 0.5 * task.weight * np.sum((Jv + bias - task.acceleration) ** 2)
    f_W = np.hstack([R @ F.E[3:] for R in terms.R_WS]) @ beta
    cost += 0.5 * F.com_weight * np.sum((f_W / F.mass + F.gravity - terms.a_com) ** 2)
    r = F.force_weight / (terms.shares[0] + F.share_floor)
    return cost + 0.5 * r * beta @ beta + 0.5 * F.acceleration_weight * vdot @ vdot


def _quadratic(fn, n: int) -> tuple:
    """(g, H) of a quadratic fn(z) = c + g^T z + 1/2 z^T H z (z of size n), exactly,
    from its values at 0, at the unit vectors and at their sums (and negatives)."""
    units = np.eye(n)
    c = fn(np.zeros(n))
    plus = np.array([fn(e) for e in units])
    g = 0.5 * (plus - np.array([fn(-e) for e in units]))
    H = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            H[i, j] = fn(units[i] + units[j]) - plus[i] - plus[j] + c
    return g, H


def _kkt(formulation, terms):
    """(beta, v') minimising ``_cost`` subject to the stance and base rows only (no
    bounds), by one KKT solve built here from ``_cost`` and the terms."""
    F, M, h = formulation, terms.M, terms.h
    (J_S,), (Jdv,) = terms.J_S, terms.Jdot_v_S
    nb, nv = F.E.shape[1], M.shape[0]
    g, H = _quadratic(lambda z: _cost(F, terms, z[:nb], z[nb:]), nb + nv)
    Aeq = np.zeros((12, nb + nv))
    Aeq[:6, nb:] = J_S  # J_S v' = -J'_S v
    Aeq[6:, :nb], Aeq[6:, nb:] = -(J_S.T @ F.E)[:6], M[:6]  # M_b v' - G_b beta = -h_b
    K = np.block([[H, Aeq.T], [Aeq, np.zeros((12, 12))]])
    rhs = np.concatenate([-g, -Jdv, -h[:6]])
    z = np.linalg.solve(K, rhs)[: nb + nv]
    return z[:nb], z[nb:]


def test_building_the_controller_limits_blas_to_one_thread(atlas):
    from threadpoolctl import threadpool_info

    _make(atlas)
    blas = [lib for lib in threadpool_info() if lib["user_api"] == "blas"]
    assert blas and all(lib["num_threads"] == 1 for lib in blas)


def test_formulation_imports_no_drake():
    import subprocess
    import sys

    code = (
        "import sys, atlas_drake.control.qp_formulation, atlas_drake.control.qp_solver\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'pydrake'))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_reduced_qp_keeps_the_rows_bounds_and_cost_of_the_qp_as_written():
    from atlas_drake.control.qp_solver import INF

    F, terms = _toy(floor=2.0)
    rqp = F.reduced(terms)
    qp, nb = rqp.qp, F.E.shape[1]
    assert qp.H.shape == (nb, nb) and qp.A.shape == (6, nb) and qp.num_bounded == nb
    np.testing.assert_array_equal(qp.lower[:nb], 2.0)  # beta >= beta_0
    np.testing.assert_array_equal(qp.upper[:nb], INF)
    rng = np.random.default_rng(0)
    betas = [rng.uniform(0.0, 50.0, nb) for _ in range(3)]
    costs = []
    for beta in betas:
        vdot, tau, base, _ = F.outcome(rqp, beta)
        # v' = v0 + V beta keeps the stance sole still and obeys the base rows, any beta.
        np.testing.assert_allclose(terms.J_S[0] @ vdot + terms.Jdot_v_S[0], 0.0, atol=1e-7)
        G_b = (terms.J_S[0].T @ F.E)[:6]
        np.testing.assert_allclose(terms.M[:6] @ vdot + terms.h[:6], G_b @ beta, atol=1e-7)
        np.testing.assert_allclose(base, 0.0, atol=1e-7)
        # The torque rows are the joint rows of the dynamics.
        G_j = (terms.J_S[0].T @ F.E)[6:]
        np.testing.assert_allclose(tau, terms.M[6:] @ vdot + terms.h[6:] - G_j @ beta, atol=1e-8)
        np.testing.assert_allclose(qp.upper[nb:] - qp.A @ beta, F.limits_v - tau, atol=1e-8)
        np.testing.assert_allclose(qp.lower[nb:] - qp.A @ beta, -F.limits_v - tau, atol=1e-8)
        costs.append(_cost(F, terms, beta, vdot) - (0.5 * beta @ qp.H @ beta + qp.f @ beta))
    # The reduced cost is the cost as written up to a constant.
    np.testing.assert_allclose(costs, costs[0], rtol=1e-9)


def test_reduced_and_full_qp_have_the_solution_of_the_kkt_system():
    from atlas_drake.control.qp_solver import OPTIMAL, DaqpSolver

    F, terms = _toy()  # floor and torque limits far away: only the equalities act
    beta_kkt, vdot_kkt = _kkt(F, terms)
    solver = DaqpSolver(primal_tolerance=1e-9)
    rqp = F.reduced(terms)
    beta, status, _ = solver.solve(rqp.qp)
    assert status == OPTIMAL
    np.testing.assert_allclose(beta, beta_kkt, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(F.outcome(rqp, beta)[0], vdot_kkt, rtol=1e-6, atol=1e-6)
    x, status, _ = solver.solve(F.full(terms))
    assert status == OPTIMAL
    np.testing.assert_allclose(x[: len(beta)], beta_kkt, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(x[len(beta) :], vdot_kkt, rtol=1e-6, atol=1e-6)


def test_a_heavy_com_task_makes_the_edge_forces_give_newtons_law():
    from atlas_drake.control.qp_solver import DaqpSolver

    F, terms = _toy(com_weight=1e6)
    rqp = F.reduced(terms)
    com = F.outcome(rqp, DaqpSolver().solve(rqp.qp)[0])[3]  # F_W beta / m + g - a_com
    np.testing.assert_allclose(com, 0.0, atol=1e-3)  # [m/s^2], against g = 9.81


def test_edge_force_floor_binds_in_both_forms():
    from atlas_drake.control.qp_solver import OPTIMAL, DaqpSolver

    solver = DaqpSolver()
    F, terms = _toy()
    free = solver.solve(F.reduced(terms).qp)[0]
    floor = float(np.percentile(free, 30))  # a floor that some edges want to go under
    F, terms = _toy(floor=floor)
    beta, status, _ = solver.solve(F.reduced(terms).qp)
    assert status == OPTIMAL
    assert beta.min() == pytest.approx(floor, abs=1e-6)
    assert np.sum(beta < floor + 1e-6) >= 2  # active
    x, status, _ = solver.solve(F.full(terms))
    assert status == OPTIMAL
    np.testing.assert_allclose(x[: len(beta)], beta, atol=1e-5)


def test_torque_limits_that_cannot_hold_the_robot_fail_the_solve():
    from atlas_drake.control.qp_solver import OPTIMAL, DaqpSolver

    F, terms = _toy(limit=1e-2, floor=0.0)
    x, status, _ = DaqpSolver().solve(F.reduced(terms).qp)
    assert status < OPTIMAL
    # With room, the same QP is solved and its torques are within the limits.
    F, terms = _toy(limit=500.0, floor=0.0)
    rqp = F.reduced(terms)
    beta, status, _ = DaqpSolver().solve(rqp.qp)
    assert status == OPTIMAL
    assert np.abs(F.outcome(rqp, beta)[1]).max() <= 500.0 + 1e-6


def test_daqp_solver_solves_bounds_rows_and_equalities():
    from atlas_drake.control.qp_solver import INF, OPTIMAL, DaqpSolver, Qp

    solver = DaqpSolver()
    # min 1/2 |x - (2, -1)|^2, x0 <= 1 (a bound), x0 + x1 <= 0.5 (a row): x = (1, -1).
    qp = Qp(np.eye(2), np.array([-2.0, 1.0]), np.array([[1.0, 1.0]]),
            lower=np.array([-INF, -INF]), upper=np.array([1.0, 0.5]))  # fmt: skip
    x, status, iterations = solver.solve(qp)
    assert status == OPTIMAL and iterations >= 1
    np.testing.assert_allclose(x, [1.0, -1.0], atol=1e-9)
    # The row as an equality x0 + x1 = 0.5, x0 <= 1 binding: x = (1, -0.5) (without the
    # bound it would be (1.75, -1.25)).
    eq = Qp(qp.H, qp.f, qp.A, np.array([-INF, 0.5]), np.array([1.0, 0.5]), np.array([0, 1], bool))
    np.testing.assert_allclose(solver.solve(eq)[0], [1.0, -0.5], atol=1e-9)
    # x0 >= 1 and x0 + x1 <= 0.5 with x1 >= 0 (a row): no x.
    infeasible = Qp(np.eye(2), np.zeros(2), np.array([[1.0, 1.0], [0.0, 1.0]]),
                    lower=np.array([1.0, -INF, 0.0]), upper=np.array([INF, 0.5, INF]))  # fmt: skip
    assert solver.solve(infeasible)[1] < OPTIMAL


class _FailingSolver:
    """A QpSolver that never solves (the controller must hold and count)."""

    def __init__(self):
        self.calls = 0

    def solve(self, qp):
        self.calls += 1
        return np.zeros(qp.H.shape[0]), -1, 0


def test_the_controller_takes_any_qp_solver_and_holds_on_its_failures(atlas):
    config = Scenario().controller
    dut = WholeBodyQpController(atlas.plant, atlas.model, config, atlas.q_nominal)
    ctx = dut.CreateDefaultContext()
    _fix(dut, ctx, _at_rest(atlas), _hold(atlas), SupportMode.DOUBLE)
    u = dut.GetOutputPort("actuation").Eval(ctx).copy()
    dut.solver = failing = _FailingSolver()
    _solve(dut, ctx)
    assert failing.calls == 1
    d = _diag(dut.GetOutputPort("diagnostics").Eval(ctx))
    assert d["solver"] == SOLVER_QP_FAILED and d["qp_solve_failures"] == 1
    np.testing.assert_array_equal(dut.GetOutputPort("actuation").Eval(ctx), u)


def test_qp_of_a_context_is_the_qp_its_solve_solved(atlas, monkeypatch):
    from atlas_drake.control.qp_solver import DaqpSolver

    calcs = []
    calc = WholeBodyQpController._calc_contact_dynamics
    monkeypatch.setattr(
        WholeBodyQpController,
        "_calc_contact_dynamics",
        lambda self, *args: calcs.append(1) or calc(self, *args),
    )
    dut, ctx = _make(atlas)  # its cache entry calls the method patched
    _fix(dut, ctx, _at_rest(atlas), _hold(atlas), SupportMode.LEFT)
    u = dut.GetOutputPort("actuation").Eval(ctx)
    dut.GetOutputPort("diagnostics").Eval(ctx)
    rqp = dut.qp(ctx)
    assert len(calcs) == 1  # one contact_dynamics for the solve, its diagnostics and qp()
    assert rqp.qp.H.shape == (16, 16)  # one sole's edges
    beta, status, _ = DaqpSolver().solve(rqp.qp)
    tau = dut.formulation.outcome(rqp, beta)[1][atlas.model.v_index - 6]
    limits = atlas.model.effort_limits * Scenario().controller.effort_limit_scale
    np.testing.assert_array_equal(np.clip(tau, -limits, limits), u)
    assert dut.last_solve(ctx)["failures"] == 0.0  # qp() changed nothing

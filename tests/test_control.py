"""ComputedTorqueController on its own: FixValue the inputs, Eval, check the physics.

The checks are independent of the controller's algebra: the produced torques are fed
to the *constrained forward dynamics* (stance soles held still) computed here from
M, C v - tau_g and the sole Jacobians, and the resulting accelerations and contact
forces are compared with what the controller was asked for and reports.
"""

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable

from atlas_drake.control.computed_torque import ComputedTorqueController
from atlas_drake.control.wrench import DIAGNOSTIC_NAMES, friction_pyramid_wrenches
from atlas_drake.kinematics.posture import PostureSolver, PostureTasks, sole_poses
from atlas_drake.robot.contact import SOLE, STANCE_SIDES, SupportMode
from atlas_drake.sim.scenario import Scenario

G = 9.81


def _diag(values):
    return dict(zip(DIAGNOSTIC_NAMES, values, strict=True))


def _make(atlas, mode="computed_torque"):
    config = Scenario().controller
    config.mode = mode
    dut = ComputedTorqueController(atlas.plant, atlas.model, config, atlas.q_nominal)
    return dut, dut.CreateDefaultContext()


def _fix(dut, ctx, x, desired, support, accel=None):
    dut.GetInputPort("estimated_state").FixValue(ctx, x)
    dut.GetInputPort("desired_state").FixValue(ctx, desired)
    dut.GetInputPort("support_mode").FixValue(ctx, [float(support)])
    if accel is not None:
        dut.GetInputPort("desired_acceleration").FixValue(ctx, accel)


def _forward_dynamics(atlas, x, u, stance):
    """(v', {side: F_S}) of the plant under torques u with the stance soles held still."""
    plant, m = atlas.plant, atlas.model
    ctx = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(ctx, x)
    M = plant.CalcMassMatrix(ctx)
    h = plant.CalcBiasTerm(ctx) - plant.CalcGravityGeneralizedForces(ctx)
    B = plant.MakeActuationMatrix()
    Js, bias = [], []
    for side in stance:
        S = m.sole_frame(plant, side)
        Js.append(
            plant.CalcJacobianSpatialVelocity(
                ctx, JacobianWrtVariable.kV, S, np.zeros(3), plant.world_frame(), S
            )
        )
        bias.append(
            plant.CalcBiasSpatialAcceleration(
                ctx, JacobianWrtVariable.kV, S, np.zeros(3), plant.world_frame(), S
            ).get_coeffs()
        )
    nv, k = plant.num_velocities(), 6 * len(stance)
    Jc = np.vstack(Js)
    # Joint damping acts in the plant too (and the controller compensates it).
    v = x[plant.num_positions() :]
    damping = np.zeros(nv)
    for name in m.joint_names:
        joint = plant.GetJointByName(name, m.instance)
        damping[joint.velocity_start()] = joint.default_damping() * v[joint.velocity_start()]
    KKT = np.block([[M, -Jc.T], [Jc, np.zeros((k, k))]])
    rhs = np.concatenate([B @ u - h - damping, -np.concatenate(bias)])
    sol = np.linalg.solve(KKT, rhs)
    forces = {side: sol[nv + 6 * i : nv + 6 * (i + 1)] for i, side in enumerate(stance)}
    return sol[:nv], forces, v


def _perturbed_state(atlas, rng, q=None):
    m = atlas.model
    q = (atlas.q_nominal if q is None else q).copy()
    v = np.zeros(atlas.plant.num_velocities())
    v[m.v_index] = rng.normal(scale=0.05, size=30)
    return np.concatenate([q, v])


def _consistent(atlas, x, stance):
    """A state whose velocities keep the stance soles still (projected onto J v = 0)."""
    plant, m = atlas.plant, atlas.model
    ctx = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(ctx, x)
    Jc = np.vstack(
        [
            plant.CalcJacobianSpatialVelocity(
                ctx,
                JacobianWrtVariable.kV,
                m.sole_frame(plant, s),
                np.zeros(3),
                plant.world_frame(),
                plant.world_frame(),
            )
            for s in stance
        ]
    )
    v = x[plant.num_positions() :]
    v = v - np.linalg.pinv(Jc) @ (Jc @ v)
    return np.concatenate([x[: plant.num_positions()], v])


def _com_over(atlas, side):
    plant, m = atlas.plant, atlas.model
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, atlas.q_nominal)
    soles = sole_poses(plant, ctx, m)
    target = soles[side].translation()[:2]
    return PostureSolver(plant, m).solve(atlas.q_nominal, PostureTasks(soles, target))


def test_double_support_static_normal_forces_sum_to_weight(atlas):
    dut, ctx = _make(atlas)
    q = atlas.q_nominal
    x = np.concatenate([q, np.zeros(atlas.plant.num_velocities())])
    _fix(dut, ctx, x, np.concatenate([q[atlas.model.q_index], np.zeros(30)]), SupportMode.DOUBLE)
    d = _diag(dut.GetOutputPort("diagnostics").Eval(ctx))
    weight = atlas.plant.CalcTotalMass(atlas.plant.CreateDefaultContext()) * G
    assert d["left_f_z"] + d["right_f_z"] == pytest.approx(weight, rel=1e-4)
    assert d["left_f_z"] == pytest.approx(d["right_f_z"], rel=0.05)  # CoM in the middle
    assert d["feasible"] == 1.0 and d["solver"] == 0.0
    assert d["residual"] < 0.1


@pytest.mark.parametrize("mode", [SupportMode.DOUBLE, SupportMode.RIGHT, SupportMode.LEFT])
def test_torques_produce_the_commanded_accelerations(atlas, mode):
    """Projected dynamics residual ~ 0: forward dynamics of u gives the planned motion."""
    rng = np.random.default_rng(int(mode))
    stance = STANCE_SIDES[mode]
    q = atlas.q_nominal if mode == SupportMode.DOUBLE else _com_over(atlas, stance[0])
    x = _consistent(atlas, _perturbed_state(atlas, rng, q), stance)
    m = atlas.model
    e = rng.normal(scale=np.radians(0.2), size=30)
    edot = rng.normal(scale=0.01, size=30)
    accel = rng.normal(scale=0.05, size=30)
    desired = np.concatenate([x[m.q_index] + e, x[atlas.plant.num_positions() + m.v_index] + edot])
    dut, ctx = _make(atlas)
    _fix(dut, ctx, x, desired, mode, accel)
    u = dut.GetOutputPort("actuation").Eval(ctx)
    d = _diag(dut.GetOutputPort("diagnostics").Eval(ctx))
    assert d["solver"] == 0.0 and d["feasible"] == 1.0
    vdot, forces, _ = _forward_dynamics(atlas, x, u, stance)
    swing = None if mode == SupportMode.DOUBLE else ("left" if stance[0] == "right" else "right")
    kp, kd = m.gain_vector(Scenario().controller.gains, swing)
    a_star = accel + kp * e + kd * edot
    a = vdot[m.v_index]
    if mode == SupportMode.DOUBLE:
        # The closed chain only lets the legs move compatibly: the other joints are exact.
        others = np.setdiff1d(np.arange(30), np.concatenate([m.leg("left"), m.leg("right")]))
        np.testing.assert_allclose(a[others], a_star[others], atol=2e-4)
    else:
        np.testing.assert_allclose(a, a_star, atol=2e-4)
    for side in stance:
        np.testing.assert_allclose(
            forces[side][3:], [d[f"{side}_f_x"], d[f"{side}_f_y"], d[f"{side}_f_z"]], atol=0.5
        )


def test_single_support_stance_wrench_balances_gravity(atlas):
    q = _com_over(atlas, "right")
    x = np.concatenate([q, np.zeros(atlas.plant.num_velocities())])
    dut, ctx = _make(atlas)
    _fix(dut, ctx, x, np.concatenate([q[atlas.model.q_index], np.zeros(30)]), SupportMode.RIGHT)
    d = _diag(dut.GetOutputPort("diagnostics").Eval(ctx))
    weight = atlas.plant.CalcTotalMass(atlas.plant.CreateDefaultContext()) * G
    assert d["right_f_z"] == pytest.approx(weight, rel=1e-4)
    assert d["left_f_z"] == 0.0 and d["left_in_stance"] == 0.0
    assert abs(d["right_f_x"]) < 1e-3 and abs(d["right_f_y"]) < 1e-3
    # The CoP lies under the CoM, which the posture put over the sole centre.
    assert abs(d["right_cop_x"]) < 1e-4 and abs(d["right_cop_y"]) < 1e-4
    assert d["feasible"] == 1.0


def test_infeasible_single_support_is_reported_and_reprojected(atlas):
    # CoM between the feet: standing on the right foot alone needs a CoP outside the sole.
    q = atlas.q_nominal
    x = np.concatenate([q, np.zeros(atlas.plant.num_velocities())])
    dut, ctx = _make(atlas)
    _fix(dut, ctx, x, np.concatenate([q[atlas.model.q_index], np.zeros(30)]), SupportMode.RIGHT)
    d = _diag(dut.GetOutputPort("diagnostics").Eval(ctx))
    assert d["residual"] > 10.0 and d["solver"] == 2.0
    assert d["right_cop_margin"] >= -1e-9  # the wrench actually used stays in the sole
    u = dut.GetOutputPort("actuation").Eval(ctx)
    _, forces, _ = _forward_dynamics(atlas, x, u, ("right",))
    np.testing.assert_allclose(forces["right"][5], d["right_f_z"], rtol=1e-3)


def test_pd_gravity_holds_gravity_at_rest(atlas):
    dut, ctx = _make(atlas, "pd_gravity")
    q = atlas.q_nominal
    x = np.concatenate([q, np.zeros(atlas.plant.num_velocities())])
    _fix(dut, ctx, x, np.concatenate([q[atlas.model.q_index], np.zeros(30)]), SupportMode.DOUBLE)
    u = dut.GetOutputPort("actuation").Eval(ctx)
    vdot, _, _ = _forward_dynamics(atlas, x, u, ("left", "right"))
    np.testing.assert_allclose(vdot, 0.0, atol=1e-4)  # at rest, on target: stays at rest
    # A position error produces M_ii * Kp * e on that joint beyond gravity compensation.
    m = atlas.model
    i = m.index("back_bky")
    desired = np.concatenate([q[m.q_index], np.zeros(30)])
    desired[i] += 0.01
    _fix(dut, ctx, x, desired, SupportMode.DOUBLE)
    u2 = dut.GetOutputPort("actuation").Eval(ctx)
    plant = atlas.plant
    pc = plant.CreateDefaultContext()
    plant.SetPositions(pc, q)
    m_ii = plant.CalcMassMatrix(pc)[m.v_index[i], m.v_index[i]]
    assert u2[i] - u[i] == pytest.approx(m_ii * Scenario().controller.gains["back"].kp * 0.01)


def test_effort_limits_clamp(atlas):
    dut, ctx = _make(atlas)
    q = atlas.q_nominal
    x = np.concatenate([q, np.zeros(atlas.plant.num_velocities())])
    desired = np.concatenate([q[atlas.model.q_index], np.zeros(30)])
    desired[atlas.model.index("back_bky")] += 1.0  # a huge error on the heavy torso
    _fix(dut, ctx, x, desired, SupportMode.DOUBLE)
    u = dut.GetOutputPort("actuation").Eval(ctx)
    assert np.all(np.abs(u) <= atlas.model.effort_limits + 1e-12)
    d = _diag(dut.GetOutputPort("diagnostics").Eval(ctx))
    assert d["clamped_joints"] >= 1


def test_unconnected_acceleration_is_zero(atlas):
    q = atlas.q_nominal
    x = np.concatenate([q, np.zeros(atlas.plant.num_velocities())])
    desired = np.concatenate([q[atlas.model.q_index], np.zeros(30)])
    dut1, ctx1 = _make(atlas)
    _fix(dut1, ctx1, x, desired, SupportMode.DOUBLE)
    dut2, ctx2 = _make(atlas)
    _fix(dut2, ctx2, x, desired, SupportMode.DOUBLE, np.zeros(30))
    np.testing.assert_allclose(
        dut1.GetOutputPort("actuation").Eval(ctx1), dut2.GetOutputPort("actuation").Eval(ctx2)
    )


def test_contexts_keep_their_own_solutions(atlas):
    """The controller reuses scratch buffers between ticks: what a context's cache
    entry holds (read by ``diagnostics``) must not change when another context ticks."""
    rng = np.random.default_rng(7)
    m = atlas.model
    q = atlas.q_nominal
    desired = np.concatenate([q[m.q_index], np.zeros(30)])
    x1 = _perturbed_state(atlas, rng)
    x2 = np.concatenate([q, np.zeros(atlas.plant.num_velocities())])  # closed form too
    ref, ref_ctx = _make(atlas)
    _fix(ref, ref_ctx, x1, desired, SupportMode.DOUBLE)
    u_ref = ref.GetOutputPort("actuation").Eval(ref_ctx).copy()
    d_ref = ref.GetOutputPort("diagnostics").Eval(ref_ctx).copy()

    dut, ctx1 = _make(atlas)
    ctx2 = dut.CreateDefaultContext()
    _fix(dut, ctx1, x1, desired, SupportMode.DOUBLE)
    _fix(dut, ctx2, x2, desired, SupportMode.DOUBLE)
    u1 = dut.GetOutputPort("actuation").Eval(ctx1).copy()
    dut.GetOutputPort("actuation").Eval(ctx2)
    dut.GetOutputPort("diagnostics").Eval(ctx2)
    np.testing.assert_array_equal(u1, u_ref)
    np.testing.assert_array_equal(dut.GetOutputPort("diagnostics").Eval(ctx1), d_ref)


@pytest.mark.parametrize("inset", [0.0, 0.01])
def test_friction_pyramid_edges_act_at_the_inset_corners(inset):
    """Each unit edge force's CoP is its corner, moved ``inset`` inward, and it lies on
    the pyramid's edge (|f_t| = mu f_z)."""
    mu = 0.7
    E = friction_pyramid_wrenches(mu, inset)
    assert E.shape == (6, 16)
    tau, f = E[:3], E[3:]
    cop = np.stack([-tau[1] / f[2], tau[0] / f[2]], axis=1)  # (x, y) in S
    corners = np.repeat(SOLE.corners_S(inset)[:, :2], 4, axis=0)
    np.testing.assert_allclose(cop, corners, atol=1e-12)
    assert np.abs(cop[:, 0]).max() == pytest.approx(0.5 * SOLE.length - inset)
    assert np.abs(cop[:, 1]).max() == pytest.approx(0.5 * SOLE.width - inset)
    np.testing.assert_allclose(np.hypot(f[0], f[1]), mu * f[2])
    with pytest.raises(ValueError, match="no sole rectangle"):
        SOLE.corners_S(0.5 * SOLE.width)

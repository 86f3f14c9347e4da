"""GaitPlanner on its own: the phase machine driven by fixed input sequences."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from atlas_drake.kinematics.posture import PostureSolver, place_on_sole, sole_poses
from atlas_drake.planning.agents import make_agents
from atlas_drake.planning.plan import AGENT_NAMES, PLANNER_STATUS_NAMES, GaitPhase
from atlas_drake.planning.planner import GaitPlanner
from atlas_drake.robot.contact import SupportMode
from atlas_drake.robot.model import level_pose
from atlas_drake.safety.status import SAFETY_STATUS_NAMES
from atlas_drake.sim.scenario import Scenario

P = {n: i for i, n in enumerate(PLANNER_STATUS_NAMES)}
S = {n: i for i, n in enumerate(SAFETY_STATUS_NAMES)}


class Harness:
    """The planner alone in a Simulator with fixed (and changeable) inputs."""

    def __init__(
        self, atlas, seed=0, action_map="com_jacobian", pretrain=False, force_noise=0.0, **gait
    ):
        sc = Scenario()
        sc.gait.action_map = action_map
        for name, value in gait.items():
            assert hasattr(sc.gait, name), name
            setattr(sc.gait, name, value)
        sc.gait.validate()
        self.atlas, self.scenario = atlas, sc
        agents, _ = make_agents(np.random.SeedSequence(seed), pretrain=pretrain)
        self.dut = GaitPlanner(
            atlas.plant,
            atlas.model,
            atlas.q_nominal,
            sc.gait,
            sc.safety,
            agents,
            np.random.default_rng(seed),
            force_noise=force_noise,
        )
        self.sim = Simulator(self.dut)
        self.ctx = self.sim.get_mutable_context()
        self.set_state(atlas.q_nominal)
        self.status = np.zeros(len(SAFETY_STATUS_NAMES))
        self.dut.GetInputPort("safety_status").FixValue(self.ctx, self.status)
        self.dut.GetInputPort("foot_normal_forces").FixValue(self.ctx, np.zeros(2))
        self.sim.Initialize()

    def set_state(self, q):
        x = np.concatenate([q, np.zeros(self.atlas.plant.num_velocities())])
        self.dut.GetInputPort("estimated_state").FixValue(self.ctx, x)

    def set_status(self, **values):
        s = np.zeros(len(SAFETY_STATUS_NAMES))
        for k, v in values.items():
            s[S[k]] = v
        self.dut.GetInputPort("safety_status").FixValue(self.ctx, s)

    def status_out(self):
        return self.dut.GetOutputPort("planner_status").Eval(self.ctx)

    def phase(self):
        return GaitPhase(int(self.status_out()[P["phase"]]))

    def advance_until(self, phase, limit):
        while self.phase() != phase and self.ctx.get_time() < limit:
            self.sim.AdvanceTo(self.ctx.get_time() + self.scenario.gait.planner_period)
        return self.phase() == phase

    def plan(self):
        return self.dut.plan(self.ctx)


def test_settle_then_double_support_shift_to_the_right_sole(atlas):
    h = Harness(atlas, pretrain=True)
    h.sim.AdvanceTo(0.3)
    assert h.phase() == GaitPhase.SETTLE
    q_d = h.dut.GetOutputPort("proposed_joint_targets").Eval(h.ctx)[:30]
    np.testing.assert_allclose(q_d, atlas.q_nominal[atlas.model.q_index], atol=1e-12)
    assert h.advance_until(GaitPhase.CONVERGE, 4.0)
    s = h.status_out()
    ctx = atlas.plant.CreateDefaultContext()
    atlas.plant.SetPositions(ctx, atlas.q_nominal)
    right = sole_poses(atlas.plant, ctx, atlas.model)["right"].translation()
    # The goal is the right sole's centre (neither foot is ahead); the commanded CoM got
    # there, within the goal tolerance, by compass moves of one grid unit.
    np.testing.assert_allclose([s[P["goal_x"]], s[P["goal_y"]]], right[:2], atol=1e-9)
    com = np.array([s[P["commanded_com_x"]], s[P["commanded_com_y"]]])
    assert np.linalg.norm(com - right[:2]) <= h.scenario.safety.goal_tolerance
    assert h.dut.GetOutputPort("support_mode").Eval(h.ctx)[0] == SupportMode.DOUBLE
    (episode,) = h.dut.plan(h.ctx).episodes
    assert episode.agent == "double" and episode.reached_goal and episode.steps >= 5


def test_converge_waits_for_the_measured_com_then_swings(atlas):
    h = Harness(atlas, pretrain=True)
    assert h.advance_until(GaitPhase.CONVERGE, 4.0)
    # The body has not moved (the measured state is still nominal): no swing.
    h.sim.AdvanceTo(h.ctx.get_time() + 0.2)
    assert h.phase() == GaitPhase.CONVERGE
    # Now the measured posture is the commanded one: the CoM is over the right sole.
    h.set_state(h.plan().q_cmd)
    assert h.advance_until(GaitPhase.SWING, h.ctx.get_time() + 0.1)
    assert h.dut.GetOutputPort("support_mode").Eval(h.ctx)[0] == SupportMode.RIGHT
    left = atlas.model.leg("left")
    before = h.dut.GetOutputPort("proposed_joint_targets").Eval(h.ctx)[left].copy()
    h.sim.AdvanceTo(h.ctx.get_time() + 0.5)
    after = h.dut.GetOutputPort("proposed_joint_targets").Eval(h.ctx)
    assert np.max(np.abs(after[left] - before)) > 0.02  # the swing leg lifts
    assert np.max(np.abs(after[30:][left])) > 0.0  # with the path's velocities
    # No contact force ever comes: the planner stops after the probe.
    end = h.ctx.get_time() + h.scenario.gait.swing.duration + h.scenario.gait.swing.probe_duration
    assert h.advance_until(GaitPhase.STOPPED, end + 0.1)
    assert "touch-down" in h.dut.message(h.ctx)


@pytest.mark.parametrize("force_noise, confirmed", [(0.5, True), (1.1, True), (1.5, False)])
def test_touch_down_needs_five_sigma_of_the_force_noise(atlas, force_noise, confirmed):
    """A 6 N reading on the lowering swing foot confirms touch-down against the 5 N
    threshold at the default noise (0.5 N: five sigma is 2.5 N), and against five sigma
    of 1.1 N (5.5 N); at 1.5 N of noise (noise_scale 3) five sigma is 7.5 N and the same
    reading may be noise."""
    h = Harness(atlas, pretrain=True, force_noise=force_noise)
    assert h.dut.touchdown_force == max(5.0, 5.0 * force_noise)
    assert h.advance_until(GaitPhase.CONVERGE, 4.0)
    h.set_state(h.plan().q_cmd)
    assert h.advance_until(GaitPhase.SWING, h.ctx.get_time() + 0.1)
    swing = h.scenario.gait.swing
    h.sim.AdvanceTo(h.ctx.get_time() + 0.6 * swing.duration)  # lowering: searched for
    h.dut.GetInputPort("foot_normal_forces").FixValue(h.ctx, [6.0, 1700.0])
    h.sim.AdvanceTo(h.ctx.get_time() + 0.05)
    assert (h.phase() == GaitPhase.REANCHOR) == confirmed
    if not confirmed:  # a real contact's force is confirmed
        h.dut.GetInputPort("foot_normal_forces").FixValue(h.ctx, [8.0, 1700.0])
        assert h.advance_until(GaitPhase.REANCHOR, h.ctx.get_time() + 0.05)


def test_push_in_single_support_puts_the_swing_foot_down_and_steps_again(atlas):
    h = Harness(atlas, pretrain=True)
    assert h.advance_until(GaitPhase.CONVERGE, 4.0)
    q_stance = h.plan().q_cmd.copy()
    h.set_state(q_stance)
    assert h.advance_until(GaitPhase.SWING, h.ctx.get_time() + 0.1)
    h.sim.AdvanceTo(h.ctx.get_time() + 0.6)  # the left foot is in the air, still
    assert not h.plan().recoveries and not h.plan().put_down
    z_before = h.plan().swing_motion.pose(h.ctx.get_time()).translation()[2]
    assert z_before > 0.02
    nq = atlas.plant.num_positions()
    x = np.concatenate([q_stance, np.zeros(atlas.plant.num_velocities())])
    # The capture point, not the CoM: the nominal posture's CoM (between the feet, off
    # the right sole) moving back toward the sole's centre at the speed that puts the
    # capture point there is no reason to put the foot down.
    ctx = atlas.plant.CreateDefaultContext()
    atlas.plant.SetPositions(ctx, atlas.q_nominal)
    sole = sole_poses(atlas.plant, ctx, atlas.model)["right"].translation()
    com = atlas.plant.CalcCenterOfMassPositionInWorld(ctx)
    offset = com[1] - sole[1]
    assert offset > 0.08  # outside the right sole
    x_back = np.concatenate([atlas.q_nominal, np.zeros(atlas.plant.num_velocities())])
    x_back[nq + 4] = -offset * np.sqrt(9.81 / (com[2] - sole[2]))  # v_WP y
    h.dut.GetInputPort("estimated_state").FixValue(h.ctx, x_back)
    h.sim.AdvanceTo(h.ctx.get_time() + 0.03)
    assert not h.plan().recoveries
    # A push to the right: the pelvis (and with it the CoM) moves at 0.4 m/s in -y; the
    # capture point is ~0.12 m out, past the right sole's outer edge.
    x[nq + 4] = -0.4  # v_WP y
    h.dut.GetInputPort("estimated_state").FixValue(h.ctx, x)
    h.sim.AdvanceTo(h.ctx.get_time() + 0.02)
    plan = h.plan()
    assert plan.phase == GaitPhase.SWING and plan.put_down
    (record,) = plan.recoveries
    assert record["swing"] == "left" and record["stance"] == "right" and record["step_index"] == 0
    assert record["capture_point_margin_m"] < -0.05
    # The foot goes straight down where it is (no lift, no step forward) ...
    t = plan.swing_motion.t0  # the tick the push was seen
    end = plan.swing_motion.pose(t + h.scenario.gait.put_down_duration).translation()
    start = plan.swing_motion.pose(t).translation()
    np.testing.assert_allclose(end[:2], start[:2], atol=1e-9)
    assert end[2] < 0.0 < start[2]
    # at once: half-way down at half the time (a quintic), not hovering first
    half = plan.swing_motion.pose(t + 0.5 * h.scenario.gait.put_down_duration).translation()
    assert half[2] == pytest.approx(0.5 * (start[2] + end[2]), abs=1e-9)
    # ... touch-down (the swing foot's force) is re-anchored without counting a step.
    h.set_state(q_stance)
    h.dut.GetInputPort("foot_normal_forces").FixValue(h.ctx, [200.0, 600.0])
    assert h.advance_until(GaitPhase.REANCHOR, h.ctx.get_time() + 0.05)
    plan = h.plan()
    assert plan.steps_completed == 0 and not plan.steps_log and not plan.put_down
    assert "touchdown_time" in plan.recoveries[0]
    # Then the cycle shifts again to the same stance sole, for the same step.
    assert h.advance_until(GaitPhase.SHIFT, h.ctx.get_time() + 1.2)
    assert h.plan().goal_kind == "right"


def test_a_foot_landing_on_its_heel_is_reanchored_flat(atlas):
    """Touch-down is confirmed while the landed sole may still be pitched (on its heel,
    before it rolls flat). The re-anchored posture has both soles flat where they
    measure (``level_pose``, as the controller and the safety system anchor), so once
    the foot is flat the posture's CoM is where it was measured. (Anchored on the pitched
    sole, the posture kept the pitch: placed on the flat sole the CoM moved 4 cm and
    every move of the next shift was refused, a 20 kg payload walk of seed 2.)"""
    h = Harness(atlas, pretrain=True)
    assert h.advance_until(GaitPhase.CONVERGE, 4.0)
    q_stance = h.plan().q_cmd.copy()
    h.set_state(q_stance)
    assert h.advance_until(GaitPhase.SWING, h.ctx.get_time() + 0.1)
    h.sim.AdvanceTo(h.ctx.get_time() + 0.6 * h.scenario.gait.swing.duration)  # lowering
    model, plant = atlas.model, atlas.plant
    q_landed = q_stance.copy()
    q_landed[model.q_index[model.index("l_leg_aky")]] -= np.radians(2.0)  # toe up
    h.set_state(q_landed)
    h.dut.GetInputPort("foot_normal_forces").FixValue(h.ctx, [200.0, 600.0])
    assert h.advance_until(GaitPhase.REANCHOR, h.ctx.get_time() + 0.05)
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q_landed)
    soles = sole_poses(plant, ctx, model)
    pitch = soles["left"].rotation().matrix()[2, 0]  # the sole x axis' rise
    assert abs(pitch) > np.sin(np.radians(1.5))  # the measured sole is pitched
    p_com = plant.CalcCenterOfMassPositionInWorld(ctx)
    target = q_landed.copy()
    target[model.q_index] = h.plan().reanchor.q_end
    solver = PostureSolver(plant, model)
    for side in ("left", "right"):  # each sole flat where it measures
        q = place_on_sole(solver, target, side, level_pose(soles[side]))
        plant.SetPositions(ctx, q)
        com = plant.CalcCenterOfMassPositionInWorld(ctx)
        np.testing.assert_allclose(com[:2], p_com[:2], atol=1e-3)
        assert abs(sole_poses(plant, ctx, model)[side].rotation().matrix()[2, 0]) < 1e-6


def test_converge_timeout_stops(atlas):
    h = Harness(atlas, pretrain=True)
    assert h.advance_until(GaitPhase.CONVERGE, 4.0)
    assert h.advance_until(GaitPhase.STOPPED, h.ctx.get_time() + 3.5)
    assert "settle" in h.dut.message(h.ctx)


def test_veto_undoes_the_move_and_punishes(atlas):
    h = Harness(atlas)
    h.sim.AdvanceTo(0.7)
    assert h.phase() == GaitPhase.SHIFT
    h.set_status(vetoed=1.0)
    com_before = h.status_out()[[P["commanded_com_x"], P["commanded_com_y"]]].copy()
    h.sim.AdvanceTo(h.ctx.get_time() + 0.3)
    s = h.status_out()
    assert s[P["vetoes"]] >= 10 and s[P["penalties"]] >= s[P["vetoes"]]
    com_after = s[[P["commanded_com_x"], P["commanded_com_y"]]]
    # Each increment is undone on the next tick, so the commanded CoM stays put.
    assert np.linalg.norm(com_after - com_before) < 1.5 * h.scenario.gait.com_increment
    assert h.dut.agents(h.ctx)["double"].weights[4] < 0.0  # the punishment feature learned


@pytest.mark.parametrize("action_map", ["com_jacobian", "thesis"])
@pytest.mark.parametrize("ankle", ["l_leg_aky", "r_leg_aky"])
@pytest.mark.parametrize(
    "bounds, moves",
    [
        ({}, True),
        ({"max_reclose_step": 0.04}, False),  # the re-closing takes about 0.06 rad
        ({"max_reclose_drift": 0.001}, False),  # the settled sole is about 5 mm off
        ({"max_joint_step": 1e-4}, False),  # the increment itself takes more than this
    ],
)
def test_a_settled_sole_is_reclosed_by_the_next_increment(atlas, action_map, ankle, bounds, moves):
    """A stance sole that settles away from the commanded posture (here pitched 3.4 deg
    by its ankle, as a landed foot settles under a payload) takes more than
    ``max_joint_step`` to re-close: the next increment re-closes the chain and the shift
    goes on; with the re-closing bounded below what it takes, every increment is refused
    (about 30 planner ticks in 0.3 s)."""
    h = Harness(atlas, action_map=action_map, **{"max_joint_step": 0.04, **bounds})
    h.sim.AdvanceTo(0.7)
    assert h.phase() == GaitPhase.SHIFT
    q = h.plan().q_cmd.copy()
    q[atlas.model.q_index[atlas.model.index(ankle)]] += 0.06
    h.set_state(q)
    before = h.status_out().copy()
    h.sim.AdvanceTo(h.ctx.get_time() + 0.3)
    after = h.status_out()
    com = [P["commanded_com_x"], P["commanded_com_y"]]
    shift = np.linalg.norm(after[com] - before[com])
    refused = after[P["penalties"]] - before[P["penalties"]]
    if moves:
        assert refused <= 2
        # The commanded soles are where the (settled) measured ones are.
        ctx = atlas.plant.CreateDefaultContext()
        soles = {}
        for name, positions in (("commanded", h.plan().q_cmd), ("measured", q)):
            atlas.plant.SetPositions(ctx, positions)
            soles[name] = sole_poses(atlas.plant, ctx, atlas.model)
        for side in ("left", "right"):
            X_C, X_M = soles["commanded"][side], soles["measured"][side]
            assert np.linalg.norm(X_C.translation() - X_M.translation()) < 1e-3
            angle = X_C.rotation().inverse().multiply(X_M.rotation()).ToAngleAxis().angle()
            assert angle < np.radians(0.2)
        if action_map == "com_jacobian":  # the thesis map's re-closing moves the CoM too
            assert shift > 10 * h.scenario.gait.com_increment
    else:
        assert shift < 1e-9 and refused >= 25


def test_fall_stops_the_planner(atlas):
    h = Harness(atlas)
    h.sim.AdvanceTo(0.7)
    h.set_status(fallen=1.0)
    h.sim.AdvanceTo(0.75)
    assert h.phase() == GaitPhase.STOPPED
    assert "fall" in h.dut.message(h.ctx)


@pytest.mark.parametrize("action_map", ["com_jacobian", "thesis"])
def test_same_seed_same_decisions(atlas, action_map):
    runs = []
    for _ in range(2):
        h = Harness(atlas, seed=3, action_map=action_map)
        actions = []
        while h.ctx.get_time() < 2.0:
            h.sim.AdvanceTo(h.ctx.get_time() + 0.01)
            actions.append(h.status_out()[P["action"]])
        runs.append((actions, h.plan().q_cmd.copy()))
    assert runs[0][0] == runs[1][0]
    np.testing.assert_array_equal(runs[0][1], runs[1][1])
    assert set(AGENT_NAMES) == {"double", "single_left", "single_right"}


def _shift_ticks(h, ticks):
    """The commanded CoM's move lengths [m] and speeds (``Plan.com_velocity``) [m/s] over
    ``ticks`` planner ticks of the first double-support shift (from its first tick)."""
    assert h.advance_until(GaitPhase.SHIFT, 2.0)
    dt = h.scenario.gait.planner_period
    coms, speeds = [], []
    for _ in range(ticks):
        out = h.status_out()
        coms.append([out[P["commanded_com_x"]], out[P["commanded_com_y"]]])
        speeds.append(np.linalg.norm(h.plan().com_velocity))
        h.sim.AdvanceTo(h.ctx.get_time() + dt)
    return np.linalg.norm(np.diff(coms, axis=0), axis=1), np.array(speeds)


def test_a_paced_shift_speeds_up_by_its_acceleration_at_most(atlas):
    accel, increment = 0.5, 0.003
    h = Harness(atlas, pretrain=True, com_acceleration=accel, com_increment=increment)
    steps, speeds = _shift_ticks(h, 60)
    dt = h.scenario.gait.planner_period
    # From rest the speed rises by at most a dt a tick, to at most com_increment a tick.
    assert np.max(np.diff(speeds)) <= accel * dt * (1 + 1e-9)
    assert np.max(speeds) <= increment / dt * (1 + 1e-9)
    assert speeds[-1] > 10 * accel * dt  # it did speed up
    # Each move is at most the speed of its tick (the action map's CoM step is exact
    # to first order: a 10 % allowance); the first, from rest, is a dt^2.
    moving = steps[steps > 0]
    assert moving[0] == pytest.approx(accel * dt * dt, rel=0.1)
    assert np.all(steps <= 1.1 * speeds[1:] * dt + 1e-12)


def test_without_an_acceleration_the_shift_keeps_a_constant_pace(atlas):
    h = Harness(atlas, pretrain=True)
    steps, _ = _shift_ticks(h, 10)
    moving = steps[steps > 0]
    increment = h.scenario.gait.com_increment
    assert moving[0] > 0.9 * increment  # no ramp: a full increment from the first tick
    assert np.all(moving < 1.1 * increment * np.sqrt(2.0))

"""The gait cycle's phase machine: one planner tick of a ``Plan`` value.

Phases (``GaitPhase``), one tick per ``GaitConfig.planner_period``:

1. SETTLE: hold the measured posture for ``settle_duration``.
2. SHIFT (double support): agent ``double`` moves the CoM, one compass action per
   tick, to the goal: the centre of the next stance sole (the one the next step of
   the footstep plan, ``planning.footsteps``, does not move).
3. CONVERGE: the *commanded* CoM reached the goal; wait until the *measured* CoM is
   within the goal tolerance too (the body lags its targets); after
   ``goal_settle_timeout`` swing anyway if it is inside the stance sole by the penalty
   band plus the goal tolerance, else stop.
4. SWING (single support on the goal foot): the swing leg follows the computed path
   (``kinematics.posture.SwingSolePath``, in the world frame: lift, move (and turn)
   to the foothold, lower, then probe down; in the straight walk the landing sole
   ends ``step_length`` ahead of the measured stance sole; the swing leg's joints are
   solved for it each tick); whenever the commanded CoM
   leaves the stance sole's goal region (the swing leg's mass moves it) agent
   ``single_left`` / ``single_right`` acts to bring it back. Touch-down is confirmed by
   the swing foot's contact force (``swing.touchdown_force``, or five standard deviations
   of the force readings' noise where that is more: ``robot.contact.touchdown_threshold``).
   Recovery (``GaitConfig.recovery``): when the
   measured capture point comes within ``put_down_margin`` of the stance sole's edge
   (a push), the swing is given up: the foot is put straight down where it is
   (``put_down_duration``, then the probe), touch-down is re-anchored as below, and
   the cycle shifts and takes the same step again (``Plan.recoveries`` records it).
5. REANCHOR (double support): the targets are re-anchored on the measured landed
   posture and moved, over ``reanchor_duration``, to the posture with both soles where
   they are, the CoM where it is, the pelvis upright at the nominal height (in a
   turning walk at the heading of the next stance sole: the hip yaw joints then
   turn the next swing sole outward from zero) and the back joints at nominal (this
   undoes the torso pitch the ``thesis`` map uses).
6. Back to 2 with the other foot, until the plan's steps are done; then FINAL_SHIFT
   to the middle of the two sole centres, and STAND.
STOPPED is entered on a fall, a missed touch-down, a timeout, a posture the
kinematics cannot reach or a goal with no footstep plan.

The agents' compass frame (``Plan.heading``) is the planned heading of the goal sole
(shifts), of the stance sole (swing) or of the feet midpoint (final shift); 0, the
world, in the straight walk (``planning.com_driver``).

``GaitCycle.advance`` changes the plan value it is given (a fresh copy made by the
planner system) and nothing else: the learners it is passed (``planner.Learners``: the
agents and the generator) are the Context's.
"""

import copy
import math

import numpy as np

from atlas_drake.kinematics.motion import PostureShift
from atlas_drake.kinematics.posture import (
    PostureSolver,
    PostureTasks,
    PutDownPath,
    SwingSolePath,
    place_on_sole,
    swing_leg_ik,
)
from atlas_drake.planning.com_driver import ComDriver, pelvis_rotation
from atlas_drake.planning.config import GaitConfig
from atlas_drake.planning.footsteps import FootstepPlan, midpoint, plan_footsteps, straight_plan
from atlas_drake.planning.plan import GaitPhase, Plan
from atlas_drake.planning.robot_view import RobotView
from atlas_drake.robot.contact import (
    SupportMode,
    other_side,
    single_support,
    touchdown_threshold,
    touched_down,
)
from atlas_drake.robot.model import level_pose, yaw_of
from atlas_drake.safety import polygon
from atlas_drake.safety.config import SafetyConfig

BOTH = ("left", "right")


class GaitCycle:
    """The phase machine over a ``Plan`` (see the module docstring)."""

    def __init__(
        self,
        view: RobotView,
        solver: PostureSolver,
        driver: ComDriver,
        config: GaitConfig,
        safety: SafetyConfig,
        q_nominal: np.ndarray,
        pelvis_z: float,
        force_noise: float,
    ):
        self._view, self._solver, self._driver = view, solver, driver
        self._config, self._safety = config, safety
        # The swing foot's force that confirms touch-down [N] (``force_noise``: the
        # standard deviation of the force readings [N]).
        self.touchdown_force = touchdown_threshold(config.swing.touchdown_force, force_noise)
        self._q_nominal = np.array(q_nominal)
        self._pelvis_z = pelvis_z
        self._back = view.model.groups["back"]

    def advance(self, plan: Plan, t: float, fallen: bool, status, swing_forces, learners):
        """One tick: ``plan`` (a fresh copy) moves on. ``fallen``: the safety system saw
        a fall; ``status``: its ``SafetyStatus``; ``swing_forces()``: side -> ground
        normal force [N] (evaluated only in SWING); ``learners``: the Context's
        ``planner.Learners``. The measured state is already in the view."""
        plan.pending = copy.copy(plan.pending)
        plan.action, plan.reward = -1, 0.0
        cfg = self._config
        phase_before = plan.phase
        if fallen and plan.phase != GaitPhase.STOPPED:
            self.stop(plan, t, "the safety system detected a fall")
        phase = plan.phase
        if phase == GaitPhase.SETTLE:
            if t >= plan.phase_start + cfg.settle_duration:
                self._start_shift(plan, t, final=len(plan.footsteps) == 0)
        elif phase in (GaitPhase.SHIFT, GaitPhase.FINAL_SHIFT):
            self._shift_tick(plan, t, status, learners)
        elif phase == GaitPhase.CONVERGE:
            self._converge_tick(plan, t)
        elif phase == GaitPhase.SWING:
            self._swing_tick(plan, t, status, swing_forces, learners)
        elif phase == GaitPhase.REANCHOR:
            q = plan.q_cmd.copy()
            q[self._view.model.q_index] = plan.reanchor.eval(t)[0]
            plan.q_cmd = self._place_base(q, BOTH)
            if t >= plan.reanchor.end_time:
                self._start_shift(plan, t, final=plan.steps_completed >= len(plan.footsteps))
        if plan.phase != phase_before or not plan.phase_log:
            self.log_phase(plan, t)

    def footsteps(self) -> FootstepPlan:
        """The walk's footstep plan from the measured soles: ``steps`` straight steps,
        or to ``goal`` (raises FootstepError when no plan is within the limits)."""
        cfg = self._config
        poses = {
            s: (X.translation()[0], X.translation()[1], yaw_of(X))
            for s, X in self._view.sole_poses().items()
        }
        if cfg.goal is None:
            return straight_plan(poses["left"], poses["right"], cfg.steps, cfg.step_length)
        goal = (cfg.goal.x, cfg.goal.y, np.radians(cfg.goal.yaw))
        return plan_footsteps(poses["left"], poses["right"], goal, cfg.footsteps)

    def finish(self, plan: Plan) -> None:
        """The plan's outputs that depend on the measured state: goal and commanded CoM."""
        plan.commanded_com = self._view.commanded_com(plan.q_cmd)
        plan.goal_xy = self._view.goal_point(plan.goal_kind)

    def log_phase(self, plan: Plan, t: float) -> None:
        """Records a phase change: time, phase, goal, support mode and the sole poses."""
        soles = self._view.sole_poses()
        entry = {
            "t": t,
            "phase": plan.phase.name,
            "goal_kind": plan.goal_kind,
            "goal_xy": [float(v) for v in self._view.goal_point(plan.goal_kind)],
            "support_mode": int(plan.mode),
        }
        for side, X in soles.items():
            entry[side] = [float(X.translation()[0]), float(X.translation()[1]), yaw_of(X)]
        plan.phase_log = (*plan.phase_log, entry)

    def stop(self, plan: Plan, t: float, message: str) -> None:
        """STOPPED: hold the commanded posture, in the support mode of the moment."""
        if plan.agent is not None:
            self._driver.end_episode(plan, t, reached=False)
        plan.phase, plan.phase_start, plan.message = GaitPhase.STOPPED, t, message
        plan.agent, plan.pending = None, None
        plan.v_cmd = np.zeros_like(plan.v_cmd)

    # -- double support ------------------------------------------------------
    def _start_shift(self, plan: Plan, t: float, final: bool = False):
        footsteps = plan.footsteps
        planned = footsteps.soles_before(plan.steps_completed)
        if final:
            plan.goal_kind = "both"
            heading = midpoint(planned["left"].pose, planned["right"].pose)[2]
        else:
            # The next stance sole: the one the next step does not move.
            plan.goal_kind = other_side(footsteps.steps[plan.steps_completed].side)
            heading = planned[plan.goal_kind].yaw
        if footsteps.follow == "world":
            plan.heading = heading
        if footsteps.turns:
            plan.pelvis_yaw = heading
        plan.phase = GaitPhase.FINAL_SHIFT if final else GaitPhase.SHIFT
        plan.mode = SupportMode.DOUBLE
        plan.v_cmd = np.zeros_like(plan.v_cmd)
        self._driver.begin_episode(plan, "double", t)
        plan.phase_start = t

    def _shift_tick(self, plan: Plan, t: float, status, learners):
        if self._driver.drive(plan, status, BOTH, learners):
            self._driver.end_episode(plan, t, reached=True)
            plan.phase, plan.phase_start = GaitPhase.CONVERGE, t
        elif t > plan.phase_start + self._config.episode_timeout:
            self.stop(plan, t, "the CoM shift did not reach its goal in time")

    def _converge_tick(self, plan: Plan, t: float):
        """Wait until the measured CoM is in the goal region, or has caught up with the
        commanded CoM (which is in it) to ``converge_fraction`` of the goal tolerance."""
        view = self._view
        com = view.com()
        tol = self._safety.goal_tolerance
        lag = np.linalg.norm(com[:2] - view.commanded_com(plan.q_cmd)[:2])
        caught_up = lag <= self._config.converge_fraction * tol
        if caught_up or polygon.in_goal_region(view.goal_point(plan.goal_kind), com, tol):
            if plan.goal_kind == "both":
                plan.phase, plan.phase_start = GaitPhase.STAND, t
            else:
                self._start_swing(plan, t)
        elif t > plan.phase_start + self._config.goal_settle_timeout:
            if plan.goal_kind != "both" and self._safe_on_sole(plan.goal_kind, com):
                # The body settled short of the goal (a steady tracking error, seen in
                # twisted stances of turning walks) but well inside the stance sole.
                self._start_swing(plan, t)
            else:
                self.stop(plan, t, "the measured CoM did not settle in the goal region")

    def _safe_on_sole(self, side: str, com: np.ndarray) -> bool:
        """Whether the measured CoM is inside sole ``side`` by the penalty band and the
        goal tolerance (the single support it is about to enter is safe)."""
        sole = polygon.sole_polygon(self._view.sole_poses((side,))[side])
        margin = self._safety.penalty_band_width + self._safety.goal_tolerance
        return polygon.signed_distance(sole, com[:2]) >= margin

    # -- single support ------------------------------------------------------
    def _start_swing(self, plan: Plan, t: float):
        stance = plan.goal_kind
        swing = other_side(stance)
        soles = self._view.sole_poses()
        foothold = plan.footsteps.steps[plan.steps_completed]
        if plan.footsteps.follow == "world":
            land, yaw = np.array([foothold.x, foothold.y]), foothold.yaw
        else:  # the straight walk: step_length ahead of the measured stance sole
            land = soles[swing].translation().copy()
            land[0] = soles[stance].translation()[0] + plan.footsteps.step_length
            yaw = None
        plan.q_cmd = place_on_sole(self._solver, plan.q_cmd, stance, soles[stance])
        X_start = self._view.commanded_sole_poses(plan.q_cmd, (swing,))[swing]
        plan.swing_motion = SwingSolePath(X_start, land, self._config.swing, t, yaw)
        plan.mode = single_support(stance)
        plan.phase, plan.phase_start = GaitPhase.SWING, t
        plan.agent, plan.pending = None, None

    def _swing_tick(self, plan: Plan, t: float, status, swing_forces, learners):
        cfg, model = self._config, self._view.model
        stance = plan.goal_kind
        swing = other_side(stance)
        leg = model.leg(swing)
        landing = t > plan.phase_start + cfg.touchdown_search_fraction * cfg.swing.duration
        if cfg.recovery and not plan.put_down and not landing:
            margin = self.capture_point_margin(stance)
            if margin < cfg.put_down_margin:
                tries = sum(r["step_index"] == plan.steps_completed for r in plan.recoveries)
                if tries >= cfg.max_put_downs:
                    self.stop(plan, t, f"pushed off balance: step {plan.steps_completed + 1} "
                              f"given up {tries} times")  # fmt: skip
                    return
                self._put_down(plan, t, stance, margin)
        # The swing sole follows its world path whatever the agent does to the body:
        # the swing leg's joints are solved each tick for the commanded body.
        q_before = plan.q_cmd[model.q_index[leg]].copy()
        q_cmd = self._place_base(plan.q_cmd, (stance,))
        plan.q_cmd = swing_leg_ik(self._solver, q_cmd, swing, plan.swing_motion.pose(t))
        plan.v_cmd = np.zeros_like(plan.v_cmd)
        plan.v_cmd[leg] = (plan.q_cmd[model.q_index[leg]] - q_before) / cfg.planner_period
        plan.swing_force = swing_forces()[swing]
        agent_name = f"single_{stance}"
        if not plan.put_down and (
            plan.agent == agent_name or not self._driver.in_goal(plan, plan.q_cmd)
        ):
            if plan.agent != agent_name:
                self._driver.begin_episode(plan, agent_name, t)
            if self._driver.drive(plan, status, (stance,), learners):
                self._driver.end_episode(plan, t, reached=True)
                plan.agent = None
        if touched_down(plan.swing_force, self.touchdown_force, plan.put_down or landing):
            if plan.agent is not None:
                self._driver.end_episode(plan, t, reached=False)
            self._touchdown(plan, t)
        elif t > plan.swing_motion.end_time:
            what = "the put-down foot's" if plan.put_down else "touch-down"
            self.stop(plan, t, f"{what} was not confirmed by contact force")

    def capture_point_margin(self, stance: str) -> float:
        """Signed distance [m] of the measured capture point p_WCm + v_WCm / w (ground
        projection; w = sqrt(g / z), z the CoM's height over the stance sole) to the
        edge of the stance sole: positive inside, negative outside."""
        view = self._view
        X_WS = view.sole_poses((stance,))[stance]
        com, v_com = view.com(), view.com_velocity()
        height = max(com[2] - X_WS.translation()[2], 0.05)
        omega = math.sqrt(9.81 / height)
        capture = com[:2] + v_com[:2] / omega
        return polygon.signed_distance(polygon.sole_polygon(X_WS), capture)

    def _put_down(self, plan: Plan, t: float, stance: str, margin: float) -> None:
        """Gives up the swing: the sole goes straight down from its commanded pose now."""
        X_now = plan.swing_motion.pose(t)
        xy = X_now.translation()[:2]
        cfg = self._config
        plan.swing_motion = PutDownPath(X_now, cfg.swing, t, cfg.put_down_duration)
        plan.put_down = True
        if plan.agent is not None:
            self._driver.end_episode(plan, t, reached=False)
            plan.agent, plan.pending = None, None
        record = {
            "t": t,
            "swing": other_side(stance),
            "stance": stance,
            "step_index": plan.steps_completed,  # the step given up (taken again), from 0
            "capture_point_margin_m": float(margin),
            "swing_xy": [float(xy[0]), float(xy[1])],
        }
        plan.recoveries = (*plan.recoveries, record)

    def _touchdown(self, plan: Plan, t: float):
        """Re-anchor on the measured landed posture, then normalise it (REANCHOR). A
        put-down foot (recovery) is not a step: the same step is taken again.

        The normalised posture has both soles where they measure made level
        (``level_pose``, as the controller and the safety system anchor): a foot may be
        confirmed down while still on its heel, and a posture keeping that pitch would,
        once the foot is flat, stand 4 cm off where its CoM was put (2 deg at the
        ankle)."""
        view, model = self._view, self._view.model
        q_meas = view.plant.GetPositions(view.measured).copy()
        soles = {side: level_pose(X_WS) for side, X_WS in view.sole_poses().items()}
        com = view.com()
        q_start = q_meas.copy()
        q_start[model.q_index[self._back]] = self._q_nominal[model.q_index[self._back]]
        put_down, plan.put_down = plan.put_down, False
        if not put_down:
            plan.steps_completed += 1
        footsteps = plan.footsteps
        R_WP = None
        if footsteps.turns:  # the pelvis turns to the next stance sole (or the goal)
            planned = footsteps.soles_before(plan.steps_completed)
            if plan.steps_completed < len(footsteps):
                side = other_side(footsteps.steps[plan.steps_completed].side)
                plan.pelvis_yaw = planned[side].yaw
            else:
                plan.pelvis_yaw = midpoint(planned["left"].pose, planned["right"].pose)[2]
            R_WP = pelvis_rotation(plan.pelvis_yaw)
        tasks = PostureTasks(soles, com[:2], R_WP=R_WP, pelvis_z=self._pelvis_z)
        target = self._solver.solve(q_start, tasks)
        target_joints = np.clip(target[model.q_index], model.position_lower, model.position_upper)
        plan.reanchor = PostureShift(
            q_meas[model.q_index], target_joints, t, self._config.reanchor_duration
        )
        plan.q_cmd = q_meas
        plan.v_cmd = np.zeros_like(plan.v_cmd)
        plan.mode = SupportMode.DOUBLE
        stance = plan.goal_kind
        swing = other_side(stance)
        land, base = soles[swing].translation(), soles[stance].translation()
        if put_down:
            landed = {"touchdown_time": t, "landing_xy": [float(land[0]), float(land[1])]}
            plan.recoveries = (*plan.recoveries[:-1], {**plan.recoveries[-1], **landed})
        else:
            step = {
                "index": plan.steps_completed,
                "swing": swing,
                "stance": stance,
                "touchdown_time": t,
                "step_length_m": float(land[0] - base[0]),
                "landing_xy": [float(land[0]), float(land[1])],
                "stance_xy": [float(base[0]), float(base[1])],
                "swing_start_time": plan.phase_start,
                "landing_yaw": yaw_of(soles[swing]),
                "planned": list(footsteps.steps[plan.steps_completed - 1].pose),
            }
            plan.steps_log = (*plan.steps_log, step)
        plan.phase, plan.phase_start = GaitPhase.REANCHOR, t
        plan.agent, plan.pending, plan.swing_force = None, None, 0.0

    def _place_base(self, q: np.ndarray, stance) -> np.ndarray:
        """q with its base moved so the (last) stance sole is where it measures now."""
        side = stance[-1]
        X_WS = self._view.sole_poses((side,))[side]
        return place_on_sole(self._solver, q, side, X_WS)

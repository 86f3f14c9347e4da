"""GaitPlanner: the thesis' static gait cycle, with three approximate-Q-learning agents.

Phases (``GaitPhase``), at ``GaitConfig.planner_period``:

1. SETTLE: hold the measured posture for ``settle_duration``.
2. SHIFT (double support): agent ``double`` moves the CoM, one compass action per
   tick, to the goal: the centre of the sole further ahead (the right one if neither).
3. CONVERGE: the *commanded* CoM reached the goal; wait until the *measured* CoM is
   within the goal tolerance too (the body lags its targets).
4. SWING (single support on the goal foot): the swing leg follows the computed path
   (``kinematics.SwingSolePath``, in the world frame: lift, forward so the landing
   sole ends ``step_length`` ahead of the stance sole, lower, then probe down; the
   swing leg's joints are solved for it each tick); whenever the
   commanded CoM leaves the stance sole's goal region (the swing leg's mass moves it)
   agent ``single_left`` / ``single_right`` acts to bring it back. Touch-down is
   confirmed by the swing foot's contact force.
5. REANCHOR (double support): the targets are re-anchored on the measured landed
   posture and moved, over ``reanchor_duration``, to the posture with both soles where
   they are, the CoM where it is, the pelvis upright at the nominal height and the
   back joints at nominal (this undoes the torso pitch the ``thesis`` map uses).
6. Back to 2 with the other foot, until ``steps`` steps are done; then FINAL_SHIFT
   to the middle of the two sole centres, and STAND.
STOPPED is entered on a fall, a missed touch-down or a timeout.

Learning (THESIS.md section 6). The agents' state is the compass direction from the
*commanded* CoM (forward kinematics of the planner's own targets, with the stance
soles where they measure) to the goal, and to the nearest point of the penalty band
(``safety.penalty_direction``). Rewards: +20 on reaching the goal region, -10 when the
safety system vetoed the proposal (the move did not happen) or the measured CoM is in
the penalty band (then the reverse action is executed), -0.001 otherwise. The
veto verdict on a proposal arrives with the safety status one planner tick later
(the safety system runs at twice the planner's rate).

Action maps (``GaitConfig.action_map``), each action being a compass displacement
(x forward = north, y left = west; diagonals one unit on both axes) of size
``com_increment``:
- ``com_jacobian``: the constrained CoM Jacobian step (``PostureSolver.com_step``): the
  CoM moves by the displacement with the stance soles fixed, the pelvis upright and at
  the nominal height; in single support only the stance leg and the base move.
- ``thesis``: joint sets: double support, hip roll and ankle roll of both legs
  together (feet stay parallel to the ground) for the frontal component and torso
  pitch (``back_bky``) for the sagittal one; single support, the stance leg's hip and
  ankle roll (frontal) and hip and ankle pitch (sagittal), with the swing leg's hip
  angles changed alike so it stays aligned with the stance leg. In double support the
  left leg then takes a small IK correction that keeps its sole in place (the hips'
  mirrored offsets make the common roll only approximately a parallelogram). Each set's angle
  increment is ``com_increment`` divided by its CoM lever (dCoM / dangle at the
  nominal posture, by forward kinematics).

The agents are plain Python objects held by the planner (not in the Context): they
learn online across the whole simulation. The phase machine lives in the Context.
"""

import copy
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.systems.framework import EventStatus, LeafSystem

from atlas_drake import safety as geometry
from atlas_drake.control import SupportMode
from atlas_drake.kinematics import (
    PostureError,
    PostureSolver,
    PostureTasks,
    SwingPlan,
    SwingSolePath,
    place_on_sole,
    sole_poses,
    swing_leg_ik,
)
from atlas_drake.learning import (
    ACTION_DISPLACEMENTS,
    GOAL,
    PENALTY,
    REVERSE_ACTION,
    ApproximateQAgent,
    direction_index,
    state_from_vectors,
    transition_reward,
)
from atlas_drake.motion import PostureShift
from atlas_drake.robot import SIDE_PREFIX, SIDES, AtlasModel, com_position, foot_normal_forces
from atlas_drake.safety import SAFETY_STATUS_NAMES
from atlas_drake.scenario import GaitConfig, SafetyConfig

AGENT_NAMES = ("double", "single_left", "single_right")
#: Largest change of any joint target in one planner tick of an action [rad].
MAX_JOINT_STEP = 0.05


class GaitPhase(IntEnum):
    SETTLE = 0
    SHIFT = 1
    CONVERGE = 2
    SWING = 3
    REANCHOR = 4
    FINAL_SHIFT = 5
    STAND = 6
    STOPPED = 7


PLANNER_STATUS_NAMES = (
    "phase",  # GaitPhase value [-]
    "agent",  # index in AGENT_NAMES of the agent acting, -1 for none [-]
    "state",  # the agent's current state index (0-65), -1 when no agent acts [-]
    "action",  # the action taken this tick (0-7), -1 for none [-]
    "reward",  # reward of the transition learned from this tick [-]
    "episode",  # episodes finished by the acting agent [-]
    "episode_return",  # return of the acting agent's current episode so far [-]
    "steps_completed",  # confirmed touch-downs [-]
    "vetoes",  # proposals the safety system refused so far [-]
    "penalties",  # transitions punished so far (vetoes + measured CoM in penalty) [-]
    "commanded_com_x",  # CoM of the commanded targets, x [m]
    "commanded_com_y",  # same, y [m]
    "goal_x",  # the current goal point, x [m]
    "goal_y",  # same, y [m]
    "swing_force",  # normal force on the swing foot (0 off single support) [N]
    "support_mode",  # the SupportMode output [-]
)
_P = {n: i for i, n in enumerate(PLANNER_STATUS_NAMES)}
_S = {n: i for i, n in enumerate(SAFETY_STATUS_NAMES)}


@dataclass
class EpisodeLog:
    """One finished episode of one agent (kept by the planner for the plots)."""

    agent: str
    start_time: float
    end_time: float
    steps: int
    episode_return: float
    reached_goal: bool


@dataclass
class _Macro:
    """The action being executed: one grid unit in ``ticks_left`` more increments."""

    state: int  # the agent's state when the action was chosen
    action: int  # compass action 0-7
    ticks_left: int  # increments still to apply
    q_last_approved: np.ndarray  # q_cmd before the latest increment (undone on a veto)
    reverse: bool = False  # a forced move out of the penalty band (not learned from)


@dataclass
class _Plan:
    """The phase machine's state (abstract state of the planner)."""

    phase: GaitPhase
    q_cmd: np.ndarray  # commanded plant positions (base placed on the stance soles)
    v_cmd: np.ndarray  # commanded joint velocities (30), actuator order
    phase_start: float = 0.0
    mode: SupportMode = SupportMode.DOUBLE
    goal_kind: str = "right"  # "left", "right" or "both"
    agent: str | None = None
    pending: _Macro | None = None  # the action being executed
    agent_state: int = -1
    action: int = -1
    reward: float = 0.0
    episode_return: float = 0.0
    episode_steps: int = 0
    episode_start: float = 0.0
    steps_completed: int = 0
    vetoes: int = 0
    penalties: int = 0
    swing_motion: object = None
    reanchor: object = None
    swing_force: float = 0.0
    message: str = ""


class GaitPlanner(LeafSystem):
    """The gait cycle and the three learning agents (see the module docstring).

    Input ports:
    - ``estimated_state`` (nq + nv): plant state [m, rad, m/s, rad/s].
    - ``safety_status`` (``len(SAFETY_STATUS_NAMES)``): the safety system's status.
    - ``contact_results`` (ContactResults): for touch-down.

    Output ports (from the state: no direct feedthrough):
    - ``proposed_joint_targets`` (60): q_d then v_d of the 30 joints, actuator order
      [rad, rad/s].
    - ``support_mode`` (1): ``SupportMode``.
    - ``planner_status`` (``len(PLANNER_STATUS_NAMES)``): see PLANNER_STATUS_NAMES.
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        model: AtlasModel,
        q_nominal: np.ndarray,
        config: GaitConfig,
        safety_config: SafetyConfig,
        agents: dict,
        rng: np.random.Generator,
    ):
        super().__init__()
        self._plant, self._model, self._config = plant, model, config
        self._safety = safety_config
        self._agents = agents
        self._rng = rng
        self._context = plant.CreateDefaultContext()
        self._solver = PostureSolver(plant, model)
        self._pelvis_z = _pelvis_height(plant, model, q_nominal)
        self._q_nominal = np.array(q_nominal)
        self._back = model.groups["back"]
        self._swing_plan = SwingPlan(
            config.lift_height,
            config.swing_duration,
            config.landing_depth,
            config.probe_depth,
            config.probe_duration,
        )
        self._fk_ctx = plant.CreateDefaultContext()  # for the commanded configuration
        self._knees = np.array([model.index(f"{SIDE_PREFIX[s]}_leg_kny") for s in SIDES])
        # The joints the action maps move (legs and back), whose limits an action checks.
        self._moved = np.concatenate([model.leg("left"), model.leg("right"), model.groups["back"]])
        self._map = (
            ComJacobianMap(self._solver, self._pelvis_z)
            if config.action_map == "com_jacobian"
            else ThesisMap(plant, model, q_nominal, self._solver)
        )
        self.episodes: list[EpisodeLog] = []  # every finished episode, in order
        self.phase_log: list[dict] = []  # every phase change: time, phase, goal, sole poses
        self.steps_log: list[dict] = []  # every confirmed touch-down
        self.episode_counts = {name: 0 for name in AGENT_NAMES}
        n = len(model.joint_names)
        nx = plant.num_positions() + plant.num_velocities()
        self._state_port = self.DeclareVectorInputPort("estimated_state", nx)
        self._status_port = self.DeclareVectorInputPort("safety_status", len(SAFETY_STATUS_NAMES))
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults())
        )
        self._plan = self.DeclareAbstractState(
            AbstractValue.Make(_Plan(GaitPhase.SETTLE, np.array(q_nominal), np.zeros(n)))
        )
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(config.planner_period, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "proposed_joint_targets",
            2 * n,
            self._calc_targets,
            prerequisites_of_calc={self.abstract_state_ticket(self._plan)},
        )
        self.DeclareVectorOutputPort(
            "support_mode",
            1,
            self._calc_mode,
            prerequisites_of_calc={self.abstract_state_ticket(self._plan)},
        )
        self.DeclareVectorOutputPort(
            "planner_status",
            len(PLANNER_STATUS_NAMES),
            self._calc_status,
            prerequisites_of_calc={self.abstract_state_ticket(self._plan)},
        )

    @property
    def agents(self) -> dict:
        """name -> ApproximateQAgent (learning online during the simulation)."""
        return self._agents

    # ---------------------------------------------------------------- outputs
    def _plan_of(self, context) -> _Plan:
        return context.get_abstract_state(int(self._plan)).get_value()

    def _calc_targets(self, context, output):
        plan = self._plan_of(context)
        output.SetFromVector(np.concatenate([plan.q_cmd[self._model.q_index], plan.v_cmd]))

    def _calc_mode(self, context, output):
        output.SetFromVector([float(self._plan_of(context).mode)])

    def _calc_status(self, context, output):
        plan = self._plan_of(context)
        out = np.zeros(len(PLANNER_STATUS_NAMES))
        com = self._commanded_com(plan.q_cmd)
        goal = self._goal_point(plan) if plan.phase != GaitPhase.STOPPED else com
        out[:] = [
            plan.phase,
            AGENT_NAMES.index(plan.agent) if plan.agent else -1,
            plan.agent_state,
            plan.action,
            plan.reward,
            self.episode_counts[plan.agent] if plan.agent else 0,
            plan.episode_return,
            plan.steps_completed,
            plan.vetoes,
            plan.penalties,
            com[0],
            com[1],
            goal[0],
            goal[1],
            plan.swing_force,
            float(plan.mode),
        ]
        output.SetFromVector(out)

    # ------------------------------------------------------------ the machine
    def _initialize(self, context, state):
        x = self._state_port.Eval(context)
        q = x[: self._plant.num_positions()].copy()
        plan = _Plan(GaitPhase.SETTLE, q, np.zeros(len(self._model.joint_names)))
        plan.phase_start = context.get_time()
        state.get_mutable_abstract_state(int(self._plan)).set_value(plan)
        return EventStatus.Succeeded()

    def _update(self, context, state):
        try:
            return self._advance(context, state)
        except PostureError as e:
            # A swing, re-anchor or base placement with no solution: stop and stand.
            plan = copy.copy(self._plan_of(context))
            self._stop(plan, context.get_time(), f"no posture for the targets ({e})")
            self._log_phase(plan, context.get_time())
            state.get_mutable_abstract_state(int(self._plan)).set_value(plan)
            return EventStatus.Succeeded()

    def _advance(self, context, state):
        t = context.get_time()
        # A new plan value: the one in the context is never modified in place.
        plan = copy.copy(self._plan_of(context))
        plan.pending = copy.copy(plan.pending)
        x = self._state_port.Eval(context)
        status = self._status_port.Eval(context)
        self._plant.SetPositionsAndVelocities(self._context, x)
        q_meas = x[: self._plant.num_positions()].copy()
        plan.action, plan.reward = -1, 0.0
        cfg = self._config
        phase_before = plan.phase
        if status[_S["fallen"]] > 0.5 and plan.phase != GaitPhase.STOPPED:
            self._stop(plan, t, "the safety system detected a fall")
        phase = plan.phase
        if phase == GaitPhase.SETTLE:
            if t >= plan.phase_start + cfg.settle_duration:
                self._start_shift(plan, t, q_meas, final=cfg.steps == 0)
        elif phase in (GaitPhase.SHIFT, GaitPhase.FINAL_SHIFT):
            self._shift_tick(plan, t, status)
        elif phase == GaitPhase.CONVERGE:
            self._converge_tick(plan, t, q_meas)
        elif phase == GaitPhase.SWING:
            self._swing_tick(plan, t, status, context)
        elif phase == GaitPhase.REANCHOR:
            q = plan.q_cmd.copy()
            q[self._model.q_index] = plan.reanchor.eval(t)[0]
            plan.q_cmd = self._place_base(q, ("left", "right"))
            if t >= plan.reanchor.end_time:
                if plan.steps_completed < cfg.steps:
                    self._start_shift(plan, t, q_meas)
                else:
                    self._start_shift(plan, t, q_meas, final=True)
        if plan.phase != phase_before or not self.phase_log:
            self._log_phase(plan, t)
        state.get_mutable_abstract_state(int(self._plan)).set_value(plan)
        return EventStatus.Succeeded()

    def _log_phase(self, plan: _Plan, t: float):
        soles = sole_poses(self._plant, self._context, self._model)
        entry = {
            "t": t,
            "phase": plan.phase.name,
            "goal_kind": plan.goal_kind,
            "goal_xy": [float(v) for v in self._goal_point(plan)],
            "support_mode": int(plan.mode),
        }
        for side, X in soles.items():
            yaw = float(np.arctan2(X.rotation().matrix()[1, 0], X.rotation().matrix()[0, 0]))
            entry[side] = [float(X.translation()[0]), float(X.translation()[1]), yaw]
        self.phase_log.append(entry)

    # -- double support ------------------------------------------------------
    def _start_shift(self, plan: _Plan, t: float, q_meas: np.ndarray, final: bool = False):
        soles = sole_poses(self._plant, self._context, self._model)
        if final:
            plan.goal_kind = "both"
        else:
            x = {s: soles[s].translation()[0] for s in SIDES}
            plan.goal_kind = "left" if x["left"] > x["right"] + 1e-3 else "right"
        plan.phase = GaitPhase.FINAL_SHIFT if final else GaitPhase.SHIFT
        plan.mode = SupportMode.DOUBLE
        plan.v_cmd = np.zeros_like(plan.v_cmd)
        self._begin_episode(plan, "double", t)
        plan.phase_start = t

    def _shift_tick(self, plan: _Plan, t: float, status: np.ndarray):
        if self._drive(plan, status, ("left", "right"), t):
            self._end_episode(plan, t, reached=True)
            plan.phase, plan.phase_start = GaitPhase.CONVERGE, t
        elif t > plan.phase_start + self._config.episode_timeout:
            self._stop(plan, t, "the CoM shift did not reach its goal in time")

    def _converge_tick(self, plan: _Plan, t: float, q_meas: np.ndarray):
        """Wait until the measured CoM is in the goal region, or has caught up with the
        commanded CoM (which is in it) to a quarter of the goal tolerance."""
        com = com_position(self._plant, self._context, self._model)
        tol = self._safety.goal_tolerance
        caught_up = np.linalg.norm(com[:2] - self._commanded_com(plan.q_cmd)[:2]) <= 0.25 * tol
        if caught_up or geometry.in_goal_region(self._goal_point(plan), com, tol):
            if plan.goal_kind == "both":
                plan.phase, plan.phase_start = GaitPhase.STAND, t
            else:
                self._start_swing(plan, t, q_meas)
        elif t > plan.phase_start + self._config.goal_settle_timeout:
            self._stop(plan, t, "the measured CoM did not settle in the goal region")

    # -- single support ------------------------------------------------------
    def _start_swing(self, plan: _Plan, t: float, q_meas: np.ndarray):
        stance = plan.goal_kind
        swing = "left" if stance == "right" else "right"
        soles = sole_poses(self._plant, self._context, self._model)
        land = soles[swing].translation().copy()
        land[0] = soles[stance].translation()[0] + self._config.step_length
        plan.q_cmd = place_on_sole(self._solver, plan.q_cmd, stance, soles[stance])
        self._plant.SetPositions(self._fk_ctx, plan.q_cmd)
        X_start = self._model.sole_frame(self._plant, swing).CalcPoseInWorld(self._fk_ctx)
        plan.swing_motion = SwingSolePath(X_start, land, self._swing_plan, t)
        plan.mode = SupportMode.LEFT if stance == "left" else SupportMode.RIGHT
        plan.phase, plan.phase_start = GaitPhase.SWING, t
        plan.agent, plan.pending = None, None

    def _swing_tick(self, plan: _Plan, t: float, status: np.ndarray, context):
        stance = plan.goal_kind
        swing = "left" if stance == "right" else "right"
        leg = self._model.leg(swing)
        # The swing sole follows its world path whatever the agent does to the body:
        # the swing leg's joints are solved each tick for the commanded body.
        q_before = plan.q_cmd[self._model.q_index[leg]].copy()
        q_cmd = self._place_base(plan.q_cmd, (stance,))
        plan.q_cmd = swing_leg_ik(self._solver, q_cmd, swing, plan.swing_motion.pose(t))
        plan.v_cmd = np.zeros_like(plan.v_cmd)
        plan.v_cmd[leg] = (
            plan.q_cmd[self._model.q_index[leg]] - q_before
        ) / self._config.planner_period
        forces = foot_normal_forces(self._plant, self._contact_port.Eval(context), self._model)
        plan.swing_force = forces[swing]
        agent_name = f"single_{stance}"
        if plan.agent == agent_name or not self._in_goal(plan, plan.q_cmd):
            if plan.agent != agent_name:
                self._begin_episode(plan, agent_name, t)
            if self._drive(plan, status, (stance,), t):
                self._end_episode(plan, t, reached=True)
                plan.agent = None
        lowering = t > plan.phase_start + 0.5 * self._config.swing_duration
        if lowering and plan.swing_force >= self._config.touchdown_force:
            if plan.agent is not None:
                self._end_episode(plan, t, reached=False)
            self._touchdown(plan, t)
        elif t > plan.swing_motion.end_time:
            self._stop(plan, t, "touch-down was not confirmed by contact force")

    def _touchdown(self, plan: _Plan, t: float):
        """Re-anchor on the measured landed posture, then normalise it (REANCHOR)."""
        plant, ctx, model = self._plant, self._context, self._model
        q_meas = plant.GetPositions(ctx).copy()
        soles = sole_poses(plant, ctx, model)
        com = com_position(plant, ctx, model)
        q_start = q_meas.copy()
        q_start[model.q_index[self._back]] = self._q_nominal[model.q_index[self._back]]
        target = self._solver.solve(q_start, PostureTasks(soles, com[:2], pelvis_z=self._pelvis_z))
        target_joints = np.clip(target[model.q_index], model.position_lower, model.position_upper)
        plan.reanchor = PostureShift(
            q_meas[model.q_index], target_joints, t, self._config.reanchor_duration
        )
        plan.q_cmd = q_meas
        plan.v_cmd = np.zeros_like(plan.v_cmd)
        plan.mode = SupportMode.DOUBLE
        plan.steps_completed += 1
        stance = plan.goal_kind
        swing = "left" if stance == "right" else "right"
        land, base = soles[swing].translation(), soles[stance].translation()
        self.steps_log.append(
            {
                "index": plan.steps_completed,
                "swing": swing,
                "stance": stance,
                "touchdown_time": t,
                "step_length_m": float(land[0] - base[0]),
                "landing_xy": [float(land[0]), float(land[1])],
                "stance_xy": [float(base[0]), float(base[1])],
                "swing_start_time": plan.phase_start,
            }
        )
        plan.phase, plan.phase_start = GaitPhase.REANCHOR, t
        plan.agent, plan.pending, plan.swing_force = None, None, 0.0

    # -- learning --------------------------------------------------------------
    def _begin_episode(self, plan: _Plan, agent: str, t: float):
        plan.agent, plan.pending = agent, None
        plan.episode_return, plan.episode_steps, plan.episode_start = 0.0, 0, t

    def _end_episode(self, plan: _Plan, t: float, reached: bool):
        if plan.agent is None:
            return
        self.episodes.append(
            EpisodeLog(
                plan.agent, plan.episode_start, t, plan.episode_steps, plan.episode_return, reached
            )
        )
        self.episode_counts[plan.agent] += 1

    def _drive(self, plan: _Plan, status: np.ndarray, stance, t: float) -> bool:
        """One planner tick of the acting agent; True once the goal is reached.

        An action is a compass move of one grid unit (``action_unit``), the
        displacement unit of the scaled training world, executed as ``com_increment``
        steps, one per tick. It ends early on reaching the goal region, on a veto, on
        a kinematic refusal, or when the measured CoM enters the penalty band (then
        the reverse move is executed, as in the thesis). At its end the agent learns
        from the transition and, unless the goal was reached, picks the next action.
        """
        macro = plan.pending
        punished = False
        if macro is not None:
            if status[_S["vetoed"]] > 0.5:
                plan.q_cmd = macro.q_last_approved  # the last increment never happened
                plan.vetoes += 1
                punished = True
            elif status[_S["in_penalty"]] > 0.5 and not macro.reverse:
                punished = True
            elif macro.ticks_left > 0 and not self._in_goal(plan, plan.q_cmd):
                try:
                    q_new = self._map.apply(
                        plan.q_cmd,
                        macro.action,
                        stance,
                        self._context,
                        self._plant,
                        self._model,
                        self._increment(stance),
                    )
                except PostureError:  # no posture does it: refused like a joint limit
                    q_new = None
                if q_new is not None and self._reachable(
                    q_new, plan.q_cmd, stance, self._increment(stance)
                ):
                    macro.q_last_approved, plan.q_cmd = plan.q_cmd, q_new
                    macro.ticks_left -= 1
                    if macro.ticks_left > 0 and not self._in_goal(plan, plan.q_cmd):
                        return False
                else:
                    punished = True  # a joint limit, a straight knee or a moving sole
            plan.penalties += int(punished)
            s_next = self._agent_state(plan, stance)
            if not macro.reverse:
                reward = transition_reward(s_next == GOAL and not punished, punished)
                self._agents[plan.agent].update(
                    macro.state, macro.action, reward, PENALTY if punished else s_next, punished
                )
                plan.reward = reward
                plan.episode_return += reward
            plan.pending = None
            if punished and status[_S["in_penalty"]] > 0.5 and not macro.reverse:
                self._start_action(plan, s_next, REVERSE_ACTION[macro.action], reverse=True)
                return False
        else:
            s_next = self._agent_state(plan, stance)
        plan.agent_state = s_next
        if s_next == GOAL:
            return True
        if s_next == PENALTY:  # the commanded CoM is in the band: head for the goal
            toward_goal = direction_index(
                self._goal_point(plan) - self._commanded_com(plan.q_cmd)[:2]
            )
            self._start_action(plan, s_next, toward_goal, reverse=True)
            return False
        self._start_action(plan, s_next, self._agents[plan.agent].act(s_next, self._rng))
        return False

    def _start_action(self, plan: _Plan, state: int, action: int, reverse: bool = False):
        cfg = self._config
        ticks = max(1, int(round(cfg.action_unit / cfg.com_increment)))
        if plan.mode != SupportMode.DOUBLE:
            ticks = max(1, int(round(cfg.single_action_unit / cfg.single_com_increment)))
        plan.pending = _Macro(state, int(action), ticks, plan.q_cmd, reverse)
        plan.action = int(action)
        plan.episode_steps += int(not reverse)

    def _increment(self, stance) -> float:
        """CoM displacement of one tick of an action [m]."""
        cfg = self._config
        return cfg.com_increment if len(stance) == 2 else cfg.single_com_increment

    def _reachable(self, q_new: np.ndarray, q_old: np.ndarray, stance, increment: float) -> bool:
        """Whether one increment of an action is a sound move: within the joint limits,
        knees bent by ``min_knee_bend``, every joint moved by less than
        ``MAX_JOINT_STEP``, the commanded CoM moved by 0.2 to 3 increments (not stuck
        at a limit, no IK jump), and the stance soles where they measure (1 mm)."""
        model, moved = self._model, self._moved
        joints = q_new[model.q_index]
        if np.max(np.abs(joints - q_old[model.q_index])) > MAX_JOINT_STEP:
            return False
        shift = np.linalg.norm(self._commanded_com(q_new)[:2] - self._commanded_com(q_old)[:2])
        if not 0.2 * increment <= shift <= 3.0 * increment:
            return False
        if np.any(joints[moved] < model.position_lower[moved]) or np.any(
            joints[moved] > model.position_upper[moved]
        ):
            return False
        if np.any(joints[self._knees] < self._config.min_knee_bend):
            return False
        self._plant.SetPositions(self._fk_ctx, q_new)
        commanded = sole_poses(self._plant, self._fk_ctx, model, stance)
        measured = sole_poses(self._plant, self._context, model, stance)
        return all(
            np.linalg.norm(commanded[s].translation() - measured[s].translation()) < 1e-3
            for s in stance
        )

    def _agent_state(self, plan: _Plan, stance) -> int:
        soles = sole_poses(self._plant, self._context, self._model, stance)
        polygon = geometry.support_polygon([geometry.sole_polygon(X) for X in soles.values()])
        com = self._commanded_com(plan.q_cmd)[:2]
        goal = self._goal_point(plan)
        band = geometry.penalty_direction(polygon, com, self._safety.penalty_band_width)
        return state_from_vectors(goal - com, band, goal_tolerance=self._safety.goal_tolerance)

    def _in_goal(self, plan: _Plan, q: np.ndarray) -> bool:
        com = self._commanded_com(q)
        return geometry.in_goal_region(self._goal_point(plan), com, self._safety.goal_tolerance)

    # -- helpers -----------------------------------------------------------------
    def _goal_point(self, plan: _Plan) -> np.ndarray:
        soles = sole_poses(self._plant, self._context, self._model)
        centres = {s: X.translation()[:2] for s, X in soles.items()}
        return geometry.goal_point(centres, plan.goal_kind)

    def _commanded_com(self, q_cmd: np.ndarray) -> np.ndarray:
        """CoM of the commanded configuration (its own context; the measured one is kept)."""
        self._plant.SetPositions(self._fk_ctx, q_cmd)
        return com_position(self._plant, self._fk_ctx, self._model)

    def _place_base(self, q: np.ndarray, stance) -> np.ndarray:
        """q with its base moved so the (last) stance sole is where it measures now."""
        side = stance[-1]
        X_WS = sole_poses(self._plant, self._context, self._model, (side,))[side]
        return place_on_sole(self._solver, q, side, X_WS)

    def _stop(self, plan: _Plan, t: float, message: str):
        """STOPPED: hold the commanded posture, in the support mode of the moment."""
        if plan.agent is not None:
            self._end_episode(plan, t, reached=False)
        plan.phase, plan.phase_start, plan.message = GaitPhase.STOPPED, t, message
        plan.agent, plan.pending = None, None
        plan.v_cmd = np.zeros_like(plan.v_cmd)

    def plan(self, context) -> "_Plan":
        """The phase machine's state in a (planner) context: phase, steps_completed, ..."""
        return self._plan_of(context)

    def message(self, context) -> str:
        """Why the planner stopped ('' when it did not)."""
        return self._plan_of(context).message


def _pelvis_height(plant, model, q) -> float:
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    return float(model.pelvis(plant).EvalPoseInWorld(ctx).translation()[2])


class ComJacobianMap:
    """Action -> the constrained CoM-Jacobian step (see the module docstring)."""

    def __init__(self, solver: PostureSolver, pelvis_z: float):
        self._solver, self._pelvis_z = solver, pelvis_z

    def apply(self, q_cmd, action, stance, context, plant, model, increment) -> np.ndarray:
        """q_cmd moved so the CoM goes ``increment`` [m] along the action's direction."""
        soles = sole_poses(plant, context, model, stance)
        dp = increment * np.asarray(ACTION_DISPLACEMENTS[action], dtype=float)
        tasks = PostureTasks(soles, None, pelvis_z=self._pelvis_z)
        return self._solver.com_step(q_cmd, tasks, dp, free_legs=stance)


class ThesisMap:
    """Action -> joint-set increments of the thesis (see the module docstring)."""

    def __init__(self, plant, model: AtlasModel, q_nominal, solver: PostureSolver):
        self._model, self._solver = model, solver
        n = len(model.joint_names)

        def vec(entries):
            d = np.zeros(n)
            for name, sign in entries:
                d[model.index(name)] = sign
            return d

        roll_both = vec([("l_leg_hpx", 1), ("r_leg_hpx", 1), ("l_leg_akx", -1), ("r_leg_akx", -1)])
        pitch_torso = vec([("back_bky", 1)])
        self._double = (
            self._scaled(plant, q_nominal, pitch_torso, 0),
            self._scaled(plant, q_nominal, roll_both, 1),
        )
        self._single = {}
        for stance in SIDES:
            swing = "left" if stance == "right" else "right"
            ps, pw = SIDE_PREFIX[stance], SIDE_PREFIX[swing]
            frontal = vec(
                [
                    (f"{ps}_leg_hpx", 1),
                    (f"{ps}_leg_akx", -1),
                    (f"{pw}_leg_hpx", 1),
                    (f"{pw}_leg_akx", -1),
                ]
            )
            sagittal = vec([(f"{ps}_leg_hpy", 1), (f"{ps}_leg_aky", -1), (f"{pw}_leg_hpy", 1)])
            self._single[stance] = (
                self._scaled(plant, q_nominal, sagittal, 0, stance),
                self._scaled(plant, q_nominal, frontal, 1, stance),
            )
        # Keep clear of the hard joint limits: a joint driven onto its stop jolts the body.
        self._lower, self._upper = model.position_lower + 0.05, model.position_upper - 0.05

    def _scaled(self, plant, q_nominal, d, axis, stance="right"):
        """d scaled so it moves the CoM by 1 m per unit along +axis, to first order (FK
        with the stance sole kept where it is: it is the body that moves over the feet)."""
        model = self._model
        ctx = plant.CreateDefaultContext()
        plant.SetPositions(ctx, q_nominal)
        X = sole_poses(plant, ctx, model, (stance,))
        h = 1e-4
        coms = []
        for sign in (-1.0, 1.0):
            q = np.array(q_nominal)
            q[model.q_index] += sign * h * d
            q = place_on_sole(self._solver, q, stance, X[stance])
            plant.SetPositions(ctx, q)
            coms.append(com_position(plant, ctx, model)[axis])
        lever = (coms[1] - coms[0]) / (2 * h)
        return d / lever

    def apply(self, q_cmd, action, stance, context, plant, model, increment) -> np.ndarray:
        """q_cmd with the joint sets moved for a CoM displacement ``increment`` [m]."""
        dx, dy = ACTION_DISPLACEMENTS[action]
        dx, dy = dx * increment, dy * increment
        sets = self._double if len(stance) == 2 else self._single[stance[0]]
        q = np.array(q_cmd)
        joints = q[model.q_index] + dx * sets[0] + dy * sets[1]
        q[model.q_index] = np.clip(joints, self._lower, self._upper)
        soles = sole_poses(plant, context, model, stance)
        q = place_on_sole(self._solver, q, stance[-1], soles[stance[-1]])  # right in double
        if len(stance) == 2:
            # The legs' hip offsets are mirrored, so rolling both legs alike is not an
            # exact parallelogram: close the chain with the left leg (a small IK
            # correction of its six joints keeps the left sole where it is).
            q = swing_leg_ik(self._solver, q, "left", soles["left"])
        return q


def make_agents(
    seed_sequence: np.random.SeedSequence, parameters=None, pretrain: bool = True, curriculum=None
) -> tuple[dict, dict]:
    """The three agents, each with its own generator; pre-trained by the curriculum.

    Returns (agents, pretraining results by name).
    """
    from atlas_drake.learning import pretrain_curriculum

    agents, results = {}, {}
    for name, child in zip(AGENT_NAMES, seed_sequence.spawn(len(AGENT_NAMES)), strict=True):
        rng = np.random.default_rng(child)
        agents[name] = ApproximateQAgent(rng=rng, parameters=parameters)
        if pretrain:
            results[name] = pretrain_curriculum(agents[name], curriculum, rng)
    return agents, results

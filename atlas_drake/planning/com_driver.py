"""The CoM driver: the acting agent's moves, their rewards, vetoes and soundness checks.

The agents' state is the compass direction from the *commanded* CoM (forward kinematics
of the planner's own targets, with the stance soles where they measure) to the goal,
and to the nearest point of the penalty band (``safety.polygon.penalty_direction``).
Rewards (``learning.transition_reward``): +20 on reaching the goal region, -10 when the
safety system vetoed the proposal (the move did not happen) or the measured CoM is in
the penalty band (then the reverse action is executed), -0.001 otherwise. The veto
verdict on a proposal arrives with the safety status one planner tick later (the
safety system checks each proposal at the instant the planner makes it).

The compass frame: in a walk to a goal the states and actions are expressed in the
frame of the goal sole (double support) or stance sole (single support), as planned
(``Plan.heading``): the support polygon then looks to the agents as it did in their
training (a sole's rectangle along the compass axes), so their weights transfer to any
heading. In the straight walk the heading is 0 (the world frame, unchanged).

The driver keeps no state of its own: the plan (``planning.plan.Plan``), the agents
and the random generator are passed in, and live in the planner's Context.
"""

import numpy as np
from pydrake.math import RotationMatrix

from atlas_drake.kinematics.posture import PostureError
from atlas_drake.learning import (
    ACTION_DISPLACEMENTS,
    GOAL,
    PENALTY,
    REVERSE_ACTION,
    direction_index,
    state_from_vectors,
    transition_reward,
)
from atlas_drake.planning.action_maps import ActionMap
from atlas_drake.planning.config import GaitConfig
from atlas_drake.planning.plan import EpisodeLog, Macro, Plan
from atlas_drake.planning.robot_view import RobotView
from atlas_drake.robot.contact import SupportMode
from atlas_drake.safety import polygon
from atlas_drake.safety.config import SafetyConfig

#: A macro is done when less than this remains of its displacement [m] (round-off).
_DONE = 1e-9


def _norm_of(action: int) -> float:
    """Length of a compass action's unit displacement (1, or sqrt(2) for diagonals)."""
    return float(np.linalg.norm(ACTION_DISPLACEMENTS[action]))


class ComDriver:
    """One planner tick of the acting agent (see the module docstring)."""

    def __init__(
        self, view: RobotView, action_map: ActionMap, config: GaitConfig, safety: SafetyConfig
    ):
        self._view, self._map, self._config, self._safety = view, action_map, config, safety
        model = view.model
        self._knees = np.array([model.index(f"{p}_leg_kny") for p in ("l", "r")])
        # The joints the action maps move (legs and back), whose limits an action checks.
        self._leg_and_back = np.concatenate(
            [model.leg("left"), model.leg("right"), model.groups["back"]]
        )

    # -- episodes --------------------------------------------------------------
    @staticmethod
    def begin_episode(plan: Plan, agent: str, t: float) -> None:
        plan.agent, plan.pending = agent, None
        plan.episode_return, plan.episode_steps, plan.episode_start = 0.0, 0, t
        plan.com_velocity = np.zeros(2)

    @staticmethod
    def end_episode(plan: Plan, t: float, reached: bool) -> None:
        """Records the acting agent's episode (none acting: nothing)."""
        if plan.agent is None:
            return
        log = EpisodeLog(
            plan.agent, plan.episode_start, t, plan.episode_steps, plan.episode_return, reached
        )
        plan.episodes = (*plan.episodes, log)
        plan.episode_counts = {
            **plan.episode_counts,
            plan.agent: plan.episode_counts[plan.agent] + 1,
        }

    # -- the tick --------------------------------------------------------------
    def drive(self, plan: Plan, status, stance, learners) -> bool:
        """One planner tick of the acting agent; True once the goal is reached.

        ``status``: the safety status (``SafetyStatus``); ``stance``: the stance sides;
        ``learners``: the Context's copy of the planner's ``Learners``: its ``agents``
        (name -> ApproximateQAgent, updated in place) and ``rng`` (the planner's
        generator), asked for only when an action ends (a copy on write).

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
            if status.vetoed > 0.5:
                plan.q_cmd = macro.q_last_approved  # the last increment never happened
                plan.vetoes += 1
                punished = True
            elif status.in_penalty > 0.5 and not macro.reverse:
                punished = True
            elif macro.remaining > _DONE and not self.in_goal(plan, plan.q_cmd):
                dp = self._tick_displacement(plan, macro, stance)
                q_new = self._moved(plan, dp, stance)
                increment = float(np.linalg.norm(dp)) / _norm_of(macro.action)
                if q_new is not None and self._reachable(
                    q_new,
                    plan.q_cmd,
                    stance,
                    increment,
                    lambda: self._moved(plan, np.zeros(2), stance),
                ):
                    macro.q_last_approved, plan.q_cmd = plan.q_cmd, q_new
                    macro.remaining -= float(np.linalg.norm(dp))
                    if macro.remaining > _DONE and not self.in_goal(plan, plan.q_cmd):
                        return False
                else:
                    punished = True  # a joint limit, a straight knee or a moving sole
            plan.penalties += int(punished)
            if punished:  # the move stopped (undone, refused or reversed)
                plan.com_velocity = np.zeros(2)
            s_next = self._agent_state(plan, stance)
            if not macro.reverse:
                reward = transition_reward(s_next == GOAL and not punished, punished)
                learners.agents[plan.agent].update(
                    macro.state, macro.action, reward, PENALTY if punished else s_next, punished
                )
                plan.reward = reward
                plan.episode_return += reward
            plan.pending = None
            if punished and status.in_penalty > 0.5 and not macro.reverse:
                self._start_action(plan, s_next, REVERSE_ACTION[macro.action], reverse=True)
                return False
        else:
            s_next = self._agent_state(plan, stance)
        plan.agent_state = s_next
        if s_next == GOAL:
            return True
        if s_next == PENALTY:  # the commanded CoM is in the band: head for the goal
            toward_goal = direction_index(
                to_frame(
                    self._view.goal_point(plan.goal_kind)
                    - self._view.commanded_com(plan.q_cmd)[:2],
                    plan.heading,
                )
            )
            self._start_action(plan, s_next, toward_goal, reverse=True)
            return False
        agent = learners.agents[plan.agent]
        self._start_action(plan, s_next, agent.act(s_next, learners.rng))
        return False

    def in_goal(self, plan: Plan, q: np.ndarray) -> bool:
        """Whether the CoM of commanded positions q is in the goal region."""
        com = self._view.commanded_com(q)
        goal = self._view.goal_point(plan.goal_kind)
        return polygon.in_goal_region(goal, com, self._safety.goal_tolerance)

    def _start_action(self, plan: Plan, state: int, action: int, reverse: bool = False):
        cfg = self._config
        unit, increment = cfg.action_unit, cfg.com_increment
        if plan.mode != SupportMode.DOUBLE:
            unit, increment = cfg.single_action_unit, cfg.single_com_increment
        # A whole number of increments at the constant pace (the grid unit rounded).
        ticks = max(1, int(round(unit / increment)))
        remaining = ticks * increment * _norm_of(action)
        plan.pending = Macro(state, int(action), remaining, plan.q_cmd, reverse)
        plan.action = int(action)
        plan.episode_steps += int(not reverse)

    def _tick_displacement(self, plan: Plan, macro: Macro, stance) -> np.ndarray:
        """This tick's commanded CoM displacement (compass frame) [m], along the action.

        At a constant pace (single support, or ``com_acceleration`` 0) it is one
        increment. Otherwise the commanded CoM's speed along the action rises by
        ``com_acceleration`` a tick to at most ``com_increment`` a tick, capped so the
        CoM can stop at the goal and before the penalty band (``sqrt(2 a d)``, d the
        distance to the goal or, along the move, to the band, whichever is less); a new
        action keeps the part of the last velocity along its own direction. The
        displacement is always along the action's own direction, so the agents' moves
        are the compass moves they learned. It ends at the action's unit."""
        cfg = self._config
        direction = np.asarray(ACTION_DISPLACEMENTS[macro.action], dtype=float)
        accel = cfg.com_acceleration
        if len(stance) != 2 or accel <= 0.0:
            return self._increment(stance) * direction
        dt = cfg.planner_period
        unit = direction / np.linalg.norm(direction)
        to_goal = to_frame(
            self._view.goal_point(plan.goal_kind) - self._view.commanded_com(plan.q_cmd)[:2],
            plan.heading,
        )
        carried = max(float(plan.com_velocity @ unit), 0.0)
        # The room ahead: to the goal, and to the penalty band along the move (in W).
        view = self._view
        support = polygon.support_polygon(
            [polygon.sole_polygon(X) for X in view.sole_poses(stance).values()]
        )
        c, s = np.cos(plan.heading), np.sin(plan.heading)
        u_W = np.array([c * unit[0] - s * unit[1], s * unit[0] + c * unit[1]])
        room = min(
            float(np.linalg.norm(to_goal)),
            polygon.distance_along(
                support, view.commanded_com(plan.q_cmd)[:2], u_W, self._safety.penalty_band_width
            ),
        )
        speed = min(
            carried + accel * dt,
            cfg.com_increment / dt,
            float(np.sqrt(2.0 * accel * room)),
        )
        plan.com_velocity = speed * unit
        step = min(speed * dt, macro.remaining)
        return step * unit

    def _moved(self, plan: Plan, dp: np.ndarray, stance):
        """The commanded positions with the CoM moved by ``dp`` [m] (compass frame; the
        action map's step, which also closes the chain onto the stance soles where
        they measure now); None when no posture does it (refused like a joint limit)."""
        view = self._view
        try:
            return self._map.apply(
                plan.q_cmd,
                dp,
                stance,
                view.measured,
                view.plant,
                view.model,
                plan.heading,
                pelvis_rotation(plan.pelvis_yaw),
            )
        except PostureError:
            return None

    def _increment(self, stance) -> float:
        """CoM displacement of one tick of an action [m]."""
        cfg = self._config
        return cfg.com_increment if len(stance) == 2 else cfg.single_com_increment

    def _reachable(
        self, q_new: np.ndarray, q_old: np.ndarray, stance, increment: float, reclose
    ) -> bool:
        """Whether one increment of an action is a sound move: within the joint limits,
        knees bent by ``min_knee_bend``, no joint moved by more than ``max_joint_step``,
        the commanded CoM moved by ``min_com_step_ratio`` to ``max_com_step_ratio``
        increments (not stuck at a limit, no IK jump), and the stance soles within
        ``sole_drift_tolerance`` of where they measure.

        The joint and CoM moves are judged from ``_increment_origin``: q_old, or q_old
        re-closed onto the measured soles (``reclose()``: the action with no
        displacement, or None)."""
        view, cfg, moved = self._view, self._config, self._leg_and_back
        model = view.model
        joints = q_new[model.q_index]
        q_from = self._increment_origin(q_new, q_old, stance, reclose)
        if q_from is None:
            return False
        shift = np.linalg.norm(view.commanded_com(q_new)[:2] - view.commanded_com(q_from)[:2])
        if not cfg.min_com_step_ratio * increment <= shift <= cfg.max_com_step_ratio * increment:
            return False
        if np.any(joints[moved] < model.position_lower[moved]) or np.any(
            joints[moved] > model.position_upper[moved]
        ):
            return False
        if np.any(joints[self._knees] < cfg.min_knee_bend):
            return False
        return self._sole_drift(q_new, stance) < cfg.sole_drift_tolerance

    def _increment_origin(self, q_new: np.ndarray, q_old: np.ndarray, stance, reclose):
        """The posture the increment is judged from, or None when no sound one exists.

        The action's one-step IK also closes the commanded chain onto the stance soles
        where they measure now. After a touch-down a landed sole settles away from
        where the re-anchored posture was solved for, so an increment can carry a
        re-closing larger than ``max_joint_step``. When q_new is within
        ``max_joint_step`` of q_old, the origin is q_old (the plain test). Otherwise it is
        q_old re-closed, provided q_old's soles were within ``max_reclose_drift`` of
        where they measure and the re-closing moved no joint by more than
        ``max_reclose_step``; q_new must then be within ``max_joint_step`` of it.

        The re-closing is the action map's own. ``com_jacobian`` moves the legs and
        keeps the CoM and the pelvis. ``thesis`` moves the base onto the right (or the
        stance) sole, so the commanded CoM moves with it, and closes the left leg; it
        also clips the joints into its limit margins.
        """
        qi, cfg = self._view.model.q_index, self._config

        def largest_joint_change(q_a, q_b) -> float:
            return float(np.max(np.abs(q_a[qi] - q_b[qi])))

        if largest_joint_change(q_new, q_old) <= cfg.max_joint_step:
            return q_old
        if self._sole_drift(q_old, stance) > cfg.max_reclose_drift:
            return None
        q_closed = reclose()
        if (
            q_closed is None
            or largest_joint_change(q_closed, q_old) > cfg.max_reclose_step
            or largest_joint_change(q_new, q_closed) > cfg.max_joint_step
        ):
            return None
        return q_closed

    def _sole_drift(self, q: np.ndarray, stance) -> float:
        """The largest distance of a commanded stance sole's origin (of q) from where it
        measures [m]."""
        view = self._view
        commanded, measured = view.commanded_sole_poses(q, stance), view.sole_poses(stance)
        return max(
            np.linalg.norm(commanded[s].translation() - measured[s].translation()) for s in stance
        )

    def _agent_state(self, plan: Plan, stance) -> int:
        view = self._view
        soles = view.sole_poses(stance)
        support = polygon.support_polygon([polygon.sole_polygon(X) for X in soles.values()])
        com = view.commanded_com(plan.q_cmd)[:2]
        goal = view.goal_point(plan.goal_kind)
        band = polygon.penalty_direction(support, com, self._safety.penalty_band_width)
        return state_from_vectors(
            to_frame(goal - com, plan.heading),
            to_frame(band, plan.heading),
            goal_tolerance=self._safety.goal_tolerance,
        )


def to_frame(v: np.ndarray, heading: float) -> np.ndarray:
    """A ground vector of W in the compass frame turned by ``heading`` [rad] (x along
    the sole's toe direction): the frame the agents learned in, whatever the heading."""
    if heading == 0.0:
        return v
    c, s = np.cos(heading), np.sin(heading)
    return np.array([c * v[0] + s * v[1], -s * v[0] + c * v[1]])


def pelvis_rotation(yaw: float | None):
    """The pelvis orientation a turning walk keeps (upright at ``yaw``), or None."""
    return None if yaw is None else RotationMatrix.MakeZRotation(yaw)

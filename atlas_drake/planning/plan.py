"""The gait planner's values, free of Drake: phases, status names, the plan and its records.

``Plan`` is the planner's abstract state: the phase machine's position and everything
the walk records (phase changes, touch-downs, finished episodes), so that every output
and every log is a function of the Context alone.
"""

import copy
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from atlas_drake.robot.contact import SupportMode

AGENT_NAMES = ("double", "single_left", "single_right")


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


@dataclass
class EpisodeLog:
    """One finished episode of one agent."""

    agent: str
    start_time: float  # [s]
    end_time: float  # [s]
    steps: int  # actions the agent chose [-]
    episode_return: float  # sum of its rewards [-]
    reached_goal: bool


def _shallow_copy(value):
    """``copy.copy`` of a dataclass instance, done directly (the generic path through
    ``__reduce_ex__`` takes twice as long; the planner copies its plan several times a
    tick)."""
    new = object.__new__(type(value))
    new.__dict__.update(value.__dict__)
    return new


@dataclass
class Macro:
    """The action being executed: one grid unit of CoM displacement, ``remaining`` more."""

    state: int  # the agent's state when the action was chosen
    action: int  # compass action 0-7
    remaining: float  # commanded CoM displacement still to apply (path length) [m]
    q_last_approved: np.ndarray  # q_cmd before the latest increment (undone on a veto)
    reverse: bool = False  # a forced move out of the penalty band (not learned from)

    __copy__ = _shallow_copy


@dataclass
class Plan:
    """The phase machine's state and the walk's records (abstract state of the planner).

    The records are tuples: a new plan value shares them with the old one until a
    record is added, which makes a new tuple.
    """

    phase: GaitPhase
    q_cmd: np.ndarray  # commanded plant positions (base placed on the stance soles)
    v_cmd: np.ndarray  # commanded joint velocities (30), actuator order [rad/s]
    phase_start: float = 0.0  # [s]
    mode: SupportMode = SupportMode.DOUBLE
    goal_kind: str = "right"  # "left", "right" or "both"
    agent: str | None = None
    pending: Macro | None = None  # the action being executed
    agent_state: int = -1
    action: int = -1
    reward: float = 0.0
    episode_return: float = 0.0
    episode_steps: int = 0
    episode_start: float = 0.0  # [s]
    steps_completed: int = 0
    vetoes: int = 0
    penalties: int = 0
    swing_motion: object = None  # kinematics.posture.SwingSolePath during SWING
    reanchor: object = None  # kinematics.motion.PostureShift during REANCHOR
    swing_force: float = 0.0  # [N]
    message: str = ""  # why the planner stopped
    commanded_com: np.ndarray = field(default_factory=lambda: np.zeros(3))  # p_WCm of q_cmd [m]
    goal_xy: np.ndarray = field(default_factory=lambda: np.zeros(2))  # the goal point [m]
    phase_log: tuple = ()  # dicts: every phase change (time, phase, goal, sole poses)
    steps_log: tuple = ()  # dicts: every confirmed step (not a recovery's put-down)
    episodes: tuple = ()  # EpisodeLog of every finished episode, in order
    recoveries: tuple = ()  # dicts: every swing given up and its foot put down
    put_down: bool = False  # the swing foot is being put down (recovery), not stepping
    episode_counts: dict = field(default_factory=lambda: {n: 0 for n in AGENT_NAMES})
    footsteps: object = None  # planning.footsteps.FootstepPlan, made at initialization
    # The frame of the agents' compass states and actions: the yaw of the goal sole
    # (double support), the stance sole (single support) or the feet midpoint (final
    # shift), as planned; 0 (the world) in the straight walk [rad].
    heading: float = 0.0
    # The pelvis heading of the commanded postures in a turning walk (the planned yaw
    # of the next stance sole); None: upright with the stance soles' mean yaw [rad].
    pelvis_yaw: float | None = None
    # The commanded CoM's velocity in the compass frame (``planning.com_driver``: the
    # shifts' acceleration-limited pace) [m/s].
    com_velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))

    __copy__ = _shallow_copy

    def __deepcopy__(self, memo):
        # The framework copies the planner's state at every update. The records (tuples
        # of finished entries, never changed once added), the swing and re-anchor
        # motions and the footstep plan are immutable: shared. The arrays and the
        # action being executed are copied. Generic deep copying cost a time that grew
        # with the walk's records (0.8 ms an update after a few steps).
        new = copy.copy(self)
        new.q_cmd, new.v_cmd = self.q_cmd.copy(), self.v_cmd.copy()
        new.commanded_com, new.goal_xy = self.commanded_com.copy(), self.goal_xy.copy()
        new.com_velocity = self.com_velocity.copy()
        new.episode_counts = dict(self.episode_counts)
        if self.pending is not None:
            new.pending = copy.copy(self.pending)
            new.pending.q_last_approved = self.pending.q_last_approved.copy()
        return new

    def status_vector(self) -> np.ndarray:
        """The ``planner_status`` output (PLANNER_STATUS_NAMES) of this plan."""
        goal = self.commanded_com[:2] if self.phase == GaitPhase.STOPPED else self.goal_xy
        return np.array(
            [
                self.phase,
                AGENT_NAMES.index(self.agent) if self.agent else -1,
                self.agent_state,
                self.action,
                self.reward,
                self.episode_counts[self.agent] if self.agent else 0,
                self.episode_return,
                self.steps_completed,
                self.vetoes,
                self.penalties,
                self.commanded_com[0],
                self.commanded_com[1],
                goal[0],
                goal[1],
                self.swing_force,
                float(self.mode),
            ],
            dtype=float,
        )

"""Configuration of the gait planner and of the scripted step, with ranges."""

from dataclasses import dataclass, field
from typing import ClassVar

from atlas_drake.kinematics.posture import SwingPlan
from atlas_drake.validation import Range, check, check_choice, check_ranges, positive

ACTION_MAPS = ("com_jacobian", "thesis")


@dataclass
class GoalConfig:
    """Where the walk ends: the feet midpoint's pose in the world frame (the robot
    starts at the origin facing +x), feet side by side."""

    x: float = 0.0  # [m]
    y: float = 0.0  # [m]
    yaw: float = 0.0  # heading, counter-clockwise from +x [deg]

    RANGES: ClassVar[dict] = {
        "x": Range(-20.0, 20.0, "m"),
        "y": Range(-20.0, 20.0, "m"),
        "yaw": Range(-180.0, 180.0, "deg"),
    }


@dataclass
class FootstepLimits:
    """The footstep planner's limits (``planning.footsteps``).

    Measured on the model with ``kinematics.posture.PostureSolver`` (the nominal crouch,
    pelvis at its nominal height and upright at the stance sole's heading, the CoM on
    the stance sole, on the landing sole and midway; a posture counts when every leg
    joint stays 0.05 rad inside its limits and the knees bent by 0.2 rad):
    - forward/backward reach (landing sole centre relative to the stance sole, x):
      solvable from -0.17 to +0.17 m (-0.20 m and +0.18 m fail); the legs other than
      the hip yaw keep 0.26 rad of margin at +-0.15 m;
    - stance width (lateral distance of the sole centres, nominal 0.226 m): solvable to
      0.35 m (0.38 m fails), 0.22 rad of margin at 0.35 m;
    - turn: the hip yaw ``*_leg_hpz`` ranges from -0.174 (inward) to +0.787 rad
      (outward); with the pelvis at the stance sole's heading an outward turn of the
      landing sole keeps 0.158 rad of hpz margin at 36 deg (0.089 at 40 deg; 45 deg
      fails), an inward turn fails past 5 deg.
    The per-step moves below are what the static gait walks (``step_length`` 0.12 m).
    """

    max_forward: float = 0.12  # forward move of the implied feet midpoint per step [m]
    max_backward: float = 0.10  # backward move per step [m]
    # Sideways move per step [m]. 0.08 m (stances 0.31 m wide) fell on seed 3 of the
    # side walk (0, -0.3, 0): the outer foot tipped up after touch-down.
    max_side: float = 0.06
    max_turn: float = 0.63  # outward turn of a landing sole (36 deg; hpz margin 0.16) [rad]
    max_turn_in: float = 0.0  # inward turn of a landing sole (measured: fails past 5 deg) [rad]
    reach_forward: float = 0.15  # landing sole centre ahead of the stance sole, at most [m]
    reach_backward: float = 0.15  # landing sole centre behind the stance sole, at most [m]
    min_width: float = 0.18  # lateral distance of the sole centres, at least [m]
    max_width: float = 0.28  # ... at most (kinematics: 0.35; see max_side) [m]
    min_gap: float = 0.03  # the soles' rectangles apart by this, landing and swing [m]
    max_steps: int = 100  # longest plan [-]

    RANGES: ClassVar[dict] = {
        "max_forward": positive(0.17, "m"),
        "max_backward": positive(0.17, "m"),
        "max_side": positive(0.12, "m"),
        "max_turn": positive(0.7, "rad"),  # 0.7: 40 deg, past it the hip yaw margin is gone
        "max_turn_in": Range(0.0, 0.09, "rad"),  # 5 deg measured
        "reach_forward": positive(0.17, "m"),
        "reach_backward": positive(0.17, "m"),
        "min_width": Range(0.14, 0.3, "m"),  # 0.14: the inner edges 1 cm apart
        "max_width": Range(0.2, 0.35, "m"),
        "min_gap": Range(0.0, 0.1, "m"),
        "max_steps": Range(1, 1000),
    }

    def validate(self, section: str = "gait.footsteps") -> "FootstepLimits":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check_ranges(section, self)
        check(
            self.min_width < self.max_width,
            f"{section}.min_width must be less than {section}.max_width",
        )
        return self


@dataclass
class GaitConfig:
    """The walk: ``planning.planner.GaitPlanner``, its action maps and the target smoother."""

    steps: int = 6  # steps to walk [-]
    action_map: str = "com_jacobian"  # "com_jacobian" or "thesis"
    step_length: float = 0.12  # landing sole centre ahead of the stance sole centre [m]
    action_unit: float = 0.02  # CoM displacement of one action: one unit of the grid world [m]
    com_increment: float = 0.001  # part of an action executed per planner tick [m]
    # Largest change of the commanded CoM's velocity in a double-support shift [m/s^2]:
    # the CoM speeds up to com_increment a tick along the action and slows to stop at
    # the goal; 0: every tick moves it by com_increment (a constant pace).
    com_acceleration: float = 0.0
    single_action_unit: float = 0.01  # the same in single support (a sole, not two) [m]
    single_com_increment: float = 0.0002  # the same in single support [m]
    planner_period: float = 0.01  # one agent decision per period (100 Hz) [s]
    smoother_natural_frequency: float = 10.0  # w of the target smoother [rad/s]
    settle_duration: float = 0.5  # hold at the start before the first shift [s]
    goal_settle_timeout: float = 3.0  # longest wait for the measured CoM to reach a goal [s]
    episode_timeout: float = 15.0  # longest double-support shift before giving up [s]
    reanchor_duration: float = 1.0  # after touch-down, move to the re-anchored posture [s]
    swing: SwingPlan = field(default_factory=SwingPlan)  # the swing sole's path and touch-down
    pretrain: bool = True  # pre-train the three agents with the curriculum at the start
    min_knee_bend: float = 0.2  # an action that would straighten a knee more is refused [rad]
    # The checks of one increment of an action (``planning.com_driver``):
    max_joint_step: float = 0.05  # largest change of any joint target in one increment [rad]
    # An increment may also re-close the commanded chain onto stance soles that settled
    # (``planning.com_driver``): soles off by at most this much [m], by joint changes of
    # at most this much [rad] (at least ``max_joint_step``):
    max_reclose_drift: float = 0.01
    max_reclose_step: float = 0.15
    # The commanded CoM must move by this many increments, at least (else a joint limit
    # or a singular posture stalls it) and at most (else the posture solver jumped) [-]:
    min_com_step_ratio: float = 0.2
    max_com_step_ratio: float = 3.0
    sole_drift_tolerance: float = 1e-3  # commanded stance sole off its measured pose [m]
    # CONVERGE ends once the measured CoM is this fraction of the goal tolerance from
    # the commanded CoM (or inside the goal region) [-]:
    converge_fraction: float = 0.25
    # Touch-down is looked for once this fraction of the swing path is done [-]:
    touchdown_search_fraction: float = 0.5
    thesis_limit_margin: float = 0.05  # the thesis map keeps this far off joint limits [rad]
    # Recovery (``planning.phases``): a swing is given up and its foot put straight down
    # where it is when the measured capture point p_WCm + v_WCm / w (w = sqrt(g / z),
    # z the CoM's height over the stance sole) comes closer than ``put_down_margin`` to
    # the stance sole's edge (negative: outside it); the gait then shifts and steps again.
    recovery: bool = True
    put_down_margin: float = 0.0  # [m]
    put_down_duration: float = 0.4  # the straight lowering's duration (then the probe) [s]
    max_put_downs: int = 3  # swings of one step given up before the planner stops [-]
    # Walk to this feet-midpoint pose (``planning.footsteps``) instead of ``steps``
    # straight steps of ``step_length``; None: the straight walk.
    goal: GoalConfig | None = None
    footsteps: FootstepLimits = field(default_factory=FootstepLimits)  # the plan's limits

    RANGES: ClassVar[dict] = {
        "steps": Range(0, 1000),
        "step_length": positive(0.4, "m"),  # 0.4 m: past the legs' reach in a crouch
        "action_unit": positive(0.1, "m"),
        "com_increment": positive(0.01, "m"),
        "com_acceleration": Range(0.0, 5.0, "m/s^2"),
        "single_action_unit": positive(0.05, "m"),
        "single_com_increment": positive(0.01, "m"),
        # At least the plant's 1 ms step; each tick runs a posture solve in Python.
        "planner_period": Range(1e-3, 1.0, "s"),
        "smoother_natural_frequency": positive(100.0, "rad/s"),
        "settle_duration": Range(0.0, 60.0, "s"),
        "goal_settle_timeout": positive(60.0, "s"),
        "episode_timeout": positive(600.0, "s"),
        "reanchor_duration": positive(10.0, "s"),
        "min_knee_bend": Range(0.0, 2.0, "rad"),
        "max_joint_step": positive(1.0, "rad"),
        "max_reclose_drift": positive(0.1, "m"),
        "max_reclose_step": positive(1.0, "rad"),
        "min_com_step_ratio": Range(0.0, 1.0),
        "max_com_step_ratio": Range(1.0, 100.0),
        "sole_drift_tolerance": positive(0.05, "m"),
        "converge_fraction": positive(1.0),
        "touchdown_search_fraction": Range(0.0, 1.0),
        "thesis_limit_margin": Range(0.0, 0.5, "rad"),
        "put_down_margin": Range(-0.1, 0.1, "m"),
        "put_down_duration": positive(10.0, "s"),
        "max_put_downs": Range(0, 100),
    }

    def validate(self, section: str = "gait") -> "GaitConfig":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check_choice(f"{section}.action_map", self.action_map, ACTION_MAPS)
        check_ranges(section, self)
        self.swing.validate(f"{section}.swing")
        self.footsteps.validate(f"{section}.footsteps")
        check(
            self.max_reclose_step >= self.max_joint_step,
            f"{section}.max_reclose_step must be at least {section}.max_joint_step",
        )
        if self.goal is not None:
            check_ranges(f"{section}.goal", self.goal)
        return self


@dataclass
class LoadTransferConfig:
    """The scripted single step of ``planning.scripted_step.ScriptedStep`` (an exam)."""

    stance_foot: str = "right"  # foot that carries the robot while the other steps
    shift_duration: float = 2.0  # CoM shift between the feet and onto a sole [s]
    settle_duration: float = 0.5  # hold after each shift before the next phase [s]
    step_forward: float = 0.10  # forward displacement of the swing foot [m]
    swing: SwingPlan = field(default_factory=SwingPlan)  # the swing sole's path and touch-down

    RANGES: ClassVar[dict] = {
        "shift_duration": positive(60.0, "s"),
        "settle_duration": Range(0.0, 60.0, "s"),
        "step_forward": Range(-0.4, 0.4, "m"),
    }

    def validate(self, section: str = "load_transfer") -> "LoadTransferConfig":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check_choice(f"{section}.stance_foot", self.stance_foot, ("left", "right"))
        check_ranges(section, self)
        self.swing.validate(f"{section}.swing")
        return self

"""Configuration of the gait planner and of the scripted step, with ranges."""

from dataclasses import dataclass, field
from typing import ClassVar

from atlas_drake.kinematics.posture import SwingPlan
from atlas_drake.validation import Range, check_choice, check_ranges, positive

ACTION_MAPS = ("com_jacobian", "thesis")


@dataclass
class GaitConfig:
    """The walk: ``planning.planner.GaitPlanner``, its action maps and the target smoother."""

    steps: int = 6  # steps to walk [-]
    action_map: str = "com_jacobian"  # "com_jacobian" or "thesis"
    step_length: float = 0.12  # landing sole centre ahead of the stance sole centre [m]
    action_unit: float = 0.02  # CoM displacement of one action: one unit of the grid world [m]
    com_increment: float = 0.001  # part of an action executed per planner tick [m]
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

    RANGES: ClassVar[dict] = {
        "steps": Range(0, 1000),
        "step_length": positive(0.4, "m"),  # 0.4 m: past the legs' reach in a crouch
        "action_unit": positive(0.1, "m"),
        "com_increment": positive(0.01, "m"),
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
        "min_com_step_ratio": Range(0.0, 1.0),
        "max_com_step_ratio": Range(1.0, 100.0),
        "sole_drift_tolerance": positive(0.05, "m"),
        "converge_fraction": positive(1.0),
        "touchdown_search_fraction": Range(0.0, 1.0),
        "thesis_limit_margin": Range(0.0, 0.5, "rad"),
    }

    def validate(self, section: str = "gait") -> "GaitConfig":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check_choice(f"{section}.action_map", self.action_map, ACTION_MAPS)
        check_ranges(section, self)
        self.swing.validate(f"{section}.swing")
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

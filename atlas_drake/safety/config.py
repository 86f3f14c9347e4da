"""Configuration of the support-polygon safety system, with ranges."""

from dataclasses import dataclass
from typing import ClassVar

from atlas_drake.validation import Range, check_ranges, positive


@dataclass
class SafetyConfig:
    """The support-polygon safety system (``safety.system.SupportPolygonSafety``)."""

    # Width of the penalty band inside the polygon's edge [m]. It must exceed the CoM's
    # tracking error: with a 20 kg torso payload the controller's nominal model let the CoM
    # overshoot its command by 1.8 cm toward an edge (payload sweep, seed 17), so 3 cm.
    penalty_band_width: float = 0.03
    goal_tolerance: float = 0.01  # radius of the goal region around the goal point [m]
    fall_pelvis_height: float = 0.6  # fallen when the pelvis origin is below this height [m]
    fall_com_outside_distance: float = 0.05  # fallen when the CoM is this far outside [m]
    # Period of the veto and fall checks [s]. In a walk it must equal the planner's: each
    # check follows the planner's decision at the same instant (robot.cycle.PLANNING),
    # so the verdict on a proposal is in the status the planner reads next tick.
    update_period: float = 0.01
    check_body_contact: bool = True  # fallen when a non-sole robot geometry touches ground

    RANGES: ClassVar[dict] = {
        "penalty_band_width": Range(0.0, 0.1, "m"),  # a sole is 0.13 m wide
        "goal_tolerance": positive(0.1, "m"),
        "fall_pelvis_height": Range(0.0, 2.0, "m"),  # standing, the pelvis is at 0.85 m
        "fall_com_outside_distance": Range(0.0, 100.0, "m"),  # a large value disables it
        "update_period": Range(1e-4, 1.0, "s"),
    }

    def validate(self, section: str = "safety") -> "SafetyConfig":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check_ranges(section, self)
        return self

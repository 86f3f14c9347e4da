"""Configuration of the joint controller (``control.computed_torque``), with ranges."""

import math
from dataclasses import dataclass, field
from typing import ClassVar

from atlas_drake.validation import Range, check, check_choice, check_ranges, positive

#: Names of the joint groups that carry their own gains (see ``robot.joints``).
GAIN_GROUPS = ("legs", "swing_leg", "back", "arms", "neck")
CONTROLLER_MODES = ("computed_torque", "pd_gravity")


@dataclass
class JointGains:
    """PD gains of one joint group, applied to accelerations (computed torque)."""

    kp: float = 100.0  # position gain [1/s^2]
    kd: float = 20.0  # velocity gain [1/s]

    RANGES: ClassVar[dict] = {
        "kp": Range(0.0, 1e4, "1/s^2"),  # 1e4: a 100 rad/s bandwidth, far past 1 kHz stability
        "kd": Range(0.0, 1e3, "1/s"),
    }


def _default_gains() -> dict[str, JointGains]:
    # Legs are soft on purpose: with the stance feet fixed, leg PD is a position
    # controller of the whole body over the feet, and stiff gains demand centre-of-
    # pressure shifts no sole can give (measured: at Kp = 100 a 0.6 deg stance-leg
    # error asks for a 10 cm CoP shift, and the foot rolls).
    # The swing leg carries no weight and may track stiffly.
    return {
        "legs": JointGains(kp=10.0, kd=2.0 * math.sqrt(10.0)),
        "swing_leg": JointGains(kp=100.0, kd=20.0),
        "back": JointGains(kp=100.0, kd=20.0),
        "arms": JointGains(kp=100.0, kd=20.0),
        "neck": JointGains(kp=100.0, kd=20.0),
    }


@dataclass
class ControllerConfig:
    """The joint controller (``control.computed_torque.ComputedTorqueController``)."""

    mode: str = "computed_torque"  # "computed_torque" or "pd_gravity" (the baseline)
    gains: dict[str, JointGains] = field(default_factory=_default_gains)  # per joint group
    friction_pyramid_mu: float = 0.7  # friction coefficient the force distribution assumes [-]
    share_floor: float = 0.02  # regularisation floor of a foot's load share [-]
    min_normal_force: float = 10.0  # least normal force of each stance foot [N]
    force_regularization: float = 1e-7  # weight of the edge forces' norm in the fit [-]
    feasibility_tolerance: float = 1.0  # max residual of the contact-wrench fit [N or N m]
    effort_limit_scale: float = 1.0  # fraction of the URDF effort limits used as clamps [-]

    RANGES: ClassVar[dict] = {
        "friction_pyramid_mu": positive(5.0),
        "share_floor": positive(1.0),
        "min_normal_force": Range(0.0, 500.0, "N"),  # 500 N: over half the robot's weight
        "force_regularization": positive(1.0),
        "feasibility_tolerance": positive(1e6, "N"),
        "effort_limit_scale": positive(1.0),
    }

    def validate(self, section: str = "controller") -> "ControllerConfig":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check_choice(f"{section}.mode", self.mode, CONTROLLER_MODES)
        check(
            set(self.gains) == set(GAIN_GROUPS),
            f"{section}.gains needs exactly the groups {GAIN_GROUPS}, got {sorted(self.gains)}",
        )
        for name, g in self.gains.items():
            check_ranges(f"{section}.gains.{name}", g)
        check_ranges(section, self)
        return self

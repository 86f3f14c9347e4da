"""Configuration of the joint controller (``control.computed_torque``), with ranges."""

import math
from dataclasses import dataclass, field
from typing import ClassVar

from atlas_drake.validation import Range, check, check_choice, check_ranges, positive

#: Names of the joint groups that carry their own gains (see ``robot.joints``).
GAIN_GROUPS = ("legs", "swing_leg", "back", "arms", "neck")
CONTROLLER_MODES = ("whole_body_qp", "computed_torque", "pd_gravity")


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
class WholeBodyQpConfig:
    """The whole-body QP (``control.whole_body_qp.WholeBodyQpController``): task weights and gains.

    Accelerations are PD laws ``kp e + kd e'``; the weights multiply squared errors of
    accelerations (a task with weight w pulls like w |J v' + J' v - a|^2).
    """

    com_weight: float = 10.0  # CoM acceleration task [1/(m/s^2)^2]
    com_kp: float = 40.0  # CoM position gain [1/s^2]
    com_kd: float = 12.65  # CoM velocity gain (2 sqrt(kp): critically damped) [1/s]
    pelvis_weight: float = 1.0  # pelvis angular-acceleration task [1/(rad/s^2)^2]
    pelvis_kp: float = 100.0  # pelvis orientation gain [1/s^2]
    pelvis_kd: float = 20.0  # pelvis angular-velocity gain [1/s]
    torso_weight: float = 0.1  # utorso angular-acceleration task [1/(rad/s^2)^2]
    torso_kp: float = 100.0  # utorso orientation gain [1/s^2]
    torso_kd: float = 20.0  # utorso angular-velocity gain [1/s]
    torso_body: str = "utorso"  # the body of the torso orientation task
    swing_weight: float = 10.0  # swing-sole spatial-acceleration task [1/(m/s^2)^2]
    swing_kp: float = 100.0  # swing-sole position gain [1/s^2]
    swing_kd: float = 20.0  # swing-sole velocity gain [1/s]
    swing_kp_rotation: float = 100.0  # swing-sole orientation gain [1/s^2]
    swing_kd_rotation: float = 20.0  # swing-sole angular-velocity gain [1/s]
    posture_weight: float = 0.1  # joint posture task (weak: the CoM leads) [1/(rad/s^2)^2]
    posture_kp: float = 20.0  # joint position gain [1/s^2]
    posture_kd: float = 8.94  # joint velocity gain (2 sqrt(kp)) [1/s]
    force_weight: float = 1e-6  # edge-force regularisation, divided by (share + floor) [1/N^2]
    acceleration_weight: float = 1e-5  # regularisation of all of v' [1/(rad/s^2)^2]
    share_floor: float = 0.02  # floor added to a foot's load share in the force weight [-]
    # Least normal force of each stance foot: a stance foot the CoM has left (load share
    # 0) is still pressed down, so friction holds it where the model says it stays (the
    # baselines' own floor is ControllerConfig.min_normal_force) [N].
    min_normal_force: float = 10.0
    friction_pyramid_mu: float = 0.7  # friction coefficient of the sole-corner pyramids [-]
    # How far inside each sole's edges the QP keeps its CoP (the pyramids' corners are
    # inset by it): a CoP on the very edge leaves the foot no margin before it rolls [m].
    cop_margin: float = 0.01
    solve_period: float = 0.01  # one QP per cycle (100 Hz), the torques held between [s]
    solver_iteration_limit: int = 1000  # DAQP active-set iterations before a solve fails [-]
    solver_primal_tolerance: float = 1e-6  # DAQP primal feasibility tolerance [N, m/s^2]

    RANGES: ClassVar[dict] = {
        **{f"{t}_weight": Range(0.0, 1e4) for t in ("com", "pelvis", "torso", "swing", "posture")},
        **{
            name: Range(0.0, 1e4, "1/s^2" if "kp" in name else "1/s")
            for name in (
                "com_kp",
                "com_kd",
                "pelvis_kp",
                "pelvis_kd",
                "torso_kp",
                "torso_kd",
                "swing_kp",
                "swing_kd",
                "swing_kp_rotation",
                "swing_kd_rotation",
                "posture_kp",
                "posture_kd",
            )
        },
        "force_weight": positive(1.0),
        "acceleration_weight": positive(1.0),
        "share_floor": positive(1.0),
        "min_normal_force": Range(0.0, 500.0, "N"),  # two feet at it: under the weight (1718 N)
        "friction_pyramid_mu": positive(5.0),
        "cop_margin": Range(0.0, 0.05, "m"),
        "solve_period": Range(1e-4, 0.01, "s"),  # the plant steps at 1 ms
        "solver_iteration_limit": Range(1, 100000),
        "solver_primal_tolerance": Range(0.0, 1.0, low_open=True, high_open=True),
    }

    def validate(self, section: str = "controller.whole_body_qp") -> "WholeBodyQpConfig":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check(bool(self.torso_body), f"{section}.torso_body must be a body name")
        check_ranges(section, self)
        return self


@dataclass
class ControllerConfig:
    """The joint controller: ``control.whole_body_qp.WholeBodyQpController`` (default) or
    ``control.computed_torque.ComputedTorqueController`` (``computed_torque``,
    ``pd_gravity``: the baselines, same ports)."""

    mode: str = "whole_body_qp"  # "whole_body_qp", "computed_torque" or "pd_gravity"
    whole_body_qp: WholeBodyQpConfig = field(default_factory=WholeBodyQpConfig)  # mode QP
    gains: dict[str, JointGains] = field(default_factory=_default_gains)  # per joint group
    friction_pyramid_mu: float = 0.7  # friction coefficient the force distribution assumes [-]
    share_floor: float = 0.02  # regularisation floor of a foot's load share [-]
    # Least normal force of each stance foot in the baselines' force distribution (the
    # whole-body QP's is whole_body_qp.min_normal_force) [N].
    min_normal_force: float = 10.0
    force_regularization: float = 1e-7  # weight of the edge forces' norm in the fit [-]
    feasibility_tolerance: float = 1.0  # max residual of the contact-wrench fit [N or N m]
    effort_limit_scale: float = 1.0  # fraction of the URDF effort limits used as clamps [-]

    RANGES: ClassVar[dict] = {
        "friction_pyramid_mu": positive(5.0),
        "share_floor": positive(1.0),
        "min_normal_force": Range(0.0, 500.0, "N"),  # two feet at it: under the weight (1718 N)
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
        self.whole_body_qp.validate(f"{section}.whole_body_qp")
        check_ranges(section, self)
        return self

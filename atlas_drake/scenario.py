"""Every parameter of a run, as dataclasses loadable from YAML.

The pattern is Drake's ``examples/hardware_sim``: one ``Scenario`` dataclass whose
fields all carry a comment with their units, read with pydrake's ``yaml_load_typed``
so that a YAML file only needs the fields it changes::

    scenario = load_scenario("my_scenario.yaml")           # defaults + overrides
    scenario = load_scenario(data="controller: {mode: pd_gravity}")

Unknown field names and bad values raise :class:`ScenarioError` with a one-line
message. (No ``from __future__ import annotations`` here: ``yaml_load_typed`` needs
the field types as real types.) The caller's scenario is never modified by the code that uses it.
"""

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path

from atlas_drake_models import ATLAS_URL
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig

#: Names of the joint groups that carry their own gains (see ``robot.JOINT_GROUPS``).
GAIN_GROUPS = ("legs", "swing_leg", "back", "arms", "neck")

CONTROLLER_MODES = ("computed_torque", "pd_gravity")
ACTION_MAPS = ("com_jacobian", "thesis")


class ScenarioError(ValueError):
    """A scenario file or value that cannot be used; the message is one line."""


@dataclass
class JointGains:
    """PD gains of one joint group, applied to accelerations (computed torque)."""

    kp: float = 100.0  # position gain [1/s^2]
    kd: float = 20.0  # velocity gain [1/s]


def _default_gains() -> dict[str, JointGains]:
    # Legs are soft on purpose: with the stance feet fixed, leg PD is a position
    # controller of the whole body over the feet, and stiff gains demand centre-of-
    # pressure shifts no sole can give (DESIGN.md, load transfer).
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
    """The joint controller (``control.ComputedTorqueController``)."""

    mode: str = "computed_torque"  # "computed_torque" or "pd_gravity" (the baseline)
    gains: dict[str, JointGains] = field(default_factory=_default_gains)  # per joint group
    friction_pyramid_mu: float = 0.7  # friction coefficient the force distribution assumes [-]
    share_floor: float = 0.02  # regularisation floor of a foot's load share [-]
    min_normal_force: float = 10.0  # least normal force of each stance foot [N]
    force_regularization: float = 1e-7  # weight of the edge forces' norm in the fit [-]
    feasibility_tolerance: float = 1.0  # max residual of the contact-wrench fit [N or N m]
    effort_limit_scale: float = 1.0  # fraction of the URDF effort limits used as clamps [-]


@dataclass
class StandConfig:
    """The nominal standing posture (``robot.nominal_posture``)."""

    knee_bend: float = 0.9  # knee pitch of both legs (a crouch leaves reach to step) [rad]
    arm_shoulder_roll: float = 1.3  # |shx| of both arms, arms down beside the torso [rad]
    arm_elbow_roll: float = 0.4  # |elx| of both elbows [rad]


@dataclass
class LoadTransferConfig:
    """The scripted single step of ``stepping.ScriptedStep`` (the controller's exam)."""

    stance_foot: str = "right"  # foot that carries the robot while the other steps
    shift_duration: float = 2.0  # CoM shift between the feet and onto a sole [s]
    settle_duration: float = 0.5  # hold after each shift before the next phase [s]
    lift_height: float = 0.05  # swing-foot clearance above the ground [m]
    step_forward: float = 0.10  # forward displacement of the swing foot [m]
    swing_duration: float = 2.0  # lift, forward and lower together [s]
    landing_depth: float = 0.001  # the landing target lies this far below the floor [m]
    touchdown_force: float = 5.0  # normal force that confirms touch-down [N]
    probe_depth: float = 0.01  # after the path, the sole target descends this much more [m]
    touchdown_timeout: float = 1.5  # duration of that probe; no touch-down by then fails [s]


@dataclass
class SafetyConfig:
    """The support-polygon safety system (``safety.SupportPolygonSafety``)."""

    penalty_band_width: float = 0.02  # width of the penalty band inside the polygon's edge [m]
    goal_tolerance: float = 0.01  # radius of the goal region around the goal point [m]
    fall_pelvis_height: float = 0.6  # fallen when the pelvis origin is below this height [m]
    fall_com_outside_distance: float = 0.05  # fallen when the CoM is this far outside [m]
    update_period: float = 0.01  # period of the veto and fall checks (100 Hz) [s]
    check_body_contact: bool = True  # fallen when a non-sole robot geometry touches ground

    def validate(self) -> "SafetyConfig":
        """Raise ScenarioError on a value that cannot be used; return self."""
        _check(self.penalty_band_width >= 0, "safety.penalty_band_width must be >= 0")
        _check(self.goal_tolerance > 0, "safety.goal_tolerance must be > 0")
        _check(self.fall_com_outside_distance >= 0, "safety.fall_com_outside_distance must be >= 0")
        _check(self.update_period > 0, "safety.update_period must be > 0")
        return self


@dataclass
class GaitConfig:
    """The walk: ``gait.GaitPlanner``, its action maps and the target smoother."""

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
    lift_height: float = 0.05  # swing-foot clearance [m]
    swing_duration: float = 2.0  # lift, forward and lower [s]
    landing_depth: float = 0.001  # the swing path ends this far below the floor [m]
    probe_depth: float = 0.01  # then the sole target descends this much more [m]
    probe_duration: float = 1.5  # duration of that probe; no touch-down by then stops [s]
    touchdown_force: float = 5.0  # swing-foot normal force that confirms touch-down [N]
    pretrain: bool = True  # pre-train the three agents with the curriculum at the start
    min_knee_bend: float = 0.2  # an action that would straighten a knee more is refused [rad]


@dataclass
class Scenario:
    """Everything a simulation of Atlas needs."""

    random_seed: int = 0  # seed of every random choice in a run [-]
    model_url: str = ATLAS_URL  # URDF of Atlas; any model with the same joint names
    plant_config: MultibodyPlantConfig = field(
        default_factory=lambda: MultibodyPlantConfig(
            time_step=1e-3,  # plant discrete step [s]
            discrete_contact_approximation="sap",
            contact_model="point",
            penetration_allowance=1e-3,  # [m]
        )
    )
    ground_static_friction: float = 1.0  # Coulomb static friction, sole on ground [-]
    ground_dynamic_friction: float = 1.0  # Coulomb dynamic friction [-]
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    stand: StandConfig = field(default_factory=StandConfig)
    load_transfer: LoadTransferConfig = field(default_factory=LoadTransferConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    gait: GaitConfig = field(default_factory=GaitConfig)
    stand_duration: float = 10.0  # length of a standing simulation [s]
    publish_period: float = 0.01  # logging period of the traces [s]
    meshcat_publish_period: float = 1.0 / 32.0  # Meshcat recording period [s]

    def validate(self) -> "Scenario":
        """Raise ScenarioError on a value that cannot be used; return self."""
        _check(self.plant_config.time_step > 0, "plant_config.time_step must be > 0")
        _check(
            self.ground_static_friction >= self.ground_dynamic_friction > 0,
            "ground frictions must satisfy static >= dynamic > 0",
        )
        c = self.controller
        _check(c.mode in CONTROLLER_MODES, f"controller.mode must be one of {CONTROLLER_MODES}")
        _check(
            set(c.gains) == set(GAIN_GROUPS),
            f"controller.gains needs exactly the groups {GAIN_GROUPS}, got {sorted(c.gains)}",
        )
        for name, g in c.gains.items():
            _check(g.kp >= 0 and g.kd >= 0, f"controller.gains.{name} must be >= 0")
        _check(c.friction_pyramid_mu > 0, "controller.friction_pyramid_mu must be > 0")
        _check(c.share_floor > 0, "controller.share_floor must be > 0")
        _check(c.min_normal_force >= 0, "controller.min_normal_force must be >= 0")
        _check(c.force_regularization > 0, "controller.force_regularization must be > 0")
        _check(0 < c.effort_limit_scale <= 1, "controller.effort_limit_scale must be in (0, 1]")
        _check(0 <= self.stand.knee_bend < 2.3, "stand.knee_bend must be in [0, 2.3) rad")
        lt = self.load_transfer
        _check(lt.stance_foot in ("left", "right"), "load_transfer.stance_foot: left or right")
        for name in ("shift_duration", "swing_duration", "touchdown_force"):
            _check(getattr(lt, name) > 0, f"load_transfer.{name} must be > 0")
        self.safety.validate()
        g = self.gait
        _check(g.steps >= 0, "gait.steps must be >= 0")
        _check(g.action_map in ACTION_MAPS, f"gait.action_map must be one of {ACTION_MAPS}")
        for name in (
            "step_length",
            "com_increment",
            "planner_period",
            "swing_duration",
            "action_unit",
            "single_action_unit",
            "single_com_increment",
            "smoother_natural_frequency",
            "touchdown_force",
            "probe_duration",
        ):
            _check(getattr(g, name) > 0, f"gait.{name} must be > 0")
        _check(self.stand_duration > 0, "stand_duration must be > 0")
        _check(self.publish_period > 0, "publish_period must be > 0")
        return self


def _check(ok: bool, message: str) -> None:
    if not ok:
        raise ScenarioError(message)


def load_scenario(
    filename: str | Path | None = None, *, data: str | None = None, defaults: Scenario | None = None
) -> Scenario:
    """Reads a Scenario from a YAML file or string; omitted fields keep their defaults.

    Raises ScenarioError (one line) for a missing file, a YAML syntax error, an
    unknown field or a bad value.
    """
    base = copy.deepcopy(defaults) if defaults is not None else Scenario()
    try:
        if filename is not None:
            path = Path(filename)
            if not path.is_file():
                raise ScenarioError(f"scenario file not found: {path}")
            result = yaml_load_typed(schema=Scenario, filename=str(path), defaults=base)
        elif data is not None:
            result = yaml_load_typed(schema=Scenario, data=data, defaults=base)
        else:
            result = base
    except ScenarioError:
        raise
    except Exception as e:  # pydrake raises RuntimeError / yaml errors with long texts
        first = " ".join(str(e).split())
        raise ScenarioError(f"bad scenario: {first}") from None
    return result.validate()


def dump_scenario(scenario: Scenario) -> str:
    """The scenario as YAML text (every field)."""
    return yaml_dump_typed(scenario)

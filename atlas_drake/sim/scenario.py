"""Every parameter of a run, as dataclasses loadable from YAML.

The pattern is Drake's ``examples/hardware_sim``: one ``Scenario`` dataclass whose
fields all carry a comment with their units, read with pydrake's ``yaml_load_typed``
so that a YAML file only needs the fields it changes::

    scenario = load_scenario("my_scenario.yaml")           # defaults + overrides
    scenario = load_scenario(data="controller: {mode: pd_gravity}")

Unknown field names and bad values raise :class:`ScenarioError` with a one-line
message; every numeric field is checked to be finite and inside its range (the
``RANGES`` of each config class, ``atlas_drake.validation``). (No ``from __future__
import annotations`` here: ``yaml_load_typed`` needs the field types as real types.)
The caller's scenario is never modified by the code that uses it.
"""

import copy
import difflib
from dataclasses import dataclass, field, fields, is_dataclass
from pathlib import Path
from types import UnionType
from typing import ClassVar, Union, get_args, get_origin, get_type_hints

import yaml
from atlas_drake_models import ATLAS_PACKAGE_DIR, ATLAS_URL
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig
from pydrake.visualization import VisualizationConfig

from atlas_drake.control.config import ControllerConfig
from atlas_drake.planning.config import GaitConfig, LoadTransferConfig
from atlas_drake.robot.joints import LINK_GROUPS
from atlas_drake.safety.config import SafetyConfig
from atlas_drake.sensing.config import Fault, SensorsConfig
from atlas_drake.sim.disturbances import Disturbance
from atlas_drake.validation import Range, ScenarioError, check, check_ranges, check_value, positive

__all__ = ["Scenario", "ScenarioError", "StandConfig", "load_scenario", "dump_scenario"]


@dataclass
class StandConfig:
    """The nominal standing posture (``robot.model.nominal_posture``)."""

    knee_bend: float = 0.9  # knee pitch of both legs (a crouch leaves reach to step) [rad]
    arm_shoulder_roll: float = 1.3  # |shx| of both arms, arms down beside the torso [rad]
    arm_elbow_roll: float = 0.4  # |elx| of both elbows [rad]

    RANGES: ClassVar[dict] = {
        "knee_bend": Range(0.0, 2.3, "rad", high_open=True),  # 2.3: past the knee's stop
        "arm_shoulder_roll": Range(-1.6, 1.6, "rad"),
        "arm_elbow_roll": Range(-2.4, 2.4, "rad"),
    }

    def validate(self, section: str = "stand") -> "StandConfig":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check_ranges(section, self)
        return self


def _unit_scales() -> dict[str, float]:
    return {group: 1.0 for group in LINK_GROUPS}


@dataclass
class ModelErrorConfig:
    """How the simulated robot differs from the model its controller, planner, safety
    system and estimator use (they keep the nominal model, a MultibodyPlant of their own).
    The ground's friction is ``Scenario.ground_static_friction`` / ``_dynamic_friction``
    (the controller assumes ``controller.friction_pyramid_mu`` whatever it is)."""

    payload_mass: float = 0.0  # a payload welded to the upper torso [kg] (0: none)
    payload_offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.3])  # in utorso [m]
    # Mass (and inertia) factor per link group: torso, head, arms, legs [-].
    mass_scale: dict[str, float] = field(default_factory=_unit_scales)

    RANGES: ClassVar[dict] = {"payload_mass": Range(0.0, 200.0, "kg")}

    @property
    def nominal(self) -> bool:
        """True when the simulated robot is the model."""
        return self.payload_mass == 0.0 and all(k == 1.0 for k in self.mass_scale.values())

    def validate(self, section: str = "model_error") -> "ModelErrorConfig":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check_ranges(section, self)
        check(len(self.payload_offset) == 3, f"{section}.payload_offset needs 3 numbers [m]")
        for i, v in enumerate(self.payload_offset):
            check_value(f"{section}.payload_offset[{i}]", v, Range(-1.0, 1.0, "m"))
        unknown = set(self.mass_scale) - set(LINK_GROUPS)
        check(
            not unknown,
            f"{section}.mass_scale: unknown groups {sorted(unknown)}, known {sorted(LINK_GROUPS)}",
        )
        for group, k in self.mass_scale.items():
            check_value(f"{section}.mass_scale.{group}", k, Range(0.2, 5.0))
        return self


@dataclass
class Scenario:
    """Everything a simulation of Atlas needs."""

    random_seed: int = 0  # seed of every random choice in a run [-]
    model_url: str = ATLAS_URL  # URDF of Atlas (package:// URL or file path); same joint names
    plant_config: MultibodyPlantConfig = field(
        default_factory=lambda: MultibodyPlantConfig(
            time_step=1e-3,  # plant discrete step [s]
            discrete_contact_approximation="sap",
            contact_model="point",
            penetration_allowance=1e-3,  # [m]
        )
    )
    # How the Simulator runs (Drake's ``ApplySimulatorConfig``): the plant is discrete,
    # so the integrator only matters for continuous states (there are none); publish at
    # every step is off (the loggers and the recording publish at their own periods).
    simulator_config: SimulatorConfig = field(default_factory=SimulatorConfig)
    ground_static_friction: float = 1.0  # Coulomb static friction, sole on ground [-]
    ground_dynamic_friction: float = 1.0  # Coulomb dynamic friction [-]
    sensors: SensorsConfig = field(default_factory=SensorsConfig)  # instruments, estimator
    model_error: ModelErrorConfig = field(default_factory=ModelErrorConfig)  # the world only
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    stand: StandConfig = field(default_factory=StandConfig)
    load_transfer: LoadTransferConfig = field(default_factory=LoadTransferConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    gait: GaitConfig = field(default_factory=GaitConfig)
    disturbances: list[Disturbance] = field(default_factory=list)  # pushes (sim.disturbances)
    faults: list[Fault] = field(default_factory=list)  # instrument faults (sensing.config.Fault)
    stand_duration: float = 10.0  # length of a standing simulation [s]
    publish_period: float = 0.01  # logging period of the traces [s]
    # Meshcat (Drake's ``ApplyVisualizationConfig``): the illustration geometry recorded
    # at 32 Hz; collision shapes and contact forces off (a clean replay).
    visualization: VisualizationConfig = field(
        default_factory=lambda: VisualizationConfig(
            publish_period=1.0 / 32.0,  # Meshcat recording period [s]
            publish_proximity=False,
            publish_contacts=False,
            enable_alpha_sliders=False,
        )
    )

    RANGES: ClassVar[dict] = {
        "random_seed": Range(0, 2**32 - 1),  # numpy's SeedSequence takes non-negative seeds
        "ground_static_friction": positive(10.0),
        "ground_dynamic_friction": positive(10.0),
        "stand_duration": positive(3600.0, "s"),
        "publish_period": Range(1e-3, 10.0, "s"),
    }

    def validate(self) -> "Scenario":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check_ranges("", self)
        # 0.1 ms to 2 ms: the controller is tuned for 1 kHz, and at 2 ms it falls.
        check_value("plant_config.time_step", self.plant_config.time_step, Range(1e-4, 2e-3, "s"))
        check_value(
            "plant_config.penetration_allowance",
            self.plant_config.penetration_allowance,
            positive(0.1, "m"),
        )
        check(
            self.ground_static_friction >= self.ground_dynamic_friction,
            "ground frictions must satisfy static >= dynamic > 0",
        )
        check_value(
            "visualization.publish_period",
            self.visualization.publish_period,
            Range(1e-3, 10.0, "s"),
        )
        check_model_url(self.model_url)
        self.sensors.validate()
        self.model_error.validate()
        self.controller.validate()
        self.stand.validate()
        self.load_transfer.validate()
        self.safety.validate()
        self.gait.validate()
        for i, disturbance in enumerate(self.disturbances):
            disturbance.validate(f"disturbances[{i}]")
        for i, fault in enumerate(self.faults):
            fault.validate(f"faults[{i}]")
        step = self.plant_config.time_step
        check(
            _is_multiple(self.safety.update_period, step),
            f"safety.update_period ({self.safety.update_period:g} s) must be a whole multiple "
            f"of plant_config.time_step ({step:g} s): its checks, like every role's, fall "
            "between plant steps (robot.cycle)",
        )
        check(
            self.safety.update_period == self.gait.planner_period,  # exactly: one instant
            f"safety.update_period ({self.safety.update_period:g} s) must equal "
            f"gait.planner_period ({self.gait.planner_period:g} s): it checks each proposal "
            "at the instant the planner makes it",
        )
        noisy, qp = self.sensors.mode != "perfect", self.controller.mode == "whole_body_qp"
        period, solve = self.sensors.period, self.controller.whole_body_qp.solve_period
        check(
            not noisy or _is_multiple(period, step),
            f"sensors.period ({period:g} s) must be a whole multiple of "
            f"plant_config.time_step ({step:g} s)",
        )
        latency = self.sensors.latency
        check(
            latency == 0.0 or _is_multiple(latency, step),
            f"sensors.latency ({latency:g} s) must be a whole multiple of "
            f"plant_config.time_step ({step:g} s)",
        )
        check(
            not (self.faults or latency) or noisy,
            "faults and sensors.latency need the instruments (sensors.mode: noisy)",
        )
        check(
            not qp or _is_multiple(solve, step),
            f"controller.whole_body_qp.solve_period ({solve:g} s) must be a whole multiple "
            f"of plant_config.time_step ({step:g} s)",
        )
        check(
            not (noisy and qp) or _is_multiple(solve, period),
            f"controller.whole_body_qp.solve_period ({solve:g} s) must be a whole multiple "
            f"of sensors.period ({period:g} s): each solve reads a fresh estimate",
        )
        check(
            not qp or _is_multiple(self.gait.planner_period, solve),
            f"gait.planner_period ({self.gait.planner_period:g} s) must be a whole multiple "
            f"of controller.whole_body_qp.solve_period ({solve:g} s): each decision reaches "
            "the solve of its own cycle",
        )
        margin, band = self.controller.whole_body_qp.cop_margin, self.safety.penalty_band_width
        check(
            not qp or margin <= band,
            f"controller.whole_body_qp.cop_margin ({margin:g} m) must not exceed "
            f"safety.penalty_band_width ({band:g} m): the safety system would approve CoM "
            "positions the QP cannot hold",
        )
        return self


def _is_multiple(period: float, step: float) -> bool:
    """True when ``period`` is a whole number (>= 1) of ``step``s."""
    n = round(period / step)
    return n >= 1 and abs(period - n * step) <= 1e-9 * max(1.0, period)


def check_model_url(url: str) -> None:
    """ScenarioError unless the model URL names a file that exists (before any build).

    ``package://atlas_drake_models/...`` is the project's model; ``file://`` URLs and
    plain paths must exist. Other packages (``package://drake_models/...``) are left to
    the parser, which reports its own error.
    """
    prefix = "package://atlas_drake_models/"
    if url.startswith(prefix):
        path = Path(ATLAS_PACKAGE_DIR) / url[len(prefix) :]
    elif url.startswith("package://"):
        return
    else:
        path = Path(url[len("file://") :] if url.startswith("file://") else url)
    check(path.is_file(), f"model_url: no such file: {url}")


def load_scenario(
    filename: str | Path | None = None,
    *,
    data: str | None = None,
    defaults: Scenario | None = None,
    assignments: list[str] | None = None,
) -> Scenario:
    """Reads a Scenario: the defaults, then a YAML file, then a YAML string, then
    ``assignments`` (``"gait.step_length=0.15"``; each overriding only the fields it
    names), validated.

    Raises ScenarioError (one line) for a missing file, a YAML syntax error, an
    unknown field (naming its section and the nearest valid field) or a bad value.
    """
    result = copy.deepcopy(defaults) if defaults is not None else Scenario()
    texts = []
    if filename is not None:
        path = Path(filename)
        if not path.is_file():
            raise ScenarioError(f"scenario file not found: {path}")
        texts.append(path.read_text())
    if data is not None:
        texts.append(data)
    texts.extend(assignment_yaml(a) for a in assignments or ())
    for text in texts:
        try:
            tree = yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise ScenarioError(f"bad scenario: {' '.join(str(e).split())}") from None
        if isinstance(tree, dict):
            check_field_names(tree)
        try:
            result = yaml_load_typed(schema=Scenario, data=text, defaults=result)
        except Exception as e:  # pydrake raises RuntimeError / yaml errors with long texts
            first = " ".join(str(e).split())
            raise ScenarioError(f"bad scenario: {first}") from None
    return result.validate()


def assignment_yaml(assignment: str) -> str:
    """``"gait.step_length=0.15"`` as YAML text (``{gait: {step_length: 0.15}}``); the
    value is YAML too (a number, a word, ``[1, 2]``), typed later by the schema."""
    name, sep, value = assignment.partition("=")
    check(bool(sep) and bool(name.strip()), f"--set needs NAME=VALUE, got {assignment!r}")
    try:
        parsed = yaml.safe_load(value) if value.strip() else ""
    except yaml.YAMLError:
        raise ScenarioError(f"--set {name}: cannot read the value {value!r}") from None
    tree = parsed
    for part in reversed(name.strip().split(".")):
        tree = {part: tree}
    return yaml.safe_dump(tree, default_flow_style=True)


def _field_types(schema) -> dict:
    """field name -> type of a config class (our dataclasses or pydrake's)."""
    if is_dataclass(schema):
        hints = get_type_hints(schema)
        return {f.name: hints.get(f.name) for f in fields(schema)}
    return {f.name: f.type for f in getattr(schema, "__fields__", ())}


def _all_paths(schema, prefix: str = "") -> list:
    out = []
    for name, kind in _field_types(schema).items():
        path = f"{prefix}{name}"
        out.append(path)
        if isinstance(kind, type) and (is_dataclass(kind) or hasattr(kind, "__fields__")):
            out.extend(_all_paths(kind, path + "."))
    return out


def check_field_names(tree: dict, schema=Scenario, section: str = "") -> None:
    """ScenarioError for the first unknown field of a YAML tree, with a suggestion:
    the nearest field of its section, or a field of that name elsewhere."""
    known = _field_types(schema)
    for key, value in tree.items():
        where = f"{section}.{key}" if section else str(key)
        if key not in known:
            close = difflib.get_close_matches(str(key), list(known), n=1, cutoff=0.75)
            if close:
                hint = f"{section}.{close[0]}" if section else close[0]
            else:
                paths = _all_paths(Scenario)
                leaves = {p.rsplit(".", 1)[-1]: p for p in reversed(paths)}
                near = difflib.get_close_matches(str(key), list(leaves), n=1, cutoff=0.75)
                hint = leaves[near[0]] if near else None
            section_name = f"section {section!r}" if section else "the scenario's top level"
            message = f"unknown field {where!r} in {section_name}"
            raise ScenarioError(message + (f": did you mean {hint}?" if hint else ""))
        kind = _optional_inner(known[key])
        if isinstance(value, dict) and isinstance(kind, type):
            if is_dataclass(kind) or hasattr(kind, "__fields__"):
                check_field_names(value, kind, where)
        elif isinstance(value, list) and get_origin(kind) is list:
            item = get_args(kind)[0]
            for i, entry in enumerate(value):
                if isinstance(entry, dict) and is_dataclass(item):
                    check_field_names(entry, item, f"{where}[{i}]")
        elif isinstance(value, dict) and get_origin(kind) is dict:
            item = get_args(kind)[1]
            for name, entry in value.items():
                if isinstance(entry, dict) and is_dataclass(item):
                    check_field_names(entry, item, f"{where}.{name}")


def _optional_inner(kind):
    """``X | None`` -> X (an optional section, like ``gait.goal``); other types as they are."""
    args = [a for a in get_args(kind) if a is not type(None)]
    if get_origin(kind) in (Union, UnionType) and len(args) == 1:
        return args[0]
    return kind


def dump_scenario(scenario: Scenario) -> str:
    """The scenario as YAML text (every field)."""
    return yaml_dump_typed(scenario)

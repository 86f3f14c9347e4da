"""The one diagram factory: Atlas, its controller, a target source and the loggers.

``build_station(scenario, targets=...)`` is used by the command-line tools, the
notebooks, the tests and the benchmarks alike. Every system is named; the
returned :class:`Station` keeps handles to the systems and loggers callers read.

The target source is any System with output ports ``desired_state`` (60: q_d, v_d
in actuator order) and ``support_mode`` (1), and optionally
``desired_acceleration`` (30). Input ports of the source named ``estimated_state``
(plant state) or ``contact_results`` (the plant's ContactResults) are connected
automatically. With ``targets=None`` the robot holds its nominal posture in double
support. Every other (vector) output port of the source is logged under its name.

``sim.walk_diagram.walk_targets(...)`` is the source of the walk (planner, safety
system and smoother).
"""

import difflib
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.geometry import Meshcat, SceneGraph
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, System
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, VectorLogSink
from pydrake.visualization import ApplyVisualizationConfig

from atlas_drake.control.computed_torque import ComputedTorqueController
from atlas_drake.control.config import ControllerConfig
from atlas_drake.control.whole_body_qp import WholeBodyQpController
from atlas_drake.robot.contact import SupportMode
from atlas_drake.robot.model import AtlasModel, add_atlas, add_payload, nominal_posture
from atlas_drake.sensing.estimator import StateEstimator
from atlas_drake.sensing.monitor import FaultMonitor
from atlas_drake.sensing.sensors import TrueFootForces, add_sensors
from atlas_drake.sim.disturbances import DisturbanceSource, check_bodies
from atlas_drake.sim.scenario import Scenario, ScenarioError

_CONTROLLER_TARGET_PORTS = ("desired_state", "desired_acceleration", "support_mode")


@dataclass
class Parts:
    """What a target factory gets: the robot's model and what belongs to it."""

    plant: MultibodyPlant  # the robot's own (nominal) model: for the systems' kinematics
    scene_graph: SceneGraph
    model: AtlasModel
    q_nominal: np.ndarray  # plant positions of the nominal standing posture
    scenario: Scenario
    world_plant: MultibodyPlant  # the simulated plant (its geometry ids, its contacts)


#: A callable that builds the target source once the plant exists.
TargetFactory = Callable[[Parts], System]


@dataclass
class Station:
    """A built diagram and the handles callers need."""

    diagram: Diagram
    plant: MultibodyPlant  # the simulated plant
    control_plant: MultibodyPlant  # the robot's own model (the same plant when nominal)
    model: AtlasModel
    controller: System  # WholeBodyQpController or ComputedTorqueController (by mode)
    targets: System
    q_nominal: np.ndarray  # plant positions of the nominal standing posture
    loggers: dict = field(default_factory=dict)  # name -> VectorLogSink
    meshcat: Meshcat | None = None
    visualizer: System | None = None  # the illustration MeshcatVisualizer (recording)
    estimator: StateEstimator | None = None  # None with sensors: {mode: perfect}
    scenario: Scenario | None = None

    def log(self, name: str, context) -> tuple[np.ndarray, np.ndarray]:
        """(times (N,), data (N, size)) of a logger in a diagram context."""
        sink: VectorLogSink = self.loggers[name]
        log = sink.FindLog(context)
        return log.sample_times().copy(), log.data().T.copy()


def make_controller(
    plant: MultibodyPlant, model: AtlasModel, config: ControllerConfig, q_nominal: np.ndarray
) -> System:
    """The controller of ``config.mode``: ``WholeBodyQpController`` for "whole_body_qp",
    ``ComputedTorqueController`` for "computed_torque" and "pd_gravity". All have the
    same ports (``estimated_state``, ``desired_state``, ``desired_acceleration``,
    ``support_mode`` in; ``actuation``, ``diagnostics`` out) and a ``diagnostic_names``
    attribute naming the diagnostics."""
    if config.mode == "whole_body_qp":
        return WholeBodyQpController(plant, model, config, q_nominal)
    return ComputedTorqueController(plant, model, config, q_nominal)


def _add_world(plant: MultibodyPlant, scenario: Scenario, with_ground: bool = True) -> AtlasModel:
    """The simulated world in ``plant`` (before Finalize): Atlas with the scenario's mass
    error on the ground of its friction (``with_ground``), and the payload when there is
    one."""
    error = scenario.model_error
    model = add_atlas(
        plant,
        scenario.model_url,
        scenario.ground_static_friction,
        scenario.ground_dynamic_friction,
        with_ground=with_ground,
        mass_scale=error.mass_scale,
    )
    if error.payload_mass > 0.0:
        add_payload(plant, model, error.payload_mass, error.payload_offset)
    return model


def check_disturbance_bodies(scenario: Scenario) -> None:
    """ScenarioError (one line) when a disturbance pushes a body the simulated plant does
    not have, found before anything is simulated (or pre-trained): the plant of the
    scenario's world is built on its own (no geometry: a few milliseconds) and asked.
    The faults' joints are checked there too (``faults[i].joint``: a joint of the model)."""
    if not scenario.disturbances and not any(f.joint is not None for f in scenario.faults):
        return
    plant = MultibodyPlant(scenario.plant_config.time_step)
    model = _add_world(plant, scenario, with_ground=False)  # the ground is geometry, no body
    plant.Finalize()
    model.finalize(plant)  # its joint names
    message = check_bodies(plant, scenario.disturbances)
    if message is not None:
        raise ScenarioError(message)
    for i, fault in enumerate(scenario.faults):
        if fault.joint is not None and fault.joint not in model.joint_names:
            close = difflib.get_close_matches(fault.joint, model.joint_names, n=1)
            hint = f": did you mean {close[0]}?" if close else ""
            raise ScenarioError(f"faults[{i}].joint: the model has no joint {fault.joint!r}{hint}")


def build_station(
    scenario: Scenario,
    targets: TargetFactory | None = None,
    meshcat: Meshcat | None = None,
) -> Station:
    """Builds plant + controller + target source + loggers (+ Meshcat if given)."""
    scenario.validate()
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    plant.set_name("plant")
    error = scenario.model_error
    model = _add_world(plant, scenario)
    plant.Finalize()
    model.finalize(plant)
    # The robot's own model: the same plant when the world is the model, else a plant of
    # its own with the nominal robot (no payload, no mass error, no ground).
    control_plant = plant
    if not error.nominal:
        control_plant = MultibodyPlant(scenario.plant_config.time_step)
        add_atlas(control_plant, scenario.model_url, with_ground=False)
        control_plant.Finalize()
    q_nominal = nominal_posture(control_plant, model, scenario.stand)

    message = check_bodies(plant, scenario.disturbances)
    if message is not None:
        raise ScenarioError(message)
    controller = builder.AddNamedSystem(
        "controller", make_controller(control_plant, model, scenario.controller, q_nominal)
    )
    if targets is None:
        source = builder.AddNamedSystem("targets", _hold_posture(model, q_nominal))
    else:
        source = targets(Parts(control_plant, scene_graph, model, q_nominal, scenario, plant))
        if source.get_name() == "":
            source.set_name("targets")
        builder.AddSystem(source)

    state = plant.get_state_output_port(model.instance)
    estimated, foot_forces, estimator = _add_sensing(
        builder, plant, control_plant, model, q_nominal, scenario
    )
    builder.Connect(estimated, controller.GetInputPort("estimated_state"))
    builder.Connect(source.GetOutputPort("desired_state"), controller.GetInputPort("desired_state"))
    builder.Connect(source.GetOutputPort("support_mode"), controller.GetInputPort("support_mode"))
    if source.HasOutputPort("desired_acceleration"):
        builder.Connect(
            source.GetOutputPort("desired_acceleration"),
            controller.GetInputPort("desired_acceleration"),
        )
    if source.HasInputPort("estimated_state"):
        builder.Connect(estimated, source.GetInputPort("estimated_state"))
    if source.HasInputPort("foot_normal_forces"):
        builder.Connect(foot_forces, source.GetInputPort("foot_normal_forces"))
    if estimator is not None and source.HasInputPort("sensor_fault"):
        monitor = builder.AddNamedSystem(
            "fault_monitor",
            FaultMonitor(
                len(model.joint_names),
                control_plant.CalcTotalMass(control_plant.CreateDefaultContext()) * 9.81,
                scenario.sensors.period,
                scenario.plant_config.time_step,
                tracked=_legs_and_back(model),
            ),
        )
        instruments = builder.GetSubsystemByName("instruments")
        for name in ("joint_positions", "joint_velocities", "foot_normal_forces"):
            builder.Connect(instruments.GetOutputPort(name), monitor.GetInputPort(name))
        builder.Connect(
            monitor.GetOutputPort("encoder_faults"), estimator.GetInputPort("encoder_faults")
        )
        for name in ("desired_state", "support_mode"):
            builder.Connect(source.GetOutputPort(name), monitor.GetInputPort(name))
        builder.Connect(monitor.GetOutputPort("sensor_fault"), source.GetInputPort("sensor_fault"))
    if source.HasInputPort("contact_results"):
        builder.Connect(
            plant.get_contact_results_output_port(), source.GetInputPort("contact_results")
        )
    builder.Connect(
        controller.GetOutputPort("actuation"), plant.get_actuation_input_port(model.instance)
    )

    disturbances = None
    if scenario.disturbances:
        disturbances = builder.AddNamedSystem(
            "disturbances", DisturbanceSource(plant, scenario.disturbances)
        )
        builder.Connect(
            disturbances.GetOutputPort("applied_spatial_force"),
            plant.get_applied_spatial_force_input_port(),
        )

    period = scenario.publish_period
    loggers = {
        "state": LogVectorOutput(state, builder, period),
        "actuation": LogVectorOutput(controller.GetOutputPort("actuation"), builder, period),
        "targets": LogVectorOutput(source.GetOutputPort("desired_state"), builder, period),
        "support_mode": LogVectorOutput(source.GetOutputPort("support_mode"), builder, period),
        "diagnostics": LogVectorOutput(controller.GetOutputPort("diagnostics"), builder, period),
    }
    if estimator is not None:
        loggers["estimated_state"] = LogVectorOutput(estimated, builder, period)
    if disturbances is not None:
        loggers["disturbance_wrench"] = LogVectorOutput(
            disturbances.GetOutputPort("disturbance_wrench"), builder, period
        )
    for i in range(source.num_output_ports()):
        port = source.get_output_port(i)
        extra = port.get_name()
        if extra not in loggers and extra not in _CONTROLLER_TARGET_PORTS:
            loggers[extra] = LogVectorOutput(port, builder, period)
    for name, sink in loggers.items():
        sink.set_name(f"log_{name}")

    visualizer = None
    if meshcat is not None:
        ApplyVisualizationConfig(scenario.visualization, builder, meshcat=meshcat)
        visualizer = builder.GetSubsystemByName("meshcat_visualizer(illustration)")

    diagram = builder.Build()
    diagram.set_name("atlas_station")
    return Station(
        diagram=diagram,
        plant=plant,
        control_plant=control_plant,
        model=model,
        controller=controller,
        targets=source,
        q_nominal=q_nominal,
        loggers=loggers,
        meshcat=meshcat,
        visualizer=visualizer,
        scenario=scenario,
        estimator=estimator,
    )


def _add_sensing(builder, plant, control_plant, model, q_nominal, scenario: Scenario):
    """(the estimated-state port, the foot-normal-forces port, the estimator or None).

    ``sensors: {mode: perfect}``: the plant's state and the exact contact forces.
    Otherwise the instruments (``sensing.sensors``) and the ``StateEstimator``.
    """
    config = scenario.sensors
    if config.mode == "perfect":
        forces = builder.AddNamedSystem("foot_forces", TrueFootForces(plant, model))
        builder.Connect(
            plant.get_contact_results_output_port(), forces.GetInputPort("contact_results")
        )
        return (
            plant.get_state_output_port(model.instance),
            forces.GetOutputPort("foot_normal_forces"),
            None,
        )
    dt = scenario.plant_config.time_step
    instruments = add_sensors(builder, plant, model, config, dt, control_plant, scenario.faults)
    x0 = np.concatenate([q_nominal, np.zeros(plant.num_velocities())])
    estimator = builder.AddNamedSystem(
        "estimator",
        StateEstimator(control_plant, model, config, x0, dt),
    )
    for i in range(estimator.num_input_ports()):
        name = estimator.get_input_port(i).get_name()
        if instruments.HasOutputPort(name):  # encoder_faults: the FaultMonitor's
            builder.Connect(instruments.GetOutputPort(name), estimator.get_input_port(i))
    return (
        estimator.GetOutputPort("estimated_state"),
        instruments.GetOutputPort("foot_normal_forces"),
        estimator,
    )


def _hold_posture(model: AtlasModel, q_nominal: np.ndarray) -> System:
    """A source of the nominal joint targets (zero velocity) in double support."""
    builder = DiagramBuilder()
    q_d = q_nominal[model.q_index]
    desired = builder.AddNamedSystem(
        "desired_state", ConstantVectorSource(np.concatenate([q_d, np.zeros_like(q_d)]))
    )
    mode = builder.AddNamedSystem("support_mode", ConstantVectorSource([float(SupportMode.DOUBLE)]))
    builder.ExportOutput(desired.get_output_port(), "desired_state")
    builder.ExportOutput(mode.get_output_port(), "support_mode")
    return builder.Build()


def make_simulator(station: Station, q0: np.ndarray | None = None) -> Simulator:
    """A Simulator with the plant at q0 (default: nominal posture) and at rest.

    With noisy sensors, the generators of the instruments' noise are seeded from the
    scenario's ``random_seed`` (their state lives in the context), and the estimator
    starts from the robot's known start pose.
    """
    simulator = Simulator(station.diagram)
    if station.scenario is not None:
        ApplySimulatorConfig(station.scenario.simulator_config, simulator)
    context = simulator.get_mutable_context()
    if station.estimator is not None:  # before the plant's state: this resets every state
        station.diagram.SetRandomContext(context, RandomGenerator(station.scenario.random_seed))
    plant_context = station.plant.GetMyMutableContextFromRoot(context)
    station.plant.SetPositions(plant_context, station.q_nominal if q0 is None else q0)
    nv = station.plant.num_velocities()
    station.plant.SetVelocities(plant_context, np.zeros(nv))
    if station.estimator is not None:  # the robot knows where it starts
        x0 = np.concatenate([station.plant.GetPositions(plant_context), np.zeros(nv)])
        station.estimator.set_start(station.estimator.GetMyMutableContextFromRoot(context), x0)
    simulator.Initialize()
    return simulator


def _legs_and_back(model) -> np.ndarray:
    """(joints,) bool: the legs' and the back's joints, which the controller holds to
    their commands (the fault monitor's ``tracked``)."""
    tracked = np.zeros(len(model.joint_names), dtype=bool)
    tracked[np.concatenate([model.leg("left"), model.leg("right"), model.groups["back"]])] = True
    return tracked

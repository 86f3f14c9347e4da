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

``walk_targets(...)`` is the source of the walk: GaitPlanner -> SupportPolygonSafety ->
TargetSmoother, wired as in DESIGN.md (the planner proposes, the safety system
approves or vetoes, the smoother makes the approved targets smooth).
"""

import copy
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import (
    Meshcat,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Role,
    SceneGraph,
)
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, System
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, VectorLogSink

from atlas_drake.control import ComputedTorqueController, SupportMode
from atlas_drake.robot import AtlasModel, add_atlas, nominal_posture
from atlas_drake.scenario import Scenario

_CONTROLLER_TARGET_PORTS = ("desired_state", "desired_acceleration", "support_mode")


@dataclass
class Parts:
    """What a target factory gets: the finalized plant and what belongs to it."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    model: AtlasModel
    q_nominal: np.ndarray  # plant positions of the nominal standing posture
    scenario: Scenario


#: A callable that builds the target source once the plant exists.
TargetFactory = Callable[[Parts], System]


@dataclass
class Station:
    """A built diagram and the handles callers need."""

    diagram: Diagram
    plant: MultibodyPlant
    model: AtlasModel
    controller: ComputedTorqueController
    targets: System
    q_nominal: np.ndarray  # plant positions of the nominal standing posture
    loggers: dict = field(default_factory=dict)  # name -> VectorLogSink
    meshcat: Meshcat | None = None
    visualizer: MeshcatVisualizer | None = None
    scenario: Scenario | None = None

    def log(self, name: str, context) -> tuple[np.ndarray, np.ndarray]:
        """(times (N,), data (N, size)) of a logger in a diagram context."""
        sink: VectorLogSink = self.loggers[name]
        log = sink.FindLog(context)
        return log.sample_times().copy(), log.data().T.copy()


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
    model = add_atlas(
        plant,
        scenario.model_url,
        scenario.ground_static_friction,
        scenario.ground_dynamic_friction,
    )
    plant.Finalize()
    model.finalize(plant)
    q_nominal = nominal_posture(plant, model, scenario.stand)

    controller = builder.AddNamedSystem(
        "controller",
        ComputedTorqueController(plant, model, scenario.controller, q_nominal),
    )
    if targets is None:
        source = builder.AddNamedSystem("targets", _hold_posture(model, q_nominal))
    else:
        source = targets(Parts(plant, scene_graph, model, q_nominal, scenario))
        if source.get_name() == "":
            source.set_name("targets")
        builder.AddSystem(source)

    state = plant.get_state_output_port(model.instance)
    builder.Connect(state, controller.GetInputPort("estimated_state"))
    builder.Connect(source.GetOutputPort("desired_state"), controller.GetInputPort("desired_state"))
    builder.Connect(source.GetOutputPort("support_mode"), controller.GetInputPort("support_mode"))
    if source.HasOutputPort("desired_acceleration"):
        builder.Connect(
            source.GetOutputPort("desired_acceleration"),
            controller.GetInputPort("desired_acceleration"),
        )
    if source.HasInputPort("estimated_state"):
        builder.Connect(state, source.GetInputPort("estimated_state"))
    if source.HasInputPort("contact_results"):
        builder.Connect(
            plant.get_contact_results_output_port(), source.GetInputPort("contact_results")
        )
    builder.Connect(
        controller.GetOutputPort("actuation"), plant.get_actuation_input_port(model.instance)
    )

    period = scenario.publish_period
    loggers = {
        "state": LogVectorOutput(state, builder, period),
        "actuation": LogVectorOutput(controller.GetOutputPort("actuation"), builder, period),
        "targets": LogVectorOutput(source.GetOutputPort("desired_state"), builder, period),
        "support_mode": LogVectorOutput(source.GetOutputPort("support_mode"), builder, period),
        "diagnostics": LogVectorOutput(controller.GetOutputPort("diagnostics"), builder, period),
    }
    for i in range(source.num_output_ports()):
        port = source.get_output_port(i)
        extra = port.get_name()
        if extra not in loggers and extra not in _CONTROLLER_TARGET_PORTS:
            loggers[extra] = LogVectorOutput(port, builder, period)
    for name, sink in loggers.items():
        sink.set_name(f"log_{name}")

    visualizer = None
    if meshcat is not None:
        params = MeshcatVisualizerParams(
            publish_period=scenario.meshcat_publish_period, role=Role.kIllustration
        )
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)

    diagram = builder.Build()
    diagram.set_name("atlas_station")
    return Station(
        diagram=diagram,
        plant=plant,
        model=model,
        controller=controller,
        targets=source,
        q_nominal=q_nominal,
        loggers=loggers,
        meshcat=meshcat,
        visualizer=visualizer,
        scenario=scenario,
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
    """A Simulator with the plant at q0 (default: nominal posture) and at rest."""
    simulator = Simulator(station.diagram)
    context = simulator.get_mutable_context()
    plant_context = station.plant.GetMyMutableContextFromRoot(context)
    station.plant.SetPositions(plant_context, station.q_nominal if q0 is None else q0)
    station.plant.SetVelocities(plant_context, np.zeros(station.plant.num_velocities()))
    simulator.Initialize()
    return simulator


def walk_targets(agents: dict, rng: np.random.Generator) -> TargetFactory:
    """The walk's target source: planner, safety system and smoother in one Diagram.

    Inputs ``estimated_state``, ``contact_results``; outputs ``desired_state``,
    ``desired_acceleration`` (smoother), ``support_mode``, ``planner_status``
    (planner), ``safety_status``, ``approved_joint_targets`` (safety system) and
    ``proposed_joint_targets`` (planner). Subsystems are named ``planner``,
    ``safety``, ``smoother``.
    """
    from atlas_drake.gait import GaitPlanner
    from atlas_drake.safety import SupportPolygonSafety, non_sole_geometry_ids
    from atlas_drake.smoother import TargetSmoother

    def build(parts: Parts) -> System:
        sc = parts.scenario
        safety_config = copy.deepcopy(sc.safety)
        # The safety system runs at twice the planner's rate, so its verdict on a
        # proposal is in the status the planner reads at its next tick.
        safety_config.update_period = 0.5 * sc.gait.planner_period
        builder = DiagramBuilder()
        planner = builder.AddNamedSystem(
            "planner",
            GaitPlanner(parts.plant, parts.model, parts.q_nominal, sc.gait, sc.safety, agents, rng),
        )
        safety = builder.AddNamedSystem(
            "safety",
            SupportPolygonSafety(
                parts.plant,
                parts.model,
                safety_config,
                non_sole_geometry_ids(parts.plant, parts.scene_graph, parts.model),
            ),
        )
        smoother = builder.AddNamedSystem(
            "smoother",
            TargetSmoother(
                parts.model,
                sc.gait.smoother_natural_frequency,
                safety_config.update_period,
                parts.plant.num_positions(),
            ),
        )
        builder.Connect(
            planner.GetOutputPort("proposed_joint_targets"),
            safety.GetInputPort("proposed_joint_targets"),
        )
        builder.Connect(planner.GetOutputPort("support_mode"), safety.GetInputPort("support_mode"))
        builder.Connect(
            safety.GetOutputPort("safety_status"), planner.GetInputPort("safety_status")
        )
        builder.Connect(
            safety.GetOutputPort("approved_joint_targets"),
            smoother.GetInputPort("approved_joint_targets"),
        )
        builder.ExportInput(planner.GetInputPort("estimated_state"), "estimated_state")
        builder.ConnectInput("estimated_state", safety.GetInputPort("estimated_state"))
        builder.ConnectInput("estimated_state", smoother.GetInputPort("estimated_state"))
        builder.ExportInput(planner.GetInputPort("contact_results"), "contact_results")
        builder.ConnectInput("contact_results", safety.GetInputPort("contact_results"))
        builder.ExportOutput(smoother.GetOutputPort("desired_state"), "desired_state")
        builder.ExportOutput(smoother.GetOutputPort("desired_acceleration"), "desired_acceleration")
        builder.ExportOutput(planner.GetOutputPort("support_mode"), "support_mode")
        builder.ExportOutput(planner.GetOutputPort("planner_status"), "planner_status")
        builder.ExportOutput(safety.GetOutputPort("safety_status"), "safety_status")
        builder.ExportOutput(
            planner.GetOutputPort("proposed_joint_targets"), "proposed_joint_targets"
        )
        builder.ExportOutput(
            safety.GetOutputPort("approved_joint_targets"), "approved_joint_targets"
        )
        diagram = builder.Build()
        diagram.set_name("walk_targets")
        return diagram

    return build

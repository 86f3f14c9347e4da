"""The walk's target source: GaitPlanner -> SupportPolygonSafety -> TargetSmoother.

The planner proposes joint targets, the safety system approves or vetoes them, the
smoother makes the approved targets smooth for the controller; the safety status
goes back to the planner.
"""

import numpy as np
from pydrake.systems.framework import DiagramBuilder, System

from atlas_drake.control.smoother import TargetSmoother
from atlas_drake.planning.planner import GaitPlanner
from atlas_drake.safety.falls import non_sole_geometry_ids
from atlas_drake.safety.system import SupportPolygonSafety
from atlas_drake.sim.station import Parts, TargetFactory


def walk_targets(agents: dict, rng: np.random.Generator) -> TargetFactory:
    """The walk's target source: planner, safety system and smoother in one Diagram.

    Inputs ``estimated_state``, ``foot_normal_forces``, ``sensor_fault`` (planner),
    ``contact_results``
    (safety: the body-contact fall check); outputs ``desired_state``,
    ``desired_acceleration`` (smoother), ``support_mode``, ``planner_status``
    (planner), ``safety_status``, ``approved_joint_targets`` (safety system) and
    ``proposed_joint_targets`` (planner). Subsystems are named ``planner``,
    ``safety``, ``smoother``.
    """

    def build(parts: Parts) -> System:
        sc = parts.scenario
        # The safety system checks each proposal at the instant the planner makes it (its
        # period is the planner's: Scenario.validate), so the verdict is in the status
        # the planner reads next tick. The smoother takes the approval in the same
        # cycle's CONTROL phase (robot.cycle): at the whole-body QP's instants (period
        # and offset alike, so they are the same instants in floating point), or once a
        # planner tick for the baselines, whose torques follow it at every plant step.
        safety_config = sc.safety
        if sc.controller.mode == "whole_body_qp":
            smoother_period = sc.controller.whole_body_qp.solve_period
        else:
            smoother_period = sc.gait.planner_period
        builder = DiagramBuilder()
        planner = builder.AddNamedSystem(
            "planner",
            GaitPlanner(
                parts.plant,
                parts.model,
                parts.q_nominal,
                sc.gait,
                sc.safety,
                agents,
                rng,
                force_noise=sc.sensors.normal_force_noise(),
            ),
        )
        safety = builder.AddNamedSystem(
            "safety",
            SupportPolygonSafety(
                parts.plant,
                parts.model,
                safety_config,
                non_sole_geometry_ids(parts.world_plant, parts.scene_graph, parts.model),
            ),
        )
        smoother = builder.AddNamedSystem(
            "smoother",
            TargetSmoother(
                parts.model,
                sc.gait.smoother_natural_frequency,
                smoother_period,
                parts.plant.num_positions(),
                parts.plant.time_step(),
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
        builder.ExportInput(planner.GetInputPort("foot_normal_forces"), "foot_normal_forces")
        builder.ExportInput(planner.GetInputPort("sensor_fault"), "sensor_fault")
        builder.ExportInput(safety.GetInputPort("contact_results"), "contact_results")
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

"""Shared fixtures: one plant with Atlas (no simulation) for the unit tests."""

import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from atlas_drake.robot import model as robot
from atlas_drake.sim.scenario import Scenario


def add_atlas_plant(builder: DiagramBuilder, scenario: Scenario):
    """(plant, scene_graph, model, q_nominal): a finalized plant with Atlas and the
    ground in ``builder`` (not built yet, so a test can add systems)."""
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    model = robot.add_atlas(plant, scenario.model_url)
    plant.Finalize()
    model.finalize(plant)
    return plant, scene_graph, model, robot.nominal_posture(plant, model, scenario.stand)


def rolled_about_sole(plant, model, q, side: str, roll: float, yaw: float = 0.0):
    """Positions q with the whole robot turned about the ``side`` sole's origin: by
    ``yaw`` [rad] about the vertical, then by ``roll`` [rad] about the (turned) sole's x
    axis (the robot rigidly tipped, as over a rolling foot). roll = 0: the robot turned
    on the spot, soles flat."""
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    p_WSo = model.sole_frame(plant, side).CalcPoseInWorld(ctx).translation()
    R = RotationMatrix.MakeZRotation(yaw) @ RotationMatrix.MakeXRotation(roll)
    X_turn = RigidTransform(R, p_WSo - R.multiply(p_WSo))
    pelvis = model.pelvis(plant)
    plant.SetFreeBodyPose(ctx, pelvis, X_turn @ plant.EvalBodyPoseInWorld(ctx, pelvis))
    return plant.GetPositions(ctx).copy()


class AtlasPlant:
    """A finalized plant with Atlas and the ground, and its nominal posture."""

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        builder = DiagramBuilder()
        self.plant, self.scene_graph, self.model, self.q_nominal = add_atlas_plant(
            builder, scenario
        )
        self.diagram = builder.Build()


@pytest.fixture(scope="session")
def atlas() -> AtlasPlant:
    return AtlasPlant(Scenario())

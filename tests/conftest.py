"""Shared fixtures: one plant with Atlas (no simulation) for the unit tests."""

import pytest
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

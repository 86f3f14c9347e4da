"""Shared fixtures: one plant with Atlas (no simulation) for the unit tests."""

import pytest
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from atlas_drake import robot
from atlas_drake.scenario import Scenario


class AtlasPlant:
    """A finalized plant with Atlas and the ground, and its nominal posture."""

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        builder = DiagramBuilder()
        self.plant, self.scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
        self.model = robot.add_atlas(self.plant, scenario.model_url)
        self.plant.Finalize()
        self.model.finalize(self.plant)
        self.q_nominal = robot.nominal_posture(self.plant, self.model, scenario.stand)
        self.diagram = builder.Build()


@pytest.fixture(scope="session")
def atlas() -> AtlasPlant:
    return AtlasPlant(Scenario())

"""A short turning walk to a goal pose end to end: the footstep plan followed, the soles
turned by the hip yaw joints, the robot standing at the goal."""

import math

import pytest

from atlas_drake.planning.config import GoalConfig
from atlas_drake.sim.scenario import Scenario
from atlas_drake.sim.walk import walk

#: Every test reads the module's walk (about 20 s).
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def turn(tmp_path_factory):
    scenario = Scenario()
    scenario.gait.goal = GoalConfig(0.0, 0.0, 24.0)  # two steps: left leads, right follows
    folder = tmp_path_factory.mktemp("goal_walk")
    return walk(scenario, folder, replay=False, plots=True, progress=False), folder


def test_turning_walk_reaches_its_goal(turn):
    result, _ = turn
    s = result.summary
    print("turning walk:", {k: v for k, v in s.items() if k not in ("scenario", "agents")})
    assert result.exit_status == 0 and not s["fell"]
    assert s["steps_requested"] == s["steps_completed"] == 2
    assert s["final_position_error_m"] < 0.03
    assert s["final_yaw_error_deg"] < 5.0
    assert s["min_support_margin_m"] > 0.0


def test_each_sole_lands_on_its_foothold(turn):
    result, _ = turn
    steps = result.trace.meta["steps"]
    assert [s["swing"] for s in steps] == ["left", "right"]
    for s in steps:
        x, y, yaw = s["planned"]
        assert math.hypot(s["landing_xy"][0] - x, s["landing_xy"][1] - y) < 0.02
        assert abs(math.degrees(s["landing_yaw"] - yaw)) < 3.0
        assert abs(math.degrees(yaw)) == pytest.approx(24.0)


def test_the_plan_is_in_the_trace_and_drawn(turn):
    result, folder = turn
    plan = result.trace.meta["footsteps"]
    assert plan["strategy"] == "omnidirectional" and len(plan["steps"]) == 2
    assert (folder / "plots" / "footsteps.png").is_file()

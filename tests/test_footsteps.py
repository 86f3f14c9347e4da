"""The footstep planner (planning.footsteps): limits, crossing, goals, the straight walk."""

import math

import pytest

from atlas_drake.planning.config import FootstepLimits
from atlas_drake.planning.footsteps import (
    Foothold,
    FootstepError,
    implied_midpoint,
    plan_footsteps,
    relative,
    sole_gap,
    step_violations,
    straight_plan,
)
from atlas_drake.robot.contact import other_side

HALF = 0.1132  # the nominal posture's half stance width [m]
LEFT, RIGHT = (0.0, HALF, 0.0), (0.0, -HALF, 0.0)
LIMITS = FootstepLimits()
GOALS = [
    (1.0, 0.0, 0.0),
    (0.6, 0.4, 90.0),
    (0.0, -0.3, 0.0),
    (-0.3, 0.0, 0.0),
    (0.0, 0.0, 180.0),
    (0.3, 0.2, 45.0),
    (-1.0, 0.5, -120.0),
]


def _plan(goal, limits=LIMITS):
    return plan_footsteps(LEFT, RIGHT, (goal[0], goal[1], math.radians(goal[2])), limits)


def _walk(plan):
    """(stance, swing before, landing) of every step."""
    soles = {h.side: h for h in plan.start}
    for h in plan.steps:
        yield soles[other_side(h.side)], soles[h.side], h
        soles[h.side] = h


@pytest.mark.parametrize("goal", GOALS)
def test_every_step_within_the_limits(goal):
    plan = _plan(goal)
    for stance, before, landing in _walk(plan):
        assert stance.side != landing.side  # the feet alternate
        assert step_violations(stance, landing, LIMITS, before) == []
        dx, dy, dyaw = relative(stance.pose, landing.pose)
        assert -LIMITS.reach_backward - 1e-9 <= dx <= LIMITS.reach_forward + 1e-9
        lo, hi = (-LIMITS.max_turn_in, LIMITS.max_turn)
        if landing.side == "right":
            lo, hi = -hi, -lo
        assert lo - 1e-9 <= dyaw <= hi + 1e-9


@pytest.mark.parametrize("goal", GOALS)
def test_feet_never_cross_nor_touch(goal):
    for stance, _, landing in _walk(_plan(goal)):
        _, dy, _ = relative(stance.pose, landing.pose)
        # The left sole stays on the left of the right one, in either's frame.
        assert (dy > 0) == (landing.side == "left")
        assert abs(dy) >= LIMITS.min_width - 1e-9
        assert sole_gap(stance.pose, landing.pose) >= LIMITS.min_gap - 1e-9


@pytest.mark.parametrize("goal", GOALS)
def test_ends_side_by_side_at_the_goal(goal):
    plan = _plan(goal)
    x, y, yaw = plan.final_midpoint()
    assert math.hypot(x - goal[0], y - goal[1]) < 2e-3
    assert abs(math.remainder(yaw - math.radians(goal[2]), 2 * math.pi)) < 3.5e-3
    soles = plan.soles_before(len(plan))
    dx, dy, dyaw = relative(soles["right"].pose, soles["left"].pose)
    assert abs(dx) < 4e-3 and abs(dy - 2 * HALF) < 4e-3 and abs(dyaw) < 7e-3


def test_turn_in_place_turns_outward_and_stays_put():
    plan = _plan((0.0, 0.0, 180.0))
    assert plan.turns
    assert len(plan) <= 12  # 36 deg per pair of steps, and the closing step
    for stance, _, landing in _walk(plan):
        dyaw = relative(stance.pose, landing.pose)[2]
        # A left turn: the left sole leads outward (+), the right one never turns inward.
        assert dyaw >= -1e-9 if landing.side == "left" else dyaw <= 1e-9
        assert math.hypot(landing.x, landing.y) < 0.2  # around the start


def test_backward_walk_steps_back_only():
    plan = _plan((-0.3, 0.0, 0.0))
    assert not plan.turns
    xs = [h.x for h in plan.steps]
    assert all(x <= 1e-9 for x in xs) and min(xs) == pytest.approx(-0.3)
    for stance, _, landing in _walk(plan):
        assert relative(stance.pose, landing.pose)[0] >= -LIMITS.max_backward - 1e-9


def test_side_step_leads_with_the_outer_foot():
    plan = _plan((0.0, -0.3, 0.0))
    assert plan.steps[0].side == "right"  # moving right: the right foot steps out first
    assert all(abs(h.x) < 1e-9 and abs(h.yaw) < 1e-9 for h in plan.steps)
    for stance, _, landing in _walk(plan):
        # Each step moves the midpoint the landing sole implies by max_side at most.
        m0, m1 = implied_midpoint(stance, HALF), implied_midpoint(landing, HALF)
        assert abs(relative(m0, m1)[1]) <= LIMITS.max_side + 1e-9


def test_plans_are_deterministic():
    assert _plan((0.6, 0.4, 90.0)) == _plan((0.6, 0.4, 90.0))


def test_a_goal_past_max_steps_is_refused():
    limits = FootstepLimits(max_steps=5)
    with pytest.raises(FootstepError, match="more than 5 steps"):
        _plan((2.0, 0.0, 0.0), limits)


def test_a_turning_step_hardly_moves():
    for stance, _, landing in _walk(_plan((0.6, 0.4, 90.0))):
        m0, m1 = implied_midpoint(stance, HALF), implied_midpoint(landing, HALF)
        dx, dy, dyaw = relative(m0, m1)
        if abs(dyaw) > 1e-9:
            assert abs(dx) <= 0.02 + 1e-9 and abs(dy) <= 0.02 + 1e-9


def test_a_tighter_turn_limit_takes_more_steps():
    fast = _plan((0.0, 0.0, 90.0))
    slow = _plan((0.0, 0.0, 90.0), FootstepLimits(max_turn=0.2))
    assert len(slow) > len(fast)
    for stance, _, landing in _walk(slow):
        assert abs(relative(stance.pose, landing.pose)[2]) <= 0.2 + 1e-9


def test_straight_plan_is_the_straight_walk():
    plan = straight_plan(LEFT, RIGHT, 6, 0.12)
    assert plan.follow == "stance" and not plan.turns and len(plan) == 6
    assert [h.side for h in plan.steps] == ["left", "right"] * 3
    assert [round(h.x, 9) for h in plan.steps] == [0.12, 0.24, 0.36, 0.48, 0.6, 0.72]
    assert all(h.y == (HALF if h.side == "left" else -HALF) for h in plan.steps)
    assert plan.final_midpoint()[0] == pytest.approx(0.66)


def test_sole_gap():
    a = Foothold("right", 0.0, -HALF, 0.0)
    assert sole_gap(a.pose, (0.0, HALF, 0.0)) == pytest.approx(2 * HALF - 0.1286, abs=1e-6)
    assert sole_gap(a.pose, (0.05, -HALF + 0.05, 0.3)) == 0.0  # overlapping

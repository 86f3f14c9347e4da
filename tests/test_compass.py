"""Compass sectors, states and actions (atlas_drake.learning.compass)."""

import math

import pytest

from atlas_drake.learning import compass as c


def unit(bearing_deg):
    """The unit vector (x north, y west) of a bearing clockwise from north."""
    b = math.radians(bearing_deg)
    return (math.cos(b), -math.sin(b))


@pytest.mark.parametrize("index", range(8))
def test_every_sector_centre_and_its_edges_inside(index):
    centre = 45.0 * index
    for offset in (0.0, -22.4, 22.4):
        assert c.direction_index(unit(centre + offset)) == index
    assert c.direction_index(c.ACTION_DISPLACEMENTS[index]) == index


@pytest.mark.parametrize("index", range(8))
def test_boundaries_belong_to_the_clockwise_sector(index):
    boundary = 45.0 * index + 22.5
    assert c.sector_of_bearing(boundary) == (index + 1) % 8
    assert c.sector_of_bearing(boundary - 1e-9) == index
    assert c.sector_of_bearing(boundary + 1e-9) == (index + 1) % 8
    # the same boundary through vectors, one micro-degree either side
    assert c.direction_index(unit(boundary - 1e-6)) == index
    assert c.direction_index(unit(boundary + 1e-6)) == (index + 1) % 8


def test_frame_x_north_y_west():
    assert c.direction_index((1.0, 0.0)) == c.DIRECTION_NAMES.index("N")
    assert c.direction_index((0.0, -1.0)) == c.DIRECTION_NAMES.index("E")
    assert c.direction_index((-1.0, 0.0)) == c.DIRECTION_NAMES.index("S")
    assert c.direction_index((0.0, 1.0)) == c.DIRECTION_NAMES.index("W")
    assert c.direction_index((0.3, -0.3)) == c.DIRECTION_NAMES.index("NE")
    assert c.sector_of_bearing(180.0) == c.sector_of_bearing(-180.0) == 4
    assert c.sector_of_bearing(-22.5) == 0  # NW/N boundary goes to N
    assert c.sector_of_bearing(337.5) == 0


def test_zero_and_near_zero_vectors_have_no_direction():
    assert c.direction_index((0.0, 0.0)) is None
    assert c.direction_index((1e-12, -1e-12)) is None
    assert c.direction_index((2e-9, 0.0)) == 0  # longer than the default tolerance 1e-9
    assert c.direction_index((0.004, 0.0), tolerance=0.005) is None
    with pytest.raises(ValueError):
        c.direction_index((math.nan, 0.0))
    with pytest.raises(ValueError):
        c.sector_of_bearing(math.inf)


def test_states_indices_and_names():
    names = [c.state_name(s) for s in range(c.NUM_STATES)]
    assert len(set(names)) == c.NUM_STATES == 66
    assert (c.GOAL, c.PENALTY) == (64, 65)
    assert c.STATE_NAMES[c.GOAL] == "GOAL" and c.STATE_NAMES[c.PENALTY] == "PENALTY"
    assert c.state_name(c.state_index(0, 3)) == "goal N, penalty SE"
    for g in range(8):
        for p in range(8):
            s = c.state_index(g, p)
            assert 0 <= s < 64 and not c.is_terminal(s)
            assert (c.goal_direction_of(s), c.penalty_direction_of(s)) == (g, p)
    assert c.is_terminal(c.GOAL) and c.is_terminal(c.PENALTY)
    with pytest.raises(ValueError):
        c.state_name(66)
    with pytest.raises(ValueError):
        c.goal_direction_of(c.GOAL)
    with pytest.raises(ValueError):
        c.state_index(8, 0)


def test_state_from_real_vectors_in_metres():
    # CoM 5 cm behind and 1 cm right of the goal; nearest band point 3 cm to its right.
    s = c.state_from_vectors((0.05, 0.01), (0.0, -0.03), goal_tolerance=0.005)
    assert c.state_name(s) == "goal N, penalty E"
    assert c.state_from_vectors((0.003, 0.0), (0.0, -0.03), goal_tolerance=0.005) == c.GOAL
    assert c.state_from_vectors((0.05, 0.0), (0.0, 0.0)) == c.PENALTY
    assert c.state_from_vectors((0.0, 0.0), (0.0, 0.0)) == c.PENALTY  # penalty first


def test_actions_are_unit_moves_and_reverse_undoes_them():
    assert len(c.ACTION_DISPLACEMENTS) == c.NUM_ACTIONS == 8
    for a, (dx, dy) in enumerate(c.ACTION_DISPLACEMENTS):
        assert dx in (-1, 0, 1) and dy in (-1, 0, 1) and (dx, dy) != (0, 0)
        assert (dx != 0 and dy != 0) == (a % 2 == 1)  # odd = diagonal: both axes
        rx, ry = c.ACTION_DISPLACEMENTS[c.REVERSE_ACTION[a]]
        assert (dx + rx, dy + ry) == (0, 0)

"""Compass directions, the 66 learning states and the 8 actions, as the thesis defines them.

Frame: the ground plane of the support polygon, x forward = **north**, y left = **west**
(so east is -y). Vectors may be in any length unit (metres on the robot, displacement
units in the grid world); only their direction matters.

Compass directions are indexed clockwise from north::

    0 N   1 NE   2 E   3 SE   4 S   5 SW   6 W   7 NW

A vector's *bearing* is its angle clockwise from north, ``atan2(-y, x)`` in degrees.
Direction ``k`` owns the half-open 45-degree sector of bearings
``[45 k - 22.5, 45 k + 22.5)`` (mod 360): a vector exactly on a sector boundary belongs to
the sector clockwise of that boundary (bearing 22.5 is NE, bearing -22.5 is N). A vector of
length <= ``tolerance`` has no direction (``None``).

States: ``goal_direction * 8 + penalty_direction`` for the 64 non-terminal states, where
``goal_direction`` is the compass direction of ``goal - CoM`` and ``penalty_direction`` that
of ``nearest point of the penalty band - CoM``; then ``GOAL = 64`` and ``PENALTY = 65``.
A goal vector with no direction (the CoM is within the goal tolerance) gives ``GOAL``; a
penalty vector with no direction (the CoM is in the band, so its nearest band point is
itself) gives ``PENALTY``; PENALTY wins if both hold.

Actions use the same 8 indices; an action's displacement is one unit on each axis it moves
(diagonals move one unit on both axes). The reverse of action ``a`` is ``(a + 4) % 8``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

DIRECTION_NAMES: tuple[str, ...] = ("N", "NE", "E", "SE", "S", "SW", "W", "NW")
"""Compass direction names, indexed clockwise from north."""

NUM_DIRECTIONS = 8
NUM_ACTIONS = 8
NUM_NONTERMINAL_STATES = NUM_DIRECTIONS * NUM_DIRECTIONS  # 64
GOAL = NUM_NONTERMINAL_STATES  # 64: the CoM reached the goal tolerance region
PENALTY = NUM_NONTERMINAL_STATES + 1  # 65: the CoM entered the penalty band
NUM_STATES = NUM_NONTERMINAL_STATES + 2  # 66

DEFAULT_TOLERANCE = 1e-9
"""Vectors not longer than this have no direction (a nanometre on the robot)."""

ACTION_DISPLACEMENTS: tuple[tuple[int, int], ...] = (
    (1, 0),  # N: +x
    (1, -1),  # NE
    (0, -1),  # E: -y
    (-1, -1),  # SE
    (-1, 0),  # S: -x
    (-1, 1),  # SW
    (0, 1),  # W: +y
    (1, 1),  # NW
)
"""Unit displacement ``(dx, dy)`` of each action (and of each compass direction)."""

REVERSE_ACTION: tuple[int, ...] = tuple((a + 4) % NUM_ACTIONS for a in range(NUM_ACTIONS))
"""``REVERSE_ACTION[a]`` undoes the displacement of action ``a``."""


def bearing_deg(vector: Sequence[float]) -> float:
    """Angle of ``(x, y)`` clockwise from north (+x) in degrees, in (-180, 180]."""
    x, y = float(vector[0]), float(vector[1])
    return math.degrees(math.atan2(-y, x))


def sector_of_bearing(bearing: float) -> int:
    """Compass index of a bearing in degrees; boundaries go to the clockwise sector."""
    if not math.isfinite(bearing):
        raise ValueError(f"bearing must be finite, got {bearing!r}")
    return int(math.floor((bearing + 22.5) / 45.0)) % NUM_DIRECTIONS


def direction_index(vector: Sequence[float], tolerance: float = DEFAULT_TOLERANCE) -> int | None:
    """Compass index (0..7) of a 2-D vector ``(x north, y west)``; ``None`` if its length is
    <= ``tolerance``. Raises ``ValueError`` for a non-finite vector."""
    x, y = float(vector[0]), float(vector[1])
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"vector must be finite, got ({x!r}, {y!r})")
    if math.hypot(x, y) <= tolerance:
        return None
    return sector_of_bearing(math.degrees(math.atan2(-y, x)))


def state_index(goal_direction: int | None, penalty_direction: int | None) -> int:
    """State index from the two compass directions (``None`` = reached, see module doc)."""
    if penalty_direction is None:
        return PENALTY
    if goal_direction is None:
        return GOAL
    if not (0 <= goal_direction < NUM_DIRECTIONS and 0 <= penalty_direction < NUM_DIRECTIONS):
        raise ValueError(f"directions must be in 0..7, got {goal_direction}, {penalty_direction}")
    return goal_direction * NUM_DIRECTIONS + penalty_direction


def state_from_vectors(
    goal_vector: Sequence[float],
    penalty_vector: Sequence[float],
    *,
    goal_tolerance: float = DEFAULT_TOLERANCE,
    penalty_tolerance: float = DEFAULT_TOLERANCE,
) -> int:
    """State index from real-valued vectors in the x-north / y-west frame.

    ``goal_vector`` = goal - CoM; ``penalty_vector`` = nearest point of the penalty band -
    CoM (zero when the CoM is inside the band). A goal vector not longer than
    ``goal_tolerance`` gives ``GOAL``; a penalty vector not longer than ``penalty_tolerance``
    gives ``PENALTY`` (checked first).
    """
    return state_index(
        direction_index(goal_vector, goal_tolerance),
        direction_index(penalty_vector, penalty_tolerance),
    )


def is_terminal(state: int) -> bool:
    """Whether ``state`` is GOAL or PENALTY."""
    return state >= NUM_NONTERMINAL_STATES


def goal_direction_of(state: int) -> int:
    """Compass index of the goal in a non-terminal state."""
    _check_nonterminal(state)
    return state // NUM_DIRECTIONS


def penalty_direction_of(state: int) -> int:
    """Compass index of the nearest penalty in a non-terminal state."""
    _check_nonterminal(state)
    return state % NUM_DIRECTIONS


def state_name(state: int) -> str:
    """Readable name: ``"goal N, penalty SE"``, ``"GOAL"`` or ``"PENALTY"``."""
    if state == GOAL:
        return "GOAL"
    if state == PENALTY:
        return "PENALTY"
    _check_nonterminal(state)
    goal, penalty = divmod(state, NUM_DIRECTIONS)
    return f"goal {DIRECTION_NAMES[goal]}, penalty {DIRECTION_NAMES[penalty]}"


def _check_nonterminal(state: int) -> None:
    if not 0 <= state < NUM_NONTERMINAL_STATES:
        raise ValueError(f"expected a non-terminal state in 0..63, got {state!r}")


STATE_NAMES: tuple[str, ...] = tuple(state_name(s) for s in range(NUM_STATES))
"""``STATE_NAMES[s]`` is ``state_name(s)``."""

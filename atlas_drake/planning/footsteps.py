"""The footstep planner, free of Drake: footholds (position and yaw of each sole) from the
start pose to a goal pose of the feet midpoint, within measured step limits.

Notation: a pose is ``(x, y, yaw)`` in the world W (ground plane) [m, m, rad]; a sole's
pose is that of its frame S (origin at the contact rectangle's centre). The *feet
midpoint* M of a stance is the midpoint of the two sole centres with their mean yaw.
Each sole *implies* a midpoint: the pose half the nominal stance width to its inside,
``M(S) = X_WS * (0, -+half_width, 0)^-1``; two soles side by side imply the same one.

How a plan is built (``plan_footsteps``): the feet alternate; each step moves the swing
sole so that its implied midpoint is the stance sole's implied midpoint moved toward
the current waypoint by at most ``max_forward`` / ``max_backward``, ``max_side`` and
``max_turn`` (in the frame of that midpoint), turning outward only (the left foot
leads a left turn); a turning step translates by ``TURN_MOVE`` at most. A step
that breaks a limit of the landing pose relative to the stance sole (reach, stance
width, soles' gap, along the swing too) is shortened (the translation halved, then
the turn) until it does not; no step is always possible.
The walk ends when both soles stand at the goal, side by side.

Strategy: the fewest steps among three candidates, each planned in full:
(1) omnidirectional: straight at the goal pose (turns first; best for short moves:
side steps, backward steps, turns in place); (2) turn-walk-turn facing the
goal: turn in place toward it, walk forward, turn to the goal yaw; (3) the same
walking backward. Every step of (2) and (3) is a pure turn or a pure translation,
the cases the limits were measured for; forward steps are the longest (0.12 m
against 0.10 m back and 0.06 m sideways), so long moves face their goal.

``straight_plan`` is today's straight walk: ``steps`` steps of ``step_length``, left
foot first, each landing ``step_length`` ahead (+x) of the *measured* stance sole
with its own lateral position and orientation (``follow == "stance"``); goal plans
are followed in the world (``follow == "world"``).
"""

import math
from dataclasses import dataclass, field

import numpy as np

from atlas_drake.robot.contact import SIDES, SOLE, other_side

#: Below this a pose difference is none [m, rad].
_TIGHT = 1e-9
#: Outward shifts of a landing tried when its soles would come too close (a turn
#: brings the heels together) [m].
WIDEN = (0.0, 0.02, 0.04)
#: A sole within this of its foothold at the goal stands there [m, rad] (2 mm, 0.2 deg).
REACHED = (2e-3, 3.5e-3)
#: A turning step moves its midpoint this much at most [m]: turning and translating in
#: one step gave wide, twisted stances on which the robot fell in single support (the
#: omnidirectional plan to (0.6, 0.4, 90 deg), seed 1); the rest of a move waits until
#: the turn is done (or the turn-walk-turn plan is shorter).
TURN_MOVE = 0.02


class FootstepError(ValueError):
    """No plan within the limits (the goal needs more than ``max_steps`` steps)."""


@dataclass(frozen=True)
class Foothold:
    """Where one sole stands: side and pose of its frame in W [m, m, rad]."""

    side: str
    x: float
    y: float
    yaw: float

    @property
    def pose(self) -> tuple:
        return (self.x, self.y, self.yaw)


@dataclass(frozen=True)
class FootstepPlan:
    """Footholds from a start to a goal: ``steps[k]`` is where the k-th swing sole lands.

    ``start``: the two soles' poses before the first step; ``goal``: the feet midpoint
    (x, y, yaw) at the end, or None for the straight walk; ``follow``: "world" (land
    on the footholds) or "stance" (the straight walk's rule, see the module doc);
    ``strategy``: which candidate was chosen.
    """

    start: tuple  # (Foothold left, Foothold right)
    steps: tuple  # Foothold of each step, in order
    goal: tuple | None = None
    follow: str = "world"
    strategy: str = "straight"
    step_length: float = 0.0  # the straight walk's step [m]
    meta: dict = field(default_factory=dict, compare=False)

    def __len__(self) -> int:
        return len(self.steps)

    @property
    def turns(self) -> bool:
        """Whether any foothold's yaw differs from the start yaws (a turning walk)."""
        yaws = {h.side: h.yaw for h in self.start}
        return any(abs(wrap(h.yaw - yaws[h.side])) > _TIGHT for h in self.steps)

    def soles_before(self, k: int) -> dict:
        """side -> the planned Foothold of each sole before step k (k = len: the end)."""
        soles = {h.side: h for h in self.start}
        for h in self.steps[:k]:
            soles[h.side] = h
        return soles

    def final_midpoint(self) -> tuple:
        soles = self.soles_before(len(self.steps))
        return midpoint(soles["left"].pose, soles["right"].pose)


# ------------------------------------------------------------------ pose algebra
def wrap(angle: float) -> float:
    """angle in (-pi, pi] [rad]."""
    a = math.remainder(float(angle), 2.0 * math.pi)
    return math.pi if a == -math.pi else a


def compose(a: tuple, b: tuple) -> tuple:
    """Pose a * b: b (given in the frame of a) in W."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap(a[2] + b[2]))


def relative(a: tuple, b: tuple) -> tuple:
    """Pose of b in the frame of a: a^-1 * b."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return (c * dx + s * dy, -s * dx + c * dy, wrap(b[2] - a[2]))


def midpoint(left: tuple, right: tuple) -> tuple:
    """The feet midpoint: mean of the sole centres, mean yaw."""
    yaw = math.atan2(math.sin(left[2]) + math.sin(right[2]), math.cos(left[2]) + math.cos(right[2]))
    return (0.5 * (left[0] + right[0]), 0.5 * (left[1] + right[1]), yaw)


def _offset(side: str, half_width: float) -> tuple:
    """Pose of a sole in the frame of the midpoint it implies."""
    return (0.0, half_width if side == "left" else -half_width, 0.0)


def implied_midpoint(foot: Foothold, half_width: float) -> tuple:
    """The midpoint a sole implies (side by side, nominal width)."""
    dy = _offset(foot.side, half_width)[1]
    return compose(foot.pose, (0.0, -dy, 0.0))


def foothold_at(mid: tuple, side: str, half_width: float) -> Foothold:
    """The foothold of ``side`` standing at midpoint ``mid``."""
    return Foothold(side, *compose(mid, _offset(side, half_width)))


# ------------------------------------------------------------------ geometry
def sole_corners(pose: tuple, sole=SOLE) -> np.ndarray:
    """(4, 2) ground corners of a sole at pose (x, y, yaw), counter-clockwise."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    corners = sole.corners_S()[:, :2]
    return corners @ np.array([[c, s], [-s, c]]) + np.array(pose[:2])


def _segments_cross(p, q, r, s) -> bool:
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    return orient(p, q, r) * orient(p, q, s) < 0.0 and orient(r, s, p) * orient(r, s, q) < 0.0


def _point_segment(p, a, b) -> float:
    ab, ap = b - a, p - a
    t = min(max(float(ap @ ab) / float(ab @ ab), 0.0), 1.0)
    return float(np.linalg.norm(ap - t * ab))


def _inside(poly, p) -> bool:
    n = len(poly)
    return all(
        (poly[(i + 1) % n][0] - poly[i][0]) * (p[1] - poly[i][1])
        - (poly[(i + 1) % n][1] - poly[i][1]) * (p[0] - poly[i][0])
        >= 0.0
        for i in range(n)
    )


def sole_gap(a: tuple, b: tuple, sole=SOLE) -> float:
    """Smallest ground distance between the contact rectangles of two soles [m]; 0
    when they touch or overlap."""
    pa, pb = sole_corners(a, sole), sole_corners(b, sole)
    edges_a = [(pa[i], pa[(i + 1) % 4]) for i in range(4)]
    edges_b = [(pb[i], pb[(i + 1) % 4]) for i in range(4)]
    if any(_inside(pb, p) for p in pa) or any(_inside(pa, p) for p in pb):
        return 0.0
    if any(_segments_cross(*e, *f) for e in edges_a for f in edges_b):
        return 0.0
    return min(
        min(_point_segment(p, *f) for p in pa for f in edges_b),
        min(_point_segment(p, *e) for p in pb for e in edges_a),
    )


# ------------------------------------------------------------------ limits
def yaw_range(swing: str, limits) -> tuple:
    """(lowest, highest) yaw of a landing relative to the stance sole [rad]: outward
    (left: +, right: -) up to ``max_turn``, inward up to ``max_turn_in``."""
    if swing == "left":
        return (-limits.max_turn_in, limits.max_turn)
    return (-limits.max_turn, limits.max_turn_in)


def step_violations(stance: Foothold, landing: Foothold, limits, start: Foothold | None = None):
    """The limits a step from ``start`` (the swing sole's pose before; None: not
    checked along the way) to ``landing`` breaks, next to ``stance``: a list of names
    (empty: the step is sound). Relative pose in the stance sole's frame:
    ``reach``: x within [-reach_backward, reach_forward]; ``width``: the landing on its
    own side at a lateral distance within [min_width, max_width] (the feet never
    cross); ``turn``: yaw within ``yaw_range``; ``gap``: the soles' rectangles at
    least ``min_gap`` apart, at the landing and along the straight swing from start."""
    dx, dy, dyaw = relative(stance.pose, landing.pose)
    lateral = dy if landing.side == "left" else -dy
    out = []
    if not -limits.reach_backward - _TIGHT <= dx <= limits.reach_forward + _TIGHT:
        out.append("reach")
    if not limits.min_width - _TIGHT <= lateral <= limits.max_width + _TIGHT:
        out.append("width")
    lo, hi = yaw_range(landing.side, limits)
    if not lo - _TIGHT <= dyaw <= hi + _TIGHT:
        out.append("turn")
    poses = [landing.pose]
    if start is not None:
        turn = wrap(landing.yaw - start.yaw)
        for s in (0.25, 0.5, 0.75):
            poses.append(
                (
                    start.x + s * (landing.x - start.x),
                    start.y + s * (landing.y - start.y),
                    start.yaw + s * turn,
                )
            )
    if min(sole_gap(stance.pose, p) for p in poses) < limits.min_gap - _TIGHT:
        out.append("gap")
    return out


# ------------------------------------------------------------------ planners
def straight_plan(left: tuple, right: tuple, steps: int, step_length: float) -> FootstepPlan:
    """Today's straight walk as a plan (module docstring): the footholds it aims at if
    the soles stay where they are put."""
    soles = {"left": Foothold("left", *left), "right": Foothold("right", *right)}
    start = (soles["left"], soles["right"])
    out, swing = [], "left"
    for _ in range(steps):
        stance = soles[other_side(swing)]
        h = soles[swing]
        soles[swing] = Foothold(swing, stance.x + step_length, h.y, h.yaw)
        out.append(soles[swing])
        swing = other_side(swing)
    return FootstepPlan(start, tuple(out), None, "stance", "straight", step_length)


def plan_footsteps(left: tuple, right: tuple, goal: tuple, limits) -> FootstepPlan:
    """Footholds from the soles at ``left`` and ``right`` (poses) until both stand side
    by side with their midpoint at ``goal`` (x, y, yaw) (module docstring). Raises
    FootstepError when no candidate reaches it in ``limits.max_steps`` steps."""
    start = (Foothold("left", *left), Foothold("right", *right))
    mid = midpoint(left, right)
    half = 0.5 * abs(relative(start[1].pose, start[0].pose)[1])
    goal = (float(goal[0]), float(goal[1]), wrap(goal[2]))
    dx, dy = goal[0] - mid[0], goal[1] - mid[1]
    candidates = {"omnidirectional": [goal]}
    if math.hypot(dx, dy) > _TIGHT:
        heading = math.atan2(dy, dx)
        faces = (("turn-walk-turn", heading), ("turn-walk-turn backward", heading + math.pi))
        for name, face in faces:
            face = wrap(face)
            candidates[name] = [(mid[0], mid[1], face), (goal[0], goal[1], face), goal]
    best, errors = None, []
    for name, waypoints in candidates.items():
        try:
            steps = _greedy(start, waypoints, half, limits)
        except FootstepError as e:
            errors.append(f"{name}: {e}")
            continue
        if best is None or len(steps) < len(best[1]):
            best = (name, steps)
    if best is None:
        raise FootstepError("; ".join(errors))
    return FootstepPlan(start, tuple(best[1]), goal, "world", best[0], 0.0, {"half_width": half})


def _first_swing(mid: tuple, target: tuple, limits) -> str:
    """The sole that leads: the one on the side of the turn, else of the sideways move;
    the left one if neither (as the straight walk)."""
    dx, dy, dyaw = relative(mid, target)
    if abs(dyaw) > _TIGHT:
        return "left" if dyaw > 0 else "right"
    if abs(dy) > _TIGHT:
        return "left" if dy > 0 else "right"
    return "left"


def _close(a: tuple, b: tuple) -> bool:
    """Poses within REACHED of each other (a step shorter than that is not taken)."""
    return math.hypot(a[0] - b[0], a[1] - b[1]) < REACHED[0] and abs(wrap(a[2] - b[2])) < REACHED[1]


def _greedy(start: tuple, waypoints: list, half: float, limits) -> list:
    feet = {h.side: h for h in start}
    goal = waypoints[-1]
    done = {s: foothold_at(goal, s, half) for s in SIDES}
    i = 0
    mid = midpoint(start[0].pose, start[1].pose)
    while i < len(waypoints) - 1 and _close(mid, waypoints[i]):
        i += 1
    swing = _first_swing(mid, waypoints[i], limits)
    steps = []
    while not all(_close(feet[s].pose, done[s].pose) for s in SIDES):
        if len(steps) >= limits.max_steps:
            raise FootstepError(f"the goal needs more than {limits.max_steps} steps")
        stance = feet[other_side(swing)]
        m = implied_midpoint(stance, half)
        while i < len(waypoints) - 1 and _close(m, waypoints[i]):
            i += 1
        landing = _step_toward(stance, feet[swing], m, waypoints[i], half, limits)
        steps.append(landing)
        feet[swing] = landing
        swing = other_side(swing)
    return steps


def _step_toward(stance, swing_foot, m, target, half, limits) -> Foothold:
    """The swing sole's landing: its implied midpoint m moved toward target, clipped
    to the per-step limits, shortened until the step breaks no limit."""
    side = swing_foot.side
    dx, dy, dyaw = relative(m, target)
    lo, hi = yaw_range(side, limits)
    dyaw = min(max(dyaw, lo), hi)
    dx = min(max(dx, -limits.max_backward), limits.max_forward)
    dy = min(max(dy, -limits.max_side), limits.max_side)
    if abs(dyaw) > _TIGHT:  # a step turns or moves, not both (but for a correction)
        dx = min(max(dx, -TURN_MOVE), TURN_MOVE)
        dy = min(max(dy, -TURN_MOVE), TURN_MOVE)
    out = 1.0 if side == "left" else -1.0
    for turn in (1.0, 0.75, 0.5, 0.25, 0.0):
        for widen in WIDEN:
            for move in (1.0, 0.75, 0.5, 0.25, 0.125, 0.0):
                h = foothold_at(compose(m, (move * dx, move * dy, turn * dyaw)), side, half)
                if widen:  # outward in the stance sole's frame: the heels clear on a turn
                    h = Foothold(side, *compose(stance.pose, _shift(stance, h, out * widen)))
                if not step_violations(stance, h, limits, swing_foot):
                    return h
    return foothold_at(m, side, half)  # side by side: always sound


def _shift(stance: Foothold, h: Foothold, dy: float) -> tuple:
    """h's pose in the stance sole's frame, moved by dy along that frame's y."""
    x, y, yaw = relative(stance.pose, h.pose)
    return (x, y + dy, yaw)

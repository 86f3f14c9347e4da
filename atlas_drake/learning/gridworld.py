"""The thesis' scaled support-polygon environment and its curriculum.

**Environment.** The support polygon scaled to a square of side ``N`` displacement units
(x north, y west, as in :mod:`.compass`). The **penalty band** is the polygon's edge: the
points nearer than ``band_width - 1/2`` to it (default ``band_width`` 1: the lattice's
boundary rows). The **interior** lattice points, ``band_width <= x, y <= N - band_width``,
are where starts and goals lie (side 3: 2 x 2 points; side 10: 9 x 9). The **goal region**
is the disc of radius ``goal_tolerance`` (default 0.5 units: the robot's 0.01 m for its
0.02 m action unit) around the goal point.

One step with action ``a``: with probability ``slip`` the move goes to a neighbouring
compass direction instead (``a +- 1``, half each; the thesis' example MDP moves 80 % as
asked and 10 % to each neighbour); with ``position_noise`` > 0 a Gaussian error of that
standard deviation [units] is added to each axis of the move, so the CoM leaves the
lattice (with 0 it stays on it). The CoM moves along the straight segment of the move:

* if the segment enters the band (before the goal region): reward -10, the agent is
  punished and the reverse move is executed (the CoM goes back where it was: two
  displacements); the episode goes on and ``info`` says ``punished=True``,
  ``transition_state=PENALTY`` (the terminal state learners use);
* if it enters the goal region: the CoM stops there (as the robot's action does), reward
  +20, ``terminated=True``, observation ``GOAL``;
* otherwise: reward -0.001;
* ``truncated=True`` once ``max_steps`` steps were taken without reaching the goal
  (default ``2 (N + 1)^2``: 242 at side 10).

The learner is told the *chosen* action (its features use its nominal displacement),
never the executed one. Slips and noise are drawn from the environment's generator
(``rng=`` or gymnasium's ``np_random``).

Observation = state index (:mod:`.compass`): the compass direction of ``goal - CoM`` and of
``nearest band point - CoM``. The nearest band point lies straight across the nearest edge;
when several edges are equally near, the penalty direction is that of the sum of the unit
vectors toward them (N and E tied -> NE); if that sum is zero (opposite edges tied), the
first tied edge in the order N, E, S, W.

**Curriculum** (:func:`pretrain_curriculum`): start at side 3; repeat *sweeps*, one episode
(with online learning) from every start to every goal of :func:`curriculum_pairs` of the
current side, in an order shuffled by the generator. After a sweep in which every episode
reached the goal: if no weight moved by more than ``weight_change_tolerance`` (0.05, in
reward units) over that sweep, pre-training has converged and ends; otherwise the side grows
by 3, capped at ``final_side`` (3, 6, 9: worlds smaller than the side-10 test world, which
is never a training world). A cap of ``max_sweeps`` sweeps ends it unconverged, with a
:class:`PretrainingWarning`. "Direct" learning is the same agent, from zero weights, in
the test world.
"""

from __future__ import annotations

import math
import warnings
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .agent import (
    _COMBO,
    REWARD_GOAL,
    REWARD_PENALTY,
    REWARD_STEP,
    ApproximateQAgent,
    add_step,
    record_visit,
)
from .compass import (
    ACTION_DISPLACEMENTS,
    GOAL,
    NUM_ACTIONS,
    NUM_DIRECTIONS,
    NUM_STATES,
    PENALTY,
    direction_index,
)

try:  # gymnasium is optional: with it the environment is a real gymnasium.Env.
    import gymnasium
    from gymnasium.spaces import Discrete

    _EnvBase = gymnasium.Env
except ImportError:  # pragma: no cover - exercised only without gymnasium

    class Discrete:  # type: ignore[no-redef]
        """Stand-in for ``gymnasium.spaces.Discrete`` (``n`` values 0..n-1)."""

        def __init__(self, n: int, seed: int | None = None) -> None:
            self.n = int(n)
            self._rng = np.random.default_rng(seed)

        def sample(self) -> int:
            return int(self._rng.integers(self.n))

        def contains(self, x: object) -> bool:
            return isinstance(x, int | np.integer) and 0 <= int(x) < self.n

        def seed(self, seed: int | None = None) -> None:
            self._rng = np.random.default_rng(seed)

    class _EnvBase:  # type: ignore[no-redef]
        """Stand-in for ``gymnasium.Env``: seeding through ``reset(seed=...)``."""

        _np_random: np.random.Generator | None = None

        @property
        def np_random(self) -> np.random.Generator:
            if self._np_random is None:
                self._np_random = np.random.default_rng()
            return self._np_random

        def reset(self, *, seed: int | None = None, options: dict | None = None):
            if seed is not None:
                self._np_random = np.random.default_rng(seed)

        @property
        def unwrapped(self):
            return self


Position = tuple[float, float]  # a lattice point (ints) or, with position noise, any point

# Unit vectors toward each edge's band, in the tie-break order N, E, S, W.
_EDGE_VECTORS: tuple[tuple[int, int], ...] = ((1, 0), (0, -1), (-1, 0), (0, 1))

MAX_GOAL_TOLERANCE = math.sqrt(0.5)
"""Goal tolerances must be below this [units]: then a unit move between lattice points
enters the goal region only by landing on the goal point."""


def _tie_direction(mask: int) -> int:
    """Compass index of the penalty for the set of equally near edges ``mask`` (bit i:
    edge i of N, E, S, W): that of the sum of their unit vectors, else the first edge."""
    tied = [v for i, v in enumerate(_EDGE_VECTORS) if mask >> i & 1]
    sx, sy = sum(v[0] for v in tied), sum(v[1] for v in tied)
    return direction_index((sx, sy) if (sx, sy) != (0, 0) else tied[0])


_TIE_DIRECTION: tuple[int, ...] = (-1, *(_tie_direction(m) for m in range(1, 16)))


def default_max_steps(side: int) -> int:
    """Step limit of an episode in a world of this side: ``2 (side + 1)^2``."""
    return 2 * (side + 1) ** 2


def lattice_distances(goal: tuple[int, int], allowed) -> dict[tuple[int, int], int]:
    """Fewest 8-connected unit moves from every lattice point reachable from ``goal``
    through points for which ``allowed(point)`` is true (breadth-first search)."""
    table = {tuple(goal): 0}
    queue = deque([tuple(goal)])
    while queue:
        px, py = queue.popleft()
        d = table[(px, py)] + 1
        for dx, dy in ACTION_DISPLACEMENTS:
            q = (px + dx, py + dy)
            if q not in table and allowed(q):
                table[q] = d
                queue.append(q)
    return table


class SupportSquareEnv(_EnvBase):
    """The scaled support polygon (module doc), with gymnasium's API.

    ``slip``: probability that a move goes to a neighbouring compass direction (half
    each side); ``position_noise``: standard deviation [units] of the Gaussian error added to
    each axis of every move; ``goal_tolerance``: radius of the goal region [units]; ``rng``:
    the generator of those random draws (default: gymnasium's ``np_random``).
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        side: int = 10,
        *,
        band_width: int = 1,
        max_steps: int | None = None,
        slip: float = 0.0,
        position_noise: float = 0.0,
        goal_tolerance: float = 0.5,
        rng: np.random.Generator | None = None,
    ):
        if side < 2 * band_width + 1 or band_width < 1:
            raise ValueError(
                f"need band_width >= 1 and side >= 2 band_width + 1 (two interior points "
                f"per axis), got side={side}, band_width={band_width}"
            )
        check_world(slip, position_noise, goal_tolerance)
        self.side = int(side)
        self.band_width = int(band_width)
        self.max_steps = default_max_steps(self.side) if max_steps is None else int(max_steps)
        if self.max_steps < 1:
            raise ValueError(f"max_steps must be >= 1, got {max_steps}")
        self.slip = float(slip)
        self.position_noise = float(position_noise)
        self.goal_tolerance = float(goal_tolerance)
        if rng is not None:
            if not isinstance(rng, np.random.Generator):
                raise TypeError("rng must be a numpy.random.Generator")
            self._np_random = rng
        self.render_mode = None
        self.action_space = Discrete(NUM_ACTIONS)
        self.observation_space = Discrete(NUM_STATES)
        self._lo = self.band_width
        self._hi = self.side - self.band_width
        span = range(self._lo, self._hi + 1)
        self.interior: tuple[tuple[int, int], ...] = tuple((x, y) for x in span for y in span)
        n = self.side
        # _goal_dir[dx + n][dy + n]: compass index of the offset (dx, dy), -1 for (0, 0).
        self._goal_dir = [
            [_or_minus_one(direction_index((dx, dy))) for dy in range(-n, n + 1)]
            for dx in range(-n, n + 1)
        ]
        # _penalty_dir[x][y]: compass index of the nearest band (interior points only).
        self._penalty_dir = [[-1] * (n + 1) for _ in range(n + 1)]
        for x, y in self.interior:
            self._penalty_dir[x][y] = self._penalty_direction(x, y)
        self._distances: dict[tuple[int, int], dict[tuple[int, int], int]] = {}
        self._x = self._y = self._gx = self._gy = self._lo
        self._state = 0
        self._steps = self._displacements = self._penalty_hits = 0
        self._done = True

    # ---------------------------------------------------------------- geometry
    def in_band(self, position: Position) -> bool:
        """Whether a point lies in the penalty band: nearer than ``band_width - 1/2`` to
        the square's edge (on the lattice: less than ``band_width`` from it)."""
        x, y = position
        lo, hi = self._lo - 0.5, self._hi + 0.5
        return not (lo <= x <= hi and lo <= y <= hi)

    def _penalty_direction(self, x: float, y: float) -> int:
        """Compass index of the nearest band from a point outside it (module doc)."""
        lo, hi = self._lo - 1, self._hi + 1  # the band's innermost lattice rows/columns
        gaps = (hi - x, y - lo, x - lo, hi - y)  # to the N, E, S, W bands
        nearest = min(gaps)
        mask = (
            (gaps[0] == nearest)
            | (gaps[1] == nearest) << 1
            | (gaps[2] == nearest) << 2
            | (gaps[3] == nearest) << 3
        )
        return _TIE_DIRECTION[mask]

    def nearest_penalty_vector(self, position: Position) -> Position:
        """Vector from a point outside the band toward its nearest band row (module doc)."""
        x, y = position
        if self.in_band(position):
            return (0, 0)
        lo, hi = self._lo - 1, self._hi + 1
        nearest = min(hi - x, y - lo, x - lo, hi - y)
        ux, uy = ACTION_DISPLACEMENTS[self._penalty_direction(x, y)]
        return (ux * nearest, uy * nearest)

    def state_of(self, position: Position, goal: Position) -> int:
        """State index of the CoM at ``position`` with the goal at ``goal``."""
        x, y = position
        if self.in_band(position):
            return PENALTY
        dx, dy = goal[0] - x, goal[1] - y
        if math.hypot(dx, dy) <= self.goal_tolerance:
            return GOAL
        return direction_index((dx, dy)) * NUM_DIRECTIONS + self._penalty_direction(x, y)

    def distances(self, goal: Position) -> dict[tuple[int, int], int]:
        """Fewest moves to ``goal`` from every interior lattice point, on paths that never
        enter the band (no slip, no noise); cached, do not modify."""
        self._check_interior(goal, "goal")
        goal = (int(goal[0]), int(goal[1]))
        table = self._distances.get(goal)
        if table is None:
            table = self._distances[goal] = lattice_distances(goal, lambda q: not self.in_band(q))
        return table

    def optimal_steps(self, start: Position, goal: Position) -> int:
        """Fewest moves from ``start`` to ``goal``: :meth:`distances`."""
        self._check_interior(start, "start")
        return self.distances(goal)[(int(start[0]), int(start[1]))]

    def random_pair(self, rng: np.random.Generator) -> tuple[Position, Position]:
        """A uniformly random (start, goal) pair of distinct interior points."""
        count = len(self.interior)
        i = int(rng.integers(count))
        j = int(rng.integers(count - 1))
        return self.interior[i], self.interior[j + (j >= i)]

    # ---------------------------------------------------------------- gymnasium API
    @property
    def position(self) -> Position:
        """The CoM's current point."""
        return (self._x, self._y)

    @property
    def goal(self) -> Position:
        """The goal point of the current episode."""
        return (self._gx, self._gy)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode; ``options`` may give ``start`` and/or ``goal`` (interior,
        distinct); what is missing is drawn uniformly from ``self.np_random``."""
        super().reset(seed=seed)
        options = options or {}
        start, goal = options.get("start"), options.get("goal")
        if start is None or goal is None:
            rng = self.np_random
            if start is None and goal is None:
                start, goal = self.random_pair(rng)
            elif start is None:
                others = [p for p in self.interior if p != tuple(goal)]
                start = others[int(rng.integers(len(others)))]
            else:
                others = [p for p in self.interior if p != tuple(start)]
                goal = others[int(rng.integers(len(others)))]
        self._check_interior(start, "start")
        self._check_interior(goal, "goal")
        if tuple(start) == tuple(goal):
            raise ValueError(f"start and goal must differ, both are {tuple(start)}")
        self._x, self._y = int(start[0]), int(start[1])
        self._gx, self._gy = int(goal[0]), int(goal[1])
        self._steps = self._displacements = self._penalty_hits = 0
        self._done = False
        x, y, n = self._x, self._y, self.side  # distinct interior lattice points: the tables
        g = self._goal_dir[self._gx - x + n][self._gy - y + n]
        self._state = g * NUM_DIRECTIONS + self._penalty_dir[x][y]
        return self._state, self._info(False, self._state)

    def step(self, action: int):
        """Apply one action (0..7); returns ``(obs, reward, terminated, truncated, info)``."""
        if self._done:
            raise RuntimeError("episode is over: call reset()")
        a = int(action)
        if not 0 <= a < NUM_ACTIONS:
            raise ValueError(f"action must be in 0..7, got {action!r}")
        state, reward, punished, terminated = self._advance(a, self.np_random)
        truncated = not terminated and self._steps >= self.max_steps
        self._done = terminated or truncated
        info = self._info(punished, PENALTY if punished else state)
        return state, reward, terminated, truncated, info

    def _advance(self, action: int, rng: np.random.Generator) -> tuple[int, float, bool, bool]:
        """Execute one move (module doc) with ``rng`` for slip and noise; updates position
        and counters. Returns (next state, reward, punished, reached the goal)."""
        slip = self.slip
        if slip > 0.0:
            u = rng.random()
            if u < slip:
                action = (action + (1 if u < 0.5 * slip else NUM_ACTIONS - 1)) % NUM_ACTIONS
        dx, dy = ACTION_DISPLACEMENTS[action]
        self._steps += 1
        x, y, gx, gy = self._x, self._y, self._gx, self._gy
        sigma = self.position_noise
        if sigma > 0.0:
            dx += sigma * rng.standard_normal()
            dy += sigma * rng.standard_normal()
            t_band = _exit_fraction(x, y, dx, dy, self._lo - 0.5, self._hi + 0.5)
            t_goal = _entry_fraction(x - gx, y - gy, dx, dy, self.goal_tolerance)
            punished = t_band < t_goal
            reached = not punished and t_goal <= 1.0
        else:  # the lattice: the band and the goal are decided by the end point
            nx, ny = x + dx, y + dy
            lo, hi = self._lo, self._hi
            punished = not (lo <= nx <= hi and lo <= ny <= hi)
            reached = nx == gx and ny == gy
            if reached:
                t_goal = 1.0 - self.goal_tolerance / math.hypot(dx, dy)
        if punished:  # into the band, then back out by the reverse move
            self._displacements += 2
            self._penalty_hits += 1
            return self._state, REWARD_PENALTY, True, False
        self._displacements += 1
        if reached:  # stops where it enters the goal region, as the robot does
            self._x, self._y = x + t_goal * dx, y + t_goal * dy
            self._state = GOAL
            return GOAL, REWARD_GOAL, False, True
        self._x, self._y = x + dx, y + dy
        if sigma > 0.0:  # outside the goal region (it was not entered) and the band
            x, y = self._x, self._y  # compass.direction_index of (gx - x, gy - y), inlined
            g = int(math.floor((math.degrees(math.atan2(y - gy, gx - x)) + 22.5) / 45.0)) % 8
            self._state = g * NUM_DIRECTIONS + self._penalty_direction(x, y)
        else:
            x, y = self._x, self._y
            g = self._goal_dir[gx - x + self.side][gy - y + self.side]
            self._state = g * NUM_DIRECTIONS + self._penalty_dir[x][y]
        return self._state, REWARD_STEP, False, False

    def _info(self, punished: bool, transition_state: int) -> dict:
        return {
            "position": (self._x, self._y),
            "goal": (self._gx, self._gy),
            "punished": punished,
            "transition_state": transition_state,
            "steps": self._steps,
            "displacements": self._displacements,
            "penalty_hits": self._penalty_hits,
        }

    def _check_interior(self, position: Sequence[int], what: str) -> None:
        try:
            x, y = (int(v) for v in position)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{what} must be a point (x, y), got {position!r}") from exc
        if self.in_band((x, y)) or not (0 <= x <= self.side and 0 <= y <= self.side):
            raise ValueError(
                f"{what} {tuple(position)} is not an interior point of side {self.side}"
            )


def check_world(slip: float, position_noise: float, goal_tolerance: float) -> None:
    """Raise ``ValueError`` unless ``0 <= slip <= 1``, ``position_noise >= 0`` (finite) and
    ``0 < goal_tolerance < MAX_GOAL_TOLERANCE``."""
    if not 0.0 <= slip <= 1.0:
        raise ValueError(f"slip must be in [0, 1], got {slip!r}")
    if not 0.0 <= position_noise < math.inf:
        raise ValueError(f"position_noise must be finite and >= 0, got {position_noise!r}")
    if not 0.0 < goal_tolerance < MAX_GOAL_TOLERANCE:
        raise ValueError(
            f"goal_tolerance must be in (0, {MAX_GOAL_TOLERANCE:.4f}), got {goal_tolerance!r}"
        )


def _exit_fraction(x: float, y: float, dx: float, dy: float, lo: float, hi: float) -> float:
    """Fraction of the move (x, y) -> (x + dx, y + dy) at which it leaves the square
    ``[lo, hi]^2`` it starts in; ``inf`` if it stays inside."""
    t = math.inf
    for p, d in ((x, dx), (y, dy)):
        if p + d > hi:
            t = min(t, (hi - p) / d)
        elif p + d < lo:
            t = min(t, (lo - p) / d)
    return t


def _entry_fraction(wx: float, wy: float, dx: float, dy: float, radius: float) -> float:
    """Fraction of a move by (dx, dy), starting at offset (wx, wy) from the goal and
    outside its region, at which it enters the disc of ``radius``; ``inf`` if it does not
    within the move."""
    a = dx * dx + dy * dy
    b = wx * dx + wy * dy
    c = wx * wx + wy * wy - radius * radius
    disc = b * b - a * c
    if disc < 0.0 or b >= 0.0:
        return math.inf
    t = (-b - math.sqrt(disc)) / a
    return t if t <= 1.0 else math.inf


def _or_minus_one(direction: int | None) -> int:
    return -1 if direction is None else direction


# -------------------------------------------------------------------- episodes
@dataclass(frozen=True)
class EpisodeResult:
    """Outcome of one episode."""

    reached_goal: bool
    truncated: bool
    steps: int  # actions taken
    displacements: int  # point moves: a punished step counts two (in and back out)
    penalty_hits: int
    path: tuple[Position, ...] = ()  # the CoM after each action, from the start (if recorded)


def run_episode(
    env: SupportSquareEnv,
    agent: ApproximateQAgent,
    start: Position,
    goal: Position,
    *,
    learn: bool = True,
    greedy: bool = False,
    rng: np.random.Generator | None = None,
    reference: bool = False,
    record_path: bool = False,
) -> EpisodeResult:
    """One episode from ``start`` to ``goal``: epsilon-greedy (or greedy) acting, learning
    online from every transition if ``learn``. ``rng`` (default the agent's) drives the
    agent; the world's slips and noise come from ``env.np_random``. ``record_path`` keeps
    the CoM's points in the result.

    For the exact classes :class:`SupportSquareEnv` and :class:`ApproximateQAgent` this runs
    a fused loop that does, bit for bit, what ``env.step``, ``agent.act`` and
    ``agent.update`` do (faster; the tests check they agree); ``reference=True`` forces the
    plain loop through the public methods.
    """
    gen = rng if rng is not None else agent.rng
    if not reference and type(env) is SupportSquareEnv and type(agent) is ApproximateQAgent:
        return _fused_episode(env, agent, start, goal, learn, greedy, gen, record_path)
    state, info = env.reset(options={"start": start, "goal": goal})
    path = [info["position"]]
    act = agent.greedy_action if greedy else agent.act
    while True:
        action = act(state, gen)
        next_state, reward, terminated, truncated, info = env.step(action)
        if record_path:
            path.append(info["position"])
        if learn:
            agent.update(state, action, reward, info["transition_state"], info["punished"])
        state = next_state
        if terminated or truncated:
            return EpisodeResult(
                reached_goal=terminated,
                truncated=truncated,
                steps=info["steps"],
                displacements=info["displacements"],
                penalty_hits=info["penalty_hits"],
                path=tuple(path) if record_path else (),
            )


def _fused_episode(
    env: SupportSquareEnv,
    agent: ApproximateQAgent,
    start: Position,
    goal: Position,
    learn: bool,
    greedy: bool,
    gen: np.random.Generator,
    record_path: bool,
) -> EpisodeResult:
    """``run_episode`` with agent.act and agent.update inlined around the world's own move
    (same arithmetic, same order of random draws)."""
    state, _ = env.reset(options={"start": start, "goal": goal})
    path = [env.position]
    advance, world_rng, max_steps = env._advance, env.np_random, env.max_steps
    params = agent.parameters
    epsilon = 0.0 if greedy else params.epsilon
    gamma, bonus_k = params.gamma, params.exploration_bonus
    w = agent._w
    visits, punished_counts = agent._visits, agent._punished
    flag, bonus, rates = agent._flag, agent._bonus, agent._rates
    learning_rate = params.learning_rate
    random, integers = gen.random, gen.integers
    combos = _COMBO
    steps = 0
    while True:
        # agent.act / agent.greedy_action
        if epsilon > 0.0 and random() < epsilon:
            action = int(integers(NUM_ACTIONS))
        else:
            w0, w1, w2, w3, w4 = w
            values = (w0 + w2, w0 + w3, w1 + w2, w1 + w3)
            base = state * NUM_ACTIONS
            q = [
                values[c] + w4 if flag[base + a] else values[c]
                for a, c in enumerate(combos[state // NUM_DIRECTIONS])
            ]
            best = max(q)
            if q.count(best) == 1:
                action = q.index(best)
            else:
                ties = [a for a in range(NUM_ACTIONS) if q[a] == best]
                action = ties[int(integers(len(ties)))]
        next_state, reward, punished, terminated = advance(action, world_rng)
        steps += 1
        if record_path:
            path.append((env._x, env._y))
        # agent.update
        if learn:
            combo = combos[state // NUM_DIRECTIONS][action]
            sagittal, frontal = combo < 2, combo % 2 == 0
            i = state * NUM_ACTIONS + action
            q_sa = (
                (w[0] if sagittal else w[1])
                + (w[2] if frontal else w[3])
                + (w[4] if punished else 0.0)
            )
            if punished or terminated:
                target = reward
            else:
                w0, w1, w2, w3, w4 = w
                values = (w0 + w2, w0 + w3, w1 + w2, w1 + w3)
                base = next_state * NUM_ACTIONS
                best = max(
                    [
                        (values[c] + w4 if flag[base + a] else values[c]) + bonus[base + a]
                        for a, c in enumerate(combos[next_state // NUM_DIRECTIONS])
                    ]
                )
                target = reward + gamma * best
            difference = target - q_sa
            n = visits[i]
            if n >= len(rates):
                rates.extend(learning_rate(m) for m in range(len(rates), 2 * n + 64))
            add_step(w, rates[n] * difference, sagittal, frontal, punished)
            record_visit(visits, punished_counts, flag, bonus, i, punished, bonus_k)
        state = next_state
        if terminated or steps >= max_steps:
            break
    env._done = True
    return EpisodeResult(
        reached_goal=terminated,
        truncated=not terminated,
        steps=steps,
        displacements=env._displacements,
        penalty_hits=env._penalty_hits,
        path=tuple(path) if record_path else (),
    )


def path_area(path: Sequence[Position], start: Position, goal: Position) -> float:
    """Area [units^2] between a CoM path and the straight segment from ``start`` to
    ``goal`` (the measure of the thesis' Fig. 34): the path, closed at the goal, is cut
    where it crosses the segment's line and the areas of the pieces are added unsigned.
    0 for a path along the segment."""
    sx, sy = float(start[0]), float(start[1])
    ex, ey = float(goal[0]) - sx, float(goal[1]) - sy
    length = math.hypot(ex, ey)
    if length == 0.0:
        raise ValueError("start and goal must differ")
    ex, ey = ex / length, ey / length
    # (u, v): along the segment and to its left
    points = [((x - sx) * ex + (y - sy) * ey, (y - sy) * ex - (x - sx) * ey) for x, y in path]
    points.append((length, 0.0))
    total = piece = 0.0
    for (u0, v0), (u1, v1) in zip(points, points[1:], strict=False):
        if v0 * v1 < 0.0:  # crosses the line: close this piece at the crossing
            uc = u0 + (u1 - u0) * v0 / (v0 - v1)
            piece += 0.5 * v0 * (uc - u0)
            total += abs(piece)
            piece = 0.5 * v1 * (u1 - uc)
        else:
            piece += 0.5 * (v0 + v1) * (u1 - u0)
        if v1 == 0.0:  # on the line: a piece ends here
            total += abs(piece)
            piece = 0.0
    return total + abs(piece)


# -------------------------------------------------------------------- curriculum
def greedy_path(env: SupportSquareEnv, agent: ApproximateQAgent, start, goal):
    """The agent's greedy path from start to goal (no learning): (positions (k, 2),
    the last step's info)."""
    state, info = env.reset(options={"start": start, "goal": goal})
    path, done = [info["position"]], False
    while not done:
        state, _, terminated, truncated, info = env.step(agent.greedy_action(state))
        path.append(info["position"])
        done = terminated or truncated
    return np.array(path), info


def curriculum_pairs(side: int, band_width: int = 1) -> list[tuple[Position, Position]]:
    """The curriculum's (start, goal) set at one side: all ordered pairs of distinct
    *anchor* points, the anchors being ``{lo, mid, hi}^2`` with ``lo``/``hi`` the interior's
    first/last coordinate and ``mid = (lo + hi) // 2`` (corners, edge midpoints and centre of
    the interior: 72 pairs, or 12 at side 3 where the interior is 2 x 2)."""
    lo, hi = band_width, side - band_width
    if hi <= lo:
        raise ValueError(f"side {side} has fewer than two interior points per axis")
    coords = sorted({lo, (lo + hi) // 2, hi})
    anchors = [(x, y) for x in coords for y in coords]
    return [(s, g) for s in anchors for g in anchors if s != g]


class PretrainingWarning(RuntimeWarning):
    """Pre-training stopped at ``max_sweeps`` before its weights settled."""


@dataclass(frozen=True)
class CurriculumConfig:
    """Parameters of :func:`pretrain_curriculum` (module doc); the world's are those of
    :class:`SupportSquareEnv`."""

    start_side: int = 3  # side of the first, smallest world [units]
    side_increment: int = 3  # growth after each sweep that reached every goal [units]
    final_side: int = 9  # the largest training world: growth stops there [units]
    weight_change_tolerance: float = 0.05  # converged: max |change of a weight| over a sweep
    max_sweeps: int = 200  # give up (unconverged, with a PretrainingWarning) after this
    band_width: int = 1  # penalty band width of every world [units]
    slip: float = 0.0  # probability that a move goes to a neighbouring direction
    position_noise: float = 0.0  # standard deviation of each move's error per axis [units]
    goal_tolerance: float = 0.5  # radius of the goal region [units]

    def __post_init__(self) -> None:
        if not 2 * self.band_width + 1 <= self.start_side <= self.final_side:
            raise ValueError("need 2 band_width + 1 <= start_side <= final_side")
        if self.side_increment < 1 or self.max_sweeps < 1:
            raise ValueError("side_increment and max_sweeps must be >= 1")
        if not self.weight_change_tolerance >= 0.0:
            raise ValueError("weight_change_tolerance must be >= 0")
        check_world(self.slip, self.position_noise, self.goal_tolerance)

    def world(self, side: int, rng: np.random.Generator | None = None) -> SupportSquareEnv:
        """The world of one side with this configuration's band, slip, noise and goal."""
        return SupportSquareEnv(
            side,
            band_width=self.band_width,
            slip=self.slip,
            position_noise=self.position_noise,
            goal_tolerance=self.goal_tolerance,
            rng=rng,
        )


@dataclass
class CurriculumResult:
    """What a pre-training did."""

    converged: bool = False
    sweeps: int = 0
    episodes: int = 0
    steps: int = 0  # actions taken
    displacements: int = 0  # point moves (a punished action counts two)
    final_side: int = 0
    sides: list[int] = field(default_factory=list)  # the side of each sweep
    weight_changes: list[float] = field(default_factory=list)  # max |dw| of each sweep
    all_reached: list[bool] = field(default_factory=list)  # whether each sweep succeeded


def pretrain_curriculum(
    agent: ApproximateQAgent,
    config: CurriculumConfig | None = None,
    rng: np.random.Generator | None = None,
) -> CurriculumResult:
    """Pre-train ``agent`` in growing worlds (module doc); ``rng`` (default the agent's)
    shuffles each sweep, drives the agent and draws the worlds' slips and noise. Warns
    (:class:`PretrainingWarning`) if it ends at ``max_sweeps`` unconverged."""
    config = config if config is not None else CurriculumConfig()
    gen = rng if rng is not None else agent.rng
    result = CurriculumResult()
    side = config.start_side
    envs: dict[int, SupportSquareEnv] = {}
    while result.sweeps < config.max_sweeps:
        env = envs.get(side)
        if env is None:
            env = envs[side] = config.world(side, gen)
        pairs = curriculum_pairs(side, config.band_width)
        order = gen.permutation(len(pairs))
        before = agent.weights
        reached_all = True
        for i in order:
            start, goal = pairs[int(i)]
            episode = run_episode(env, agent, start, goal, rng=gen)
            result.episodes += 1
            result.steps += episode.steps
            result.displacements += episode.displacements
            reached_all = reached_all and episode.reached_goal
        change = max(abs(a - b) for a, b in zip(agent.weights, before, strict=True))
        result.sweeps += 1
        result.sides.append(side)
        result.weight_changes.append(change)
        result.all_reached.append(reached_all)
        result.final_side = side
        if reached_all:
            if change <= config.weight_change_tolerance:
                result.converged = True
                break
            side = min(side + config.side_increment, config.final_side)
    if not result.converged:
        warnings.warn(
            f"curriculum pre-training did not converge in {result.sweeps} sweeps (last "
            f"weight change {result.weight_changes[-1]:.3g} > tolerance "
            f"{config.weight_change_tolerance:g}); the agent is used as it is",
            PretrainingWarning,
            stacklevel=2,
        )
    return result

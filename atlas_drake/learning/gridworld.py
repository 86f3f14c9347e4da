"""The scaled support-polygon environment and the curriculum (THESIS.md sections 6-7).

**Environment.** The support polygon scaled to a square of side ``N`` displacement units:
the CoM is a lattice point ``(x, y)`` with ``0 <= x, y <= N`` (x north, y west, as in
:mod:`.compass`), moved by the actions' unit displacements. The **penalty band** is the
polygon's edge: every point less than ``band_width`` (default 1) from it, i.e. with
``min(x, N - x, y, N - y) < band_width``; by default just the boundary points. The rest is
the **interior**, ``band_width <= x, y <= N - band_width``, where starts and goals lie
(side 3: 2 x 2 points; side 10: 9 x 9). The goal region is the goal point itself.

One step with action ``a``:

* into the band: reward -10, the agent is punished and the reverse action is executed
  (the point goes back where it was: two displacements); the episode goes on and ``info``
  says ``punished=True``, ``transition_state=PENALTY`` (the terminal state learners use);
* onto the goal: reward +20, ``terminated=True``, observation ``GOAL``;
* otherwise: reward -0.001;
* ``truncated=True`` once ``max_steps`` steps were taken without reaching the goal
  (default ``2 (N + 1)^2``: 242 at side 10).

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
by 3, capped at the test side 10 (3, 6, 9, 10). A cap of ``max_sweeps`` sweeps ends it
unconverged. "Direct" learning is the same agent, from zero weights, in the side-10 world.
"""

from __future__ import annotations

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


Position = tuple[int, int]

# Unit vectors toward each edge's band, in the tie-break order N, E, S, W.
_EDGE_VECTORS: tuple[Position, ...] = ((1, 0), (0, -1), (-1, 0), (0, 1))


def default_max_steps(side: int) -> int:
    """Step limit of an episode in a world of this side: ``2 (side + 1)^2``."""
    return 2 * (side + 1) ** 2


class SupportSquareEnv(_EnvBase):
    """The scaled support polygon (module doc), with gymnasium's API."""

    metadata = {"render_modes": []}

    def __init__(self, side: int = 10, *, band_width: int = 1, max_steps: int | None = None):
        if side < 2 * band_width + 1 or band_width < 1:
            raise ValueError(
                f"need band_width >= 1 and side >= 2 band_width + 1 (two interior points "
                f"per axis), got side={side}, band_width={band_width}"
            )
        self.side = int(side)
        self.band_width = int(band_width)
        self.max_steps = default_max_steps(self.side) if max_steps is None else int(max_steps)
        if self.max_steps < 1:
            raise ValueError(f"max_steps must be >= 1, got {max_steps}")
        self.render_mode = None
        self.action_space = Discrete(NUM_ACTIONS)
        self.observation_space = Discrete(NUM_STATES)
        self._lo = self.band_width
        self._hi = self.side - self.band_width
        span = range(self._lo, self._hi + 1)
        self.interior: tuple[Position, ...] = tuple((x, y) for x in span for y in span)
        n = self.side
        # _goal_dir[dx + n][dy + n]: compass index of the offset (dx, dy), -1 for (0, 0).
        self._goal_dir = [
            [_or_minus_one(direction_index((dx, dy))) for dy in range(-n, n + 1)]
            for dx in range(-n, n + 1)
        ]
        # _penalty_dir[x][y]: compass index of the nearest band (interior points only).
        self._penalty_dir = [[-1] * (n + 1) for _ in range(n + 1)]
        for x, y in self.interior:
            self._penalty_dir[x][y] = direction_index(self.nearest_penalty_vector((x, y)))
        self._distances: dict[Position, dict[Position, int]] = {}
        self._x = self._y = self._gx = self._gy = self._lo
        self._steps = self._displacements = self._penalty_hits = 0
        self._done = True

    # ---------------------------------------------------------------- geometry
    def in_band(self, position: Position) -> bool:
        """Whether a point of the square lies in the penalty band."""
        x, y = position
        return not (self._lo <= x <= self._hi and self._lo <= y <= self._hi)

    def nearest_penalty_vector(self, position: Position) -> Position:
        """Vector from an interior point toward its nearest band point (module doc)."""
        x, y = position
        if self.in_band(position):
            return (0, 0)
        lo, hi = self._lo - 1, self._hi + 1  # the band's innermost rows/columns
        gaps = (hi - x, y - lo, x - lo, hi - y)  # to the N, E, S, W bands
        nearest = min(gaps)
        tied = [v for v, gap in zip(_EDGE_VECTORS, gaps, strict=True) if gap == nearest]
        sx, sy = sum(v[0] for v in tied), sum(v[1] for v in tied)
        ux, uy = (sx, sy) if (sx, sy) != (0, 0) else tied[0]
        return (ux * nearest, uy * nearest)

    def state_of(self, position: Position, goal: Position) -> int:
        """State index of the CoM at ``position`` with the goal at ``goal``."""
        x, y = position
        if self.in_band(position):
            return PENALTY
        g = self._goal_dir[goal[0] - x + self.side][goal[1] - y + self.side]
        if g < 0:
            return GOAL
        return g * NUM_DIRECTIONS + self._penalty_dir[x][y]

    def optimal_steps(self, start: Position, goal: Position) -> int:
        """Fewest moves from ``start`` to ``goal`` on the 8-connected interior (no band)."""
        self._check_interior(start, "start")
        self._check_interior(goal, "goal")
        table = self._distances.get(goal)
        if table is None:
            table = {goal: 0}
            queue = deque([goal])
            while queue:
                px, py = queue.popleft()
                d = table[(px, py)] + 1
                for dx, dy in ACTION_DISPLACEMENTS:
                    q = (px + dx, py + dy)
                    if q not in table and not self.in_band(q):
                        table[q] = d
                        queue.append(q)
            self._distances[goal] = table
        return table[tuple(start)]

    def random_pair(self, rng: np.random.Generator) -> tuple[Position, Position]:
        """A uniformly random (start, goal) pair of distinct interior points."""
        count = len(self.interior)
        i = int(rng.integers(count))
        j = int(rng.integers(count - 1))
        return self.interior[i], self.interior[j + (j >= i)]

    # ---------------------------------------------------------------- gymnasium API
    @property
    def position(self) -> Position:
        """The CoM's current lattice point."""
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
        state = self.state_of((self._x, self._y), (self._gx, self._gy))
        return state, self._info(False, state)

    def step(self, action: int):
        """Apply one action (0..7); returns ``(obs, reward, terminated, truncated, info)``."""
        if self._done:
            raise RuntimeError("episode is over: call reset()")
        a = int(action)
        if not 0 <= a < NUM_ACTIONS:
            raise ValueError(f"action must be in 0..7, got {action!r}")
        dx, dy = ACTION_DISPLACEMENTS[a]
        x, y = self._x + dx, self._y + dy
        self._steps += 1
        terminated = False
        lo, hi = self._lo, self._hi
        if not (lo <= x <= hi and lo <= y <= hi):  # into the band, then back out
            punished = True
            reward = REWARD_PENALTY
            self._displacements += 2
            self._penalty_hits += 1
            x, y = self._x, self._y
        else:
            punished = False
            self._displacements += 1
            self._x, self._y = x, y
            if x == self._gx and y == self._gy:
                reward = REWARD_GOAL
                terminated = True
            else:
                reward = REWARD_STEP
        if terminated:
            state = GOAL
        else:
            g = self._goal_dir[self._gx - x + self.side][self._gy - y + self.side]
            state = g * NUM_DIRECTIONS + self._penalty_dir[x][y]
        truncated = not terminated and self._steps >= self.max_steps
        self._done = terminated or truncated
        info = self._info(punished, PENALTY if punished else state)
        return state, reward, terminated, truncated, info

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
) -> EpisodeResult:
    """One episode from ``start`` to ``goal``: epsilon-greedy (or greedy) acting, learning
    online from every transition if ``learn``. ``rng`` defaults to the agent's.

    For the exact classes :class:`SupportSquareEnv` and :class:`ApproximateQAgent` this runs
    a fused loop that does, bit for bit, what ``env.step``, ``agent.act`` and
    ``agent.update`` do (about 2.5x faster; the tests check they agree); ``reference=True``
    forces the plain loop through the public methods.
    """
    gen = rng if rng is not None else agent.rng
    if not reference and type(env) is SupportSquareEnv and type(agent) is ApproximateQAgent:
        return _fused_episode(env, agent, start, goal, learn, greedy, gen)
    state, _ = env.reset(options={"start": start, "goal": goal})
    act = agent.greedy_action if greedy else agent.act
    while True:
        action = act(state, gen)
        next_state, reward, terminated, truncated, info = env.step(action)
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
            )


def _fused_episode(
    env: SupportSquareEnv,
    agent: ApproximateQAgent,
    start: Position,
    goal: Position,
    learn: bool,
    greedy: bool,
    gen: np.random.Generator,
) -> EpisodeResult:
    """``run_episode`` with env.step, agent.act and agent.update inlined (same arithmetic,
    same order of random draws)."""
    state, _ = env.reset(options={"start": start, "goal": goal})
    lo, hi, side = env._lo, env._hi, env.side
    goal_dir, penalty_dir = env._goal_dir, env._penalty_dir
    gx, gy, x, y = env._gx, env._gy, env._x, env._y
    max_steps = env.max_steps
    params = agent.parameters
    epsilon = 0.0 if greedy else params.epsilon
    gamma, bonus_k = params.gamma, params.exploration_bonus
    w = agent._w
    visits, punished_counts = agent._visits, agent._punished
    flag, bonus, rates = agent._flag, agent._bonus, agent._rates
    learning_rate = params.learning_rate
    random, integers = gen.random, gen.integers
    combos, displacements_of = _COMBO, ACTION_DISPLACEMENTS
    steps = displacements = hits = 0
    terminated = False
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
        # env.step
        steps += 1
        dx, dy = displacements_of[action]
        nx, ny = x + dx, y + dy
        if not (lo <= nx <= hi and lo <= ny <= hi):
            punished = True
            reward = REWARD_PENALTY
            displacements += 2
            hits += 1
            next_state = state
        else:
            punished = False
            displacements += 1
            x, y = nx, ny
            if x == gx and y == gy:
                reward = REWARD_GOAL
                terminated = True
                next_state = GOAL
            else:
                reward = REWARD_STEP
                g = goal_dir[gx - x + side][gy - y + side]
                next_state = g * NUM_DIRECTIONS + penalty_dir[x][y]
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
    env._x, env._y = x, y
    env._steps, env._displacements, env._penalty_hits = steps, displacements, hits
    env._done = True
    return EpisodeResult(
        reached_goal=terminated,
        truncated=not terminated,
        steps=steps,
        displacements=displacements,
        penalty_hits=hits,
    )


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


@dataclass(frozen=True)
class CurriculumConfig:
    """Parameters of :func:`pretrain_curriculum` (module doc)."""

    start_side: int = 3  # side of the first, smallest world
    side_increment: int = 3  # growth after each sweep that reached every goal
    final_side: int = 10  # the test side: growth stops there
    weight_change_tolerance: float = 0.05  # converged: max |change of a weight| over a sweep
    max_sweeps: int = 200  # give up (unconverged) after this many sweeps
    band_width: int = 1  # penalty band width of every world

    def __post_init__(self) -> None:
        if not 2 * self.band_width + 1 <= self.start_side <= self.final_side:
            raise ValueError("need 2 band_width + 1 <= start_side <= final_side")
        if self.side_increment < 1 or self.max_sweeps < 1:
            raise ValueError("side_increment and max_sweeps must be >= 1")
        if not self.weight_change_tolerance >= 0.0:
            raise ValueError("weight_change_tolerance must be >= 0")


@dataclass
class CurriculumResult:
    """What a pre-training did."""

    converged: bool = False
    sweeps: int = 0
    episodes: int = 0
    steps: int = 0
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
    shuffles each sweep and drives the agent."""
    config = config if config is not None else CurriculumConfig()
    gen = rng if rng is not None else agent.rng
    result = CurriculumResult()
    side = config.start_side
    envs: dict[int, SupportSquareEnv] = {}
    while result.sweeps < config.max_sweeps:
        env = envs.get(side)
        if env is None:
            env = envs[side] = SupportSquareEnv(side, band_width=config.band_width)
        pairs = curriculum_pairs(side, config.band_width)
        order = gen.permutation(len(pairs))
        before = agent.weights
        reached_all = True
        for i in order:
            start, goal = pairs[int(i)]
            episode = run_episode(env, agent, start, goal, rng=gen)
            result.episodes += 1
            result.steps += episode.steps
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
    return result

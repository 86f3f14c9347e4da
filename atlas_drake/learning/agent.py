"""Approximate Q-learning with the thesis' five binary features.

``Q(s, a) = w . f(s, a)`` over the 512 Q-states (64 non-terminal states x 8 actions).

**Features.** Let ``(gx, gy)`` be the unit displacement of the goal's compass direction in
state ``s`` (``ACTION_DISPLACEMENTS[goal_direction]``: each component -1, 0 or +1; x north,
y west) and ``(ax, ay)`` the signs of the action's displacement components. Then

1. ``sagittal_toward_goal``  = 1 if ``ax == gx`` else 0: the action moves north when the goal
   is to the north (N, NE, NW), south when it is to the south, and not at all along x when
   the goal is due east or west (a zero component is right only against a zero component);
2. ``sagittal_away_from_goal`` = 1 - feature 1;
3. ``frontal_toward_goal`` = 1 if ``ay == gy`` else 0 (the same rule along y);
4. ``frontal_away_from_goal`` = 1 - feature 3;
5. ``punished`` = 1 if the action leads into the penalty band.

So the action equal to the goal's compass direction is the only one with features 1 and 3
both set. Feature 5 has one meaning, "(s, a) leads to a punishment", read two ways:

* in an update, it is the observed outcome of the transition being learned from (the
  ``punished`` argument of :meth:`ApproximateQAgent.update`);
* at decision time (acting, and the ``max`` over next actions in an update target) it is the
  agent's *punishment memory*: 1 iff ``(s, a)`` has been tried at least once and was
  punished in at least half of its tries (``2 * punished_count >= visit_count > 0``).

The memory uses only the state index and the ``punished`` flags the agent was given, so it
works identically in the grid world (punished = entered the band) and on the robot
(punished = the safety layer vetoed the move or the CoM entered the band).

**Update** (eq. 67 with the exploration function of eq. 61)::

    target     = r                                              if punished or s' terminal
               = r + gamma * max_a' [Q(s', a') + k / max(N(s', a'), 1)]   otherwise
    difference = target - w . f_observed(s, a)
    w         += alpha(N(s, a)) * difference * f_observed(s, a)

A punished transition ends in the terminal PENALTY state (its max is 0), whatever state the
CoM is in after the forced reverse move or veto. ``N(s, a)`` counts the updates of
``(s, a)``; an unvisited pair gets the bonus of one visit: ``f(u, 0) = u + k``.

**Learning rate**: ``alpha(n) = alpha0 * (1 + n / n_half) ** -power`` with ``n`` the visits
of ``(s, a)`` before this update; defaults ``alpha0 = 0.1``, ``n_half = 10``,
``power = 0.6`` (0.1 at first, 0.024 after 100 visits, 0.0063 after 1000). A power in
(0.5, 1] keeps Robbins-Monro (sum alpha infinite, sum alpha^2 finite): it decreases, but
cautiously.

**Acting**: epsilon-greedy on ``Q`` (default epsilon 0.05); ties among the best actions
are broken uniformly by the injected ``numpy.random.Generator``, as is every random choice.

**On the robot** (the gait planner), per decision::

    s = state_from_vectors(goal - com, nearest_band_point - com, goal_tolerance=tol)
    a = agent.act(s)                       # move the CoM by ACTION_DISPLACEMENTS[a]
    punished = vetoed_by_safety or measured_com_in_band
    s2 = state_from_vectors(...)           # from the CoM after the move (or veto)
    agent.update(s, a, transition_reward(s2 == GOAL, punished), s2, punished)
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from .compass import (
    ACTION_DISPLACEMENTS,
    GOAL,
    NUM_ACTIONS,
    NUM_DIRECTIONS,
    NUM_NONTERMINAL_STATES,
    NUM_STATES,
    PENALTY,
)

FEATURE_NAMES: tuple[str, ...] = (
    "sagittal_toward_goal",
    "sagittal_away_from_goal",
    "frontal_toward_goal",
    "frontal_away_from_goal",
    "punished",
)
NUM_FEATURES = len(FEATURE_NAMES)

REWARD_GOAL = 20.0
REWARD_PENALTY = -10.0
REWARD_STEP = -0.001

FILE_FORMAT = "atlas_drake.learning.ApproximateQAgent"
FILE_FORMAT_VERSION = 1


class AgentFileError(ValueError):
    """An agent file is missing, unreadable, corrupt or of another format/version."""


def transition_reward(reached_goal: bool, punished: bool) -> float:
    """The thesis' reward: -10 if punished, else +20 on reaching the goal, else -0.001."""
    if punished:
        return REWARD_PENALTY
    return REWARD_GOAL if reached_goal else REWARD_STEP


def _sign(value: float) -> int:
    return (value > 0) - (value < 0)


def action_features(
    goal_direction: int, displacement: Sequence[float], punished: bool
) -> tuple[int, int, int, int, int]:
    """The five features (module doc) of a move by ``displacement`` (x north, y west; only
    the component signs matter, so pass the action's nominal displacement) when the goal
    lies in compass direction ``goal_direction``."""
    if not 0 <= goal_direction < NUM_DIRECTIONS:
        raise ValueError(f"goal_direction must be in 0..7, got {goal_direction!r}")
    gx, gy = ACTION_DISPLACEMENTS[goal_direction]
    sagittal = int(_sign(displacement[0]) == gx)
    frontal = int(_sign(displacement[1]) == gy)
    return (sagittal, 1 - sagittal, frontal, 1 - frontal, int(bool(punished)))


# _COMBO[g][a]: which of the four (sagittal, frontal) feature pairs action a has for goal
# direction g: 0 = (1, 1), 1 = (1, 0), 2 = (0, 1), 3 = (0, 0).
_COMBO: tuple[tuple[int, ...], ...] = tuple(
    tuple(
        2 * (1 - f[0]) + (1 - f[2])
        for f in (action_features(g, ACTION_DISPLACEMENTS[a], False) for a in range(NUM_ACTIONS))
    )
    for g in range(NUM_DIRECTIONS)
)


def exploration_bonus(n: int, k: float) -> float:
    """The bonus ``k / n`` of a Q-state visited ``n`` times (``k`` for ``n = 0``): the part
    of the exploration function that the agent adds to each next Q-value in an update."""
    return k / (n if n > 0 else 1)


def exploration_value(u: float, n: int, k: float) -> float:
    """The exploration function ``f(u, n) = u + k / n``, with ``f(u, 0) = u + k``."""
    return u + exploration_bonus(n, k)


@dataclass(frozen=True)
class AgentParameters:
    """Hyper-parameters of :class:`ApproximateQAgent` (see the module doc)."""

    gamma: float = 0.9  # discount factor
    epsilon: float = 0.05  # probability of a uniformly random action when acting
    exploration_bonus: float = 1.0  # k of the exploration function u + k / n
    alpha0: float = 0.1  # learning rate of a first visit
    alpha_half_visits: float = 10.0  # n_half of alpha(n) = alpha0 (1 + n / n_half)^-power
    alpha_power: float = 0.6  # power of that schedule, in (0.5, 1] for Robbins-Monro

    def __post_init__(self) -> None:
        checks = {
            "gamma": 0.0 <= self.gamma <= 1.0,
            "epsilon": 0.0 <= self.epsilon <= 1.0,
            "exploration_bonus": self.exploration_bonus >= 0.0,
            "alpha0": 0.0 < self.alpha0 <= 1.0,
            "alpha_half_visits": self.alpha_half_visits > 0.0,
            "alpha_power": self.alpha_power >= 0.0,
        }
        for name, ok in checks.items():
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and ok):
                raise ValueError(f"invalid agent parameter {name}={value!r}")

    def learning_rate(self, visits: int) -> float:
        """``alpha(n)`` for a Q-state visited ``visits`` times before."""
        return self.alpha0 * (1.0 + visits / self.alpha_half_visits) ** -self.alpha_power


def add_step(w: list, step: float, sagittal: bool, frontal: bool, punished: bool) -> None:
    """``w += step * f(s, a)`` for the 5 binary features (f1/f2 by ``sagittal``, f3/f4
    by ``frontal``, f5 by ``punished``)."""
    w[0 if sagittal else 1] += step
    w[2 if frontal else 3] += step
    if punished:
        w[4] += step


def record_visit(visits, punished_counts, flag, bonus, i: int, punished: bool, k: float) -> None:
    """Counts one more visit of Q-state i (and its punishment) and refreshes the cached
    punishment memory and exploration bonus ``k / n`` of that Q-state."""
    visits[i] += 1
    if punished:
        punished_counts[i] += 1
    flag[i] = 2 * punished_counts[i] >= visits[i]
    bonus[i] = exploration_bonus(visits[i], k)


class ApproximateQAgent:
    """Approximate Q-learning over the 66 compass states and 8 actions (module doc).

    ``rng`` is the generator used for every random choice unless a call passes its own.
    """

    def __init__(
        self,
        *,
        rng: np.random.Generator,
        parameters: AgentParameters | None = None,
        weights: Sequence[float] | None = None,
    ) -> None:
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng must be a numpy.random.Generator")
        self.rng = rng
        self._parameters = parameters if parameters is not None else AgentParameters()
        self._w = [0.0] * NUM_FEATURES
        if weights is not None:
            self.weights = weights
        size = NUM_NONTERMINAL_STATES * NUM_ACTIONS
        self._visits = [0] * size  # N(s, a): updates of (s, a)
        self._punished = [0] * size  # how many of those were punished
        self._refresh_caches()

    def _refresh_caches(self) -> None:
        """Per-Q-state memory flag and exploration bonus, kept in step with the counts."""
        k = self._parameters.exploration_bonus
        self._flag = [
            n > 0 and 2 * p >= n for n, p in zip(self._visits, self._punished, strict=True)
        ]
        self._bonus = [exploration_bonus(n, k) for n in self._visits]
        self._rates: list[float] = []  # alpha(n), tabulated on demand

    # ---------------------------------------------------------------- weights and memory
    @property
    def parameters(self) -> AgentParameters:
        """The hyper-parameters (fixed for the agent's life)."""
        return self._parameters

    @property
    def weights(self) -> tuple[float, ...]:
        """The five feature weights, in ``FEATURE_NAMES`` order."""
        return tuple(self._w)

    @weights.setter
    def weights(self, values: Sequence[float]) -> None:
        w = [float(v) for v in values]
        if len(w) != NUM_FEATURES or not all(math.isfinite(v) for v in w):
            raise ValueError(f"weights must be {NUM_FEATURES} finite numbers, got {values!r}")
        self._w = w

    def visit_count(self, state: int, action: int) -> int:
        """How many updates ``(state, action)`` has had."""
        return self._visits[_qindex(state, action)]

    def punished_count(self, state: int, action: int) -> int:
        """How many of those updates were punished."""
        return self._punished[_qindex(state, action)]

    def predicted_punishment(self, state: int, action: int) -> bool:
        """Decision-time feature 5: punished in at least half of at least one try."""
        return self._flag[_qindex(state, action)]

    # ---------------------------------------------------------------- values and acting
    def features(self, state: int, action: int) -> tuple[int, int, int, int, int]:
        """Decision-time features of ``(state, action)`` (feature 5 from the memory)."""
        i = _qindex(state, action)
        combo = _COMBO[state // NUM_DIRECTIONS][action]
        sagittal, frontal = 1 - combo // 2, 1 - combo % 2
        return (sagittal, 1 - sagittal, frontal, 1 - frontal, int(self._flag[i]))

    def q_value(self, state: int, action: int) -> float:
        """``Q(s, a) = w . f(s, a)`` with decision-time features; 0 for a terminal state."""
        if state in (GOAL, PENALTY):
            return 0.0
        _qindex(state, action)
        return self._q_row(state)[action]

    def q_values(self, state: int) -> list[float]:
        """``Q(s, a)`` for the 8 actions; all 0 for a terminal state."""
        if state in (GOAL, PENALTY):
            return [0.0] * NUM_ACTIONS
        _qindex(state, 0)
        return self._q_row(state)

    def greedy_action(self, state: int, rng: np.random.Generator | None = None) -> int:
        """An action of maximal Q in a non-terminal state; ties broken by the generator."""
        if not 0 <= state < NUM_NONTERMINAL_STATES:
            _qindex(state, 0)
        q = self._q_row(state)
        best = max(q)
        if q.count(best) == 1:
            return q.index(best)
        ties = [a for a in range(NUM_ACTIONS) if q[a] == best]
        gen = rng if rng is not None else self.rng
        return ties[int(gen.integers(len(ties)))]

    def act(self, state: int, rng: np.random.Generator | None = None) -> int:
        """Epsilon-greedy action index (0..7) in a non-terminal state."""
        gen = rng if rng is not None else self.rng
        if not 0 <= state < NUM_NONTERMINAL_STATES:
            _qindex(state, 0)
        epsilon = self.parameters.epsilon
        if epsilon > 0.0 and gen.random() < epsilon:
            return int(gen.integers(NUM_ACTIONS))
        q = self._q_row(state)
        best = max(q)
        if q.count(best) == 1:
            return q.index(best)
        ties = [a for a in range(NUM_ACTIONS) if q[a] == best]
        return ties[int(gen.integers(len(ties)))]

    # ---------------------------------------------------------------- learning
    def update(
        self, state: int, action: int, reward: float, next_state: int, punished: bool
    ) -> float:
        """Learn from one transition (module doc); returns the TD difference.

        ``punished``: the move entered the penalty band or was vetoed for it; such a
        transition is terminal (into PENALTY) whatever ``next_state`` says.
        """
        if not (0 <= state < NUM_NONTERMINAL_STATES and 0 <= action < NUM_ACTIONS):
            _qindex(state, action)
        if not 0 <= next_state < NUM_STATES:
            raise ValueError(f"next_state must be in 0..65, got {next_state!r}")
        i = state * NUM_ACTIONS + action
        p = self.parameters
        w = self._w
        combo = _COMBO[state // NUM_DIRECTIONS][action]
        sagittal, frontal = combo < 2, combo % 2 == 0
        f5 = 1 if punished else 0
        q = (w[0] if sagittal else w[1]) + (w[2] if frontal else w[3]) + (w[4] if f5 else 0.0)
        if f5 or next_state >= NUM_NONTERMINAL_STATES:
            target = reward
        else:
            base = next_state * NUM_ACTIONS
            bonus = self._bonus
            q_next = self._q_row(next_state)
            best = max([q_next[a] + bonus[base + a] for a in range(NUM_ACTIONS)])
            target = reward + p.gamma * best
        difference = target - q
        n = self._visits[i]
        rates = self._rates
        if n >= len(rates):
            rates.extend(p.learning_rate(m) for m in range(len(rates), 2 * n + 64))
        add_step(w, rates[n] * difference, sagittal, frontal, f5)
        record_visit(
            self._visits, self._punished, self._flag, self._bonus, i, f5, p.exploration_bonus
        )
        return difference

    def _q_row(self, state: int) -> list[float]:
        w0, w1, w2, w3, w4 = self._w
        values = (w0 + w2, w0 + w3, w1 + w2, w1 + w3)
        flag = self._flag
        base = state * NUM_ACTIONS
        return [
            values[c] + w4 if flag[base + a] else values[c]
            for a, c in enumerate(_COMBO[state // NUM_DIRECTIONS])
        ]

    # ---------------------------------------------------------------- persistence
    def to_dict(self) -> dict:
        """JSON-ready weights, counts and hyper-parameters (no generator state)."""
        return {
            "format": FILE_FORMAT,
            "format_version": FILE_FORMAT_VERSION,
            "parameters": asdict(self.parameters),
            "feature_names": list(FEATURE_NAMES),
            "weights": list(self._w),
            "visit_counts": _rows(self._visits),
            "punished_counts": _rows(self._punished),
        }

    @classmethod
    def from_dict(cls, data: dict, *, rng: np.random.Generator) -> ApproximateQAgent:
        """Inverse of :meth:`to_dict`; raises :class:`AgentFileError` on any mismatch."""
        if not isinstance(data, dict):
            raise AgentFileError("agent data is not a JSON object")
        if data.get("format") != FILE_FORMAT:
            raise AgentFileError(f"not an agent file (format {data.get('format')!r})")
        if data.get("format_version") != FILE_FORMAT_VERSION:
            raise AgentFileError(
                f"agent file format_version {data.get('format_version')!r} is not "
                f"{FILE_FORMAT_VERSION}"
            )
        if data.get("feature_names") != list(FEATURE_NAMES):
            raise AgentFileError(f"agent file features {data.get('feature_names')!r} differ")
        params = data.get("parameters")
        names = {f.name for f in fields(AgentParameters)}
        if not isinstance(params, dict) or set(params) != names:
            raise AgentFileError(f"agent file parameters must have exactly the keys {names}")
        try:
            agent = cls(rng=rng, parameters=AgentParameters(**params), weights=data["weights"])
            visits = _flatten(data["visit_counts"])
            punished = _flatten(data["punished_counts"])
        except (KeyError, TypeError, ValueError) as exc:
            raise AgentFileError(f"invalid agent data: {exc}") from exc
        if any(p > n for p, n in zip(punished, visits, strict=True)):
            raise AgentFileError("agent file has more punishments than visits")
        agent._visits, agent._punished = visits, punished
        agent._refresh_caches()
        return agent

    def save(self, path: str | os.PathLike) -> None:
        """Write the agent as JSON (atomically: a temporary file, then a rename)."""
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(json.dumps(self.to_dict(), indent=1) + "\n")
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: str | os.PathLike, *, rng: np.random.Generator) -> ApproximateQAgent:
        """Read an agent written by :meth:`save`; raises :class:`AgentFileError`."""
        try:
            text = Path(path).read_text()
        except OSError as exc:
            raise AgentFileError(f"cannot read agent file {path}: {exc.strerror}") from exc
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise AgentFileError(f"agent file {path} is not valid JSON: {exc}") from exc
        try:
            return cls.from_dict(data, rng=rng)
        except AgentFileError as exc:
            raise AgentFileError(f"{path}: {exc}") from exc


def _qindex(state: int, action: int) -> int:
    if not 0 <= state < NUM_NONTERMINAL_STATES:
        raise ValueError(f"expected a non-terminal state in 0..63, got {state!r}")
    if not 0 <= action < NUM_ACTIONS:
        raise ValueError(f"expected an action in 0..7, got {action!r}")
    return state * NUM_ACTIONS + action


def _rows(flat: list[int]) -> list[list[int]]:
    return [flat[s * NUM_ACTIONS : (s + 1) * NUM_ACTIONS] for s in range(NUM_NONTERMINAL_STATES)]


def _flatten(rows: object) -> list[int]:
    if not isinstance(rows, list) or len(rows) != NUM_NONTERMINAL_STATES:
        raise ValueError(f"counts must be {NUM_NONTERMINAL_STATES} rows")
    flat: list[int] = []
    for row in rows:
        if not isinstance(row, list) or len(row) != NUM_ACTIONS:
            raise ValueError(f"each counts row must have {NUM_ACTIONS} entries")
        for n in row:
            if isinstance(n, bool) or not isinstance(n, int) or n < 0:
                raise ValueError(f"counts must be non-negative integers, got {n!r}")
            flat.append(n)
    return flat

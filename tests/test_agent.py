"""ApproximateQAgent: features, one update by hand, exploration, persistence."""

import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from atlas_drake.learning import agent as ag
from atlas_drake.learning import compass as c
from atlas_drake.learning.agent import AgentFileError, AgentParameters, ApproximateQAgent

N, NE, E, SE, S, SW, W, NW = range(8)


def make(seed=0, **params):
    return ApproximateQAgent(rng=np.random.default_rng(seed), parameters=AgentParameters(**params))


@pytest.mark.parametrize(
    "goal, action, expected",
    [
        (N, N, (1, 0, 1, 0)),  # straight at the goal
        (N, NE, (1, 0, 0, 1)),  # right along x, a frontal move the goal does not ask for
        (N, E, (0, 1, 0, 1)),
        (N, S, (0, 1, 1, 0)),  # zero frontal component against a zero goal component: right
        (E, N, (0, 1, 0, 1)),  # goal due east: any sagittal move is wrong
        (E, E, (1, 0, 1, 0)),
        (E, SE, (0, 1, 1, 0)),
        (NE, N, (1, 0, 0, 1)),
        (NE, NE, (1, 0, 1, 0)),
        (SW, W, (0, 1, 1, 0)),
        (SW, S, (1, 0, 0, 1)),
    ],
)
def test_features_by_hand(goal, action, expected):
    disp = c.ACTION_DISPLACEMENTS[action]
    assert ag.action_features(goal, disp, False) == (*expected, 0)
    assert ag.action_features(goal, disp, True) == (*expected, 1)


def test_features_of_real_displacements_use_signs():
    assert ag.action_features(N, (0.0004, -0.0), False) == (1, 0, 1, 0, 0)
    assert ag.action_features(NE, (0.01, -0.02), True) == (1, 0, 1, 0, 1)


def test_only_the_goal_direction_has_both_toward_features():
    for goal in range(8):
        both = [
            a
            for a in range(8)
            if ag.action_features(goal, c.ACTION_DISPLACEMENTS[a], False)[0:3:2] == (1, 1)
        ]
        assert both == [goal]


def test_one_update_step_by_hand():
    agent = make(gamma=0.9, exploration_bonus=1.0, alpha0=0.1)
    agent.weights = [1.0, 2.0, 3.0, 4.0, 5.0]
    s = c.state_index(N, E)  # goal north, nearest penalty east
    s_next = c.state_index(NE, E)
    # Q(s, N) = w1 + w3 = 4. In s' (goal NE), the best is S/SW/W with w2 + w4 = 6; every
    # (s', a') is unvisited, so f(6, 0) = 6 + 1. target = -0.001 + 0.9 * 7 = 6.299.
    assert agent.q_values(s_next) == [5.0, 4.0, 5.0, 5.0, 6.0, 6.0, 6.0, 5.0]
    difference = agent.update(s, N, -0.001, s_next, punished=False)
    assert difference == pytest.approx(2.299)
    assert agent.weights == pytest.approx([1.2299, 2.0, 3.2299, 4.0, 5.0])
    assert agent.visit_count(s, N) == 1 and agent.punished_count(s, N) == 0
    # A second visit uses alpha(1) = 0.1 * 1.1 ** -0.6; into GOAL: target = reward.
    q = agent.q_value(s, N)
    difference = agent.update(s, N, 20.0, c.GOAL, punished=False)
    assert difference == pytest.approx(20.0 - q)
    step = 0.1 * 1.1**-0.6 * difference
    assert agent.weights == pytest.approx([1.2299 + step, 2.0, 3.2299 + step, 4.0, 5.0])


def test_punished_update_is_terminal_and_trains_feature_five():
    agent = make()
    agent.weights = [1.0, 2.0, 3.0, 4.0, 5.0]
    s = c.state_index(N, E)
    # Action E: features (0, 1, 0, 1) + punished -> Q = w2 + w4 + w5 = 11; target = -10.
    difference = agent.update(s, E, -10.0, s, punished=True)
    assert difference == pytest.approx(-21.0)
    assert agent.weights == pytest.approx([1.0, 2.0 - 2.1, 3.0, 4.0 - 2.1, 5.0 - 2.1])
    assert agent.predicted_punishment(s, E)
    assert agent.features(s, E) == (0, 1, 0, 1, 1)


def test_punishment_memory_is_majority_with_ties_punished():
    agent = make()
    s, s2 = c.state_index(N, E), c.state_index(N, N)
    assert not agent.predicted_punishment(s, E)  # never tried
    agent.update(s, E, -10.0, s, punished=True)
    assert agent.predicted_punishment(s, E)  # 1 of 1
    agent.update(s, E, -0.001, s2, punished=False)
    assert agent.predicted_punishment(s, E)  # 1 of 2: a tie counts as punished
    agent.update(s, E, -0.001, s2, punished=False)
    assert not agent.predicted_punishment(s, E)  # 1 of 3


def test_exploration_bonus_in_an_update_target_is_k_over_visits():
    agent = make(gamma=0.9, exploration_bonus=1.0)
    s, s_next = c.state_index(E, W), c.state_index(N, S)
    for _ in range(2):  # visit (s', N) twice; into GOAL, so no bonus is used yet
        agent.update(s_next, N, 20.0, c.GOAL, punished=False)
    agent.weights = [1.0, 0.0, 1.0, 0.0, 0.0]
    assert agent.visit_count(s_next, N) == 2 and agent.visit_count(s_next, NE) == 0
    # In s' (goal N): Q(N) = 2 with bonus 1/2; NE and NW: Q = 1, unvisited, bonus 1.
    # max = 2.5 (k / (n + 1) would make it 2.333, k / n without the n = 0 rule inf).
    q_sa = agent.q_value(s, N)  # goal E: action N is away on both axes: 0
    difference = agent.update(s, N, -0.001, s_next, punished=False)
    assert difference == pytest.approx(-0.001 + 0.9 * 2.5 - q_sa, abs=1e-12)
    # the third visit lowers the bonus of (s', N) to 1/3: now the best is 2 + 1/3
    agent.update(s_next, N, 20.0, c.GOAL, punished=False)
    agent.weights = [1.0, 0.0, 1.0, 0.0, 0.0]
    difference = agent.update(s, N, -0.001, s_next, punished=False)
    assert difference == pytest.approx(-0.001 + 0.9 * (2 + 1 / 3), abs=1e-12)


def reference_weights(transitions, p: AgentParameters):
    """The thesis' eq. 61 / 67 written out, independently of the agent's caches."""
    w = np.zeros(5)
    visits, punished_counts = np.zeros((64, 8), int), np.zeros((64, 8), int)

    def features(s, a, punished):
        return np.array(ag.action_features(s // 8, c.ACTION_DISPLACEMENTS[a], punished))

    def q(s, a):
        memory = visits[s, a] > 0 and 2 * punished_counts[s, a] >= visits[s, a]
        return w @ features(s, a, memory)

    for s, a, r, s_next, punished in transitions:
        f = features(s, a, punished)
        if punished or s_next >= 64:
            target = r
        else:
            target = r + p.gamma * max(
                q(s_next, b) + p.exploration_bonus / max(visits[s_next, b], 1) for b in range(8)
            )
        alpha = p.alpha0 * (1 + visits[s, a] / p.alpha_half_visits) ** -p.alpha_power
        w = w + alpha * (target - w @ f) * f
        visits[s, a] += 1
        punished_counts[s, a] += punished
    return w, q


@pytest.mark.parametrize("k", [0.0, 3.0])
def test_act_and_update_learn_what_eq_67_with_the_bonus_says(k):
    from atlas_drake.learning.gridworld import SupportSquareEnv

    p = AgentParameters(exploration_bonus=k, epsilon=0.2)
    agent = ApproximateQAgent(rng=np.random.default_rng(7), parameters=p)
    env = SupportSquareEnv(6, slip=0.2, rng=np.random.default_rng(8))
    pairs = np.random.default_rng(9)
    transitions = []
    for _ in range(40):
        start, goal = env.random_pair(pairs)
        state, _ = env.reset(options={"start": start, "goal": goal})
        done = False
        while not done:
            action = agent.act(state)
            state_next, reward, terminated, truncated, info = env.step(action)
            transition = (state, action, reward, info["transition_state"], info["punished"])
            agent.update(*transition)
            transitions.append(transition)
            state, done = state_next, terminated or truncated
    revisited = sum(1 for t in transitions if t[3] < 64 and not t[4])
    assert revisited > 100
    w, q = reference_weights(transitions, p)
    assert agent.weights == pytest.approx(w, abs=1e-9)
    data = agent.to_dict()
    data["parameters"]["epsilon"] = 0.0
    greedy = ApproximateQAgent.from_dict(data, rng=np.random.default_rng(0))
    for s in range(64):  # acting is greedy on the learned Q (punishment memory included)
        reference = [q(s, a) for a in range(8)]
        assert agent.q_values(s) == pytest.approx(reference, abs=1e-9)
        assert reference[greedy.act(s)] == pytest.approx(max(reference), abs=1e-9)
    other = reference_weights(transitions, replace(p, exploration_bonus=k + 1.0))[0]
    assert not np.allclose(w, other)  # the bonus does matter here


def test_exploration_function_and_learning_rate():
    assert ag.exploration_value(2.0, 0, 1.0) == 3.0  # n = 0 counts as one visit
    assert ag.exploration_value(2.0, 1, 1.0) == 3.0
    assert ag.exploration_value(2.0, 4, 1.0) == 2.25
    assert ag.exploration_bonus(4, 2.0) == 0.5
    p = AgentParameters()
    assert p.learning_rate(0) == 0.1
    assert p.learning_rate(100) == pytest.approx(0.1 * 11**-0.6)
    rates = [p.learning_rate(n) for n in range(0, 5000, 50)]
    assert all(a > b for a, b in zip(rates, rates[1:], strict=False))
    assert sum(p.learning_rate(n) for n in range(100000)) > 10  # decreases slowly


def test_epsilon_greedy_and_ties_use_the_generator():
    greedy = make(epsilon=0.0)
    greedy.weights = [1.0, 0.0, 1.0, 0.0, 0.0]
    for g in range(8):
        s = c.state_index(g, (g + 4) % 8)
        assert greedy.act(s) == g
    # All-zero weights: every action ties; the choice is the generator's, reproducibly.
    picks = [make(seed, epsilon=0.0).greedy_action(0) for seed in range(40)]
    assert len(set(picks)) > 4
    assert picks == [make(seed, epsilon=0.0).greedy_action(0) for seed in range(40)]
    # epsilon = 1: uniform random actions even though N is best.
    explorer = make(seed=3, epsilon=1.0)
    explorer.weights = [1.0, 0.0, 1.0, 0.0, 0.0]
    counts = np.bincount([explorer.act(0) for _ in range(4000)], minlength=8)
    assert counts.min() > 400
    # A call's own generator overrides the agent's.
    a1 = [make(1, epsilon=1.0).act(0, np.random.default_rng(9)) for _ in range(5)]
    a2 = [make(2, epsilon=1.0).act(0, np.random.default_rng(9)) for _ in range(5)]
    assert a1 == a2


def test_bad_calls_are_errors():
    agent = make()
    with pytest.raises(ValueError):
        agent.act(c.GOAL)
    with pytest.raises(ValueError):
        agent.update(0, 8, 0.0, 1, False)
    with pytest.raises(ValueError):
        agent.update(0, 0, 0.0, 66, False)
    with pytest.raises(TypeError):
        ApproximateQAgent(rng=None)
    with pytest.raises(ValueError):
        AgentParameters(gamma=1.5)
    with pytest.raises(ValueError):
        agent.weights = [0.0, 0.0, 0.0, 0.0, float("nan")]
    assert agent.q_values(c.PENALTY) == [0.0] * 8


def trained_agent():
    agent = make(seed=5, epsilon=0.3)
    rng = np.random.default_rng(0)
    for _ in range(300):
        s = int(rng.integers(64))
        a = agent.act(s)
        punished = bool(rng.random() < 0.2)
        agent.update(s, a, -10.0 if punished else -0.001, int(rng.integers(66)), punished)
    return agent


def test_save_load_round_trip(tmp_path):
    agent = trained_agent()
    path = tmp_path / "agent.json"
    agent.save(path)
    loaded = ApproximateQAgent.load(path, rng=np.random.default_rng(1))
    assert loaded.to_dict() == agent.to_dict()
    assert loaded.weights == agent.weights
    assert loaded.parameters == agent.parameters
    for s in range(64):
        assert loaded.q_values(s) == agent.q_values(s)
    data = json.loads(path.read_text())
    assert data["format_version"] == ag.FILE_FORMAT_VERSION
    assert data["feature_names"] == list(ag.FEATURE_NAMES)


@pytest.mark.parametrize(
    "corrupt",
    [
        lambda d: d.update(format_version=99),
        lambda d: d.update(format="something else"),
        lambda d: d.update(weights=[0.0, 1.0]),
        lambda d: d["visit_counts"].pop(),
        lambda d: d["visit_counts"][0].__setitem__(0, -1),
        lambda d: d["parameters"].pop("gamma"),
        lambda d: d["parameters"].update(gamma=7.0),
        lambda d: d["punished_counts"][0].__setitem__(0, 10**6),
        lambda d: d.pop("weights"),
    ],
)
def test_mismatched_files_are_clear_errors(tmp_path, corrupt):
    path = tmp_path / "agent.json"
    data = trained_agent().to_dict()
    corrupt(data)
    path.write_text(json.dumps(data))
    with pytest.raises(AgentFileError, match="agent"):
        ApproximateQAgent.load(path, rng=np.random.default_rng(0))


def test_missing_and_corrupt_files_are_clear_errors(tmp_path):
    with pytest.raises(AgentFileError, match="cannot read"):
        ApproximateQAgent.load(tmp_path / "nope.json", rng=np.random.default_rng(0))
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": ')
    with pytest.raises(AgentFileError, match="not valid JSON"):
        ApproximateQAgent.load(bad, rng=np.random.default_rng(0))
    bad.write_text("[1, 2]")
    with pytest.raises(AgentFileError, match="not a JSON object"):
        ApproximateQAgent.load(bad, rng=np.random.default_rng(0))


def test_learning_package_and_train_import_no_drake():
    code = (
        "import sys, atlas_drake.learning, atlas_drake.train; "
        "bad = sorted(m for m in sys.modules if m.split('.')[0] == 'pydrake'); "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    root = Path(__file__).resolve().parents[1]
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")]),
    }
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=root, env=env
    )
    assert run.returncode == 0, run.stdout + run.stderr

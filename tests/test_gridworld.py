"""The scaled support-square world, episodes and the curriculum."""

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from atlas_drake.learning import compass as c
from atlas_drake.learning.agent import (
    REWARD_GOAL,
    REWARD_PENALTY,
    REWARD_STEP,
    AgentParameters,
    ApproximateQAgent,
)
from atlas_drake.learning.gridworld import (
    CurriculumConfig,
    SupportSquareEnv,
    curriculum_pairs,
    default_max_steps,
    pretrain_curriculum,
    run_episode,
)

N, NE, E, SE, S, SW, W, NW = range(8)


def test_geometry_band_and_interior():
    env = SupportSquareEnv(10)
    assert len(env.interior) == 81
    assert env.in_band((0, 5)) and env.in_band((10, 3)) and env.in_band((4, 0))
    assert not env.in_band((1, 1)) and not env.in_band((9, 9))
    assert len(SupportSquareEnv(3).interior) == 4
    wide = SupportSquareEnv(10, band_width=2)
    assert wide.in_band((1, 5)) and not wide.in_band((2, 5)) and len(wide.interior) == 49
    assert env.max_steps == default_max_steps(10) == 242
    with pytest.raises(ValueError):
        SupportSquareEnv(2)


def test_nearest_penalty_direction_and_ties():
    env = SupportSquareEnv(10)
    name = {
        p: c.DIRECTION_NAMES[c.direction_index(env.nearest_penalty_vector(p))]
        for p in [(1, 5), (9, 4), (4, 9), (5, 2), (1, 1), (9, 9), (5, 5)]
    }
    assert name == {
        (1, 5): "S",
        (9, 4): "N",
        (4, 9): "W",
        (5, 2): "E",
        (1, 1): "SE",  # south and east edges equally near
        (9, 9): "NW",
        (5, 5): "N",  # all four tied, sum zero: first of N, E, S, W
    }
    assert env.nearest_penalty_vector((1, 5)) == (-1, 0)


def test_states_agree_with_the_compass_of_real_vectors():
    env = SupportSquareEnv(10)
    goal = (7, 3)
    for p in env.interior:
        expected = c.state_from_vectors(
            (goal[0] - p[0], goal[1] - p[1]), env.nearest_penalty_vector(p)
        )
        assert env.state_of(p, goal) == expected
    assert env.state_of(goal, goal) == c.GOAL
    assert env.state_of((0, 4), goal) == c.PENALTY


def test_rewards_reverse_on_penalty_and_termination():
    env = SupportSquareEnv(10)
    obs, info = env.reset(options={"start": (1, 5), "goal": (3, 5)})
    assert obs == env.state_of((1, 5), (3, 5)) and info["position"] == (1, 5)
    # S from x = 1 enters the band: punished, reversed back to (1, 5), episode goes on.
    obs2, reward, terminated, truncated, info = env.step(S)
    assert reward == REWARD_PENALTY and not terminated and not truncated
    assert info["punished"] and info["transition_state"] == c.PENALTY
    assert info["position"] == (1, 5) and obs2 == obs
    assert info["displacements"] == 2 and info["penalty_hits"] == 1
    obs3, reward, terminated, _, info = env.step(N)
    assert reward == REWARD_STEP and not terminated and info["position"] == (2, 5)
    assert obs3 == info["transition_state"] == env.state_of((2, 5), (3, 5))
    obs4, reward, terminated, truncated, info = env.step(N)
    assert reward == REWARD_GOAL and terminated and not truncated and obs4 == c.GOAL
    assert (info["steps"], info["displacements"]) == (3, 4)
    with pytest.raises(RuntimeError):
        env.step(N)


def test_truncation_and_bad_resets():
    env = SupportSquareEnv(10, max_steps=3)
    env.reset(options={"start": (5, 5), "goal": (9, 9)})
    assert env.step(W)[3] is False
    assert env.step(E)[3] is False
    *_, terminated, truncated, _ = env.step(W)
    assert truncated and not terminated
    for options in (
        {"start": (0, 5), "goal": (3, 3)},
        {"start": (3, 3), "goal": (3, 3)},
        {"start": (3, 11), "goal": (3, 3)},
    ):
        with pytest.raises(ValueError):
            env.reset(options=options)
    env.reset(options={"start": (3, 3), "goal": (4, 4)})
    with pytest.raises(ValueError):
        env.step(8)


def test_seeded_reset_is_deterministic_and_in_space():
    env = SupportSquareEnv(10)
    assert env.reset(seed=7) == env.reset(seed=7)
    assert len({env.reset(seed=k)[1]["position"] for k in range(20)}) > 1
    obs, info = env.reset(seed=3, options={"goal": (2, 2)})
    assert info["goal"] == (2, 2) and info["position"] != (2, 2)
    assert env.observation_space.contains(obs) and env.observation_space.n == 66
    assert env.action_space.n == 8


def test_gymnasium_env_checker_passes():
    pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(SupportSquareEnv(10))
        check_env(SupportSquareEnv(3))
    unexpected = [str(w.message) for w in caught if "spec" not in str(w.message)]
    assert unexpected == []


def test_works_without_gymnasium():
    code = (
        "import sys; sys.modules['gymnasium'] = None\n"
        "from atlas_drake.learning import SupportSquareEnv, GOAL\n"
        "env = SupportSquareEnv(3)\n"
        "obs, info = env.reset(seed=1)\n"
        "assert env.reset(seed=1) == (obs, info) and env.observation_space.contains(obs)\n"
        "assert 0 <= env.action_space.sample() < 8 and env.observation_space.n == 66\n"
        "env.reset(options={'start': (1, 1), 'goal': (2, 2)})\n"
        "assert env.step(7)[0:3] == (GOAL, 20.0, True)\n"
        "assert 'gymnasium' not in type(env).__mro__[1].__module__\n"
    )
    root = Path(__file__).resolve().parents[1]
    env = {**os.environ, "PYTHONPATH": str(root)}
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=root, env=env
    )
    assert run.returncode == 0, run.stderr


def test_optimal_steps_avoid_the_band():
    env = SupportSquareEnv(10)
    assert env.optimal_steps((1, 1), (9, 9)) == 8
    assert env.optimal_steps((1, 1), (1, 9)) == 8
    assert env.optimal_steps((2, 5), (5, 4)) == 3
    for _ in range(50):
        s, g = env.random_pair(np.random.default_rng(_))
        assert s != g
        assert env.optimal_steps(s, g) == max(abs(s[0] - g[0]), abs(s[1] - g[1]))


def test_fused_episode_loop_equals_the_public_api_loop():
    env = SupportSquareEnv(6)
    results = []
    for reference in (False, True):
        agent = ApproximateQAgent(
            rng=np.random.default_rng(11), parameters=AgentParameters(epsilon=0.3)
        )
        pairs = curriculum_pairs(6)
        episodes = [run_episode(env, agent, s, g, reference=reference) for s, g in pairs[:40]]
        episodes += [
            run_episode(env, agent, s, g, greedy=True, learn=False, reference=reference)
            for s, g in pairs[40:]
        ]
        results.append((episodes, agent.to_dict()))
    assert results[0] == results[1]
    assert sum(e.penalty_hits for e in results[0][0]) > 0


def test_curriculum_pairs():
    assert len(curriculum_pairs(3)) == 12
    for side in (6, 9, 10):
        pairs = curriculum_pairs(side)
        env = SupportSquareEnv(side)
        assert len(pairs) == 72 and len(set(pairs)) == 72
        assert all(s != g and not env.in_band(s) and not env.in_band(g) for s, g in pairs)
    assert ((1, 1), (9, 9)) in curriculum_pairs(10)
    assert ((5, 5), (1, 5)) in curriculum_pairs(10)


@pytest.fixture(scope="module")
def pretrained():
    agent = ApproximateQAgent(rng=np.random.default_rng(0))
    return agent, pretrain_curriculum(agent)


def test_curriculum_grows_3_6_9_10_and_converges(pretrained):
    agent, result = pretrained
    config = CurriculumConfig()
    assert result.converged and result.sweeps == len(result.sides)
    assert result.sides[0] == 3 and set(result.sides) <= {3, 6, 9, 10}
    assert result.sides == sorted(result.sides) and result.final_side == 10
    grown = [i for i in range(1, len(result.sides)) if result.sides[i] > result.sides[i - 1]]
    assert all(result.all_reached[i - 1] for i in grown)  # growth only after a full success
    assert result.all_reached[-1]
    assert result.weight_changes[-1] <= config.weight_change_tolerance
    assert all(np.isfinite(agent.weights))


def test_curriculum_agent_walks_greedily_to_every_goal_without_penalty(pretrained):
    agent, _ = pretrained
    env = SupportSquareEnv(10)
    for start in env.interior:
        for goal in env.interior:
            if start == goal:
                continue
            episode = run_episode(env, agent, start, goal, learn=False, greedy=True)
            assert episode.reached_goal and episode.penalty_hits == 0, (start, goal)
            assert episode.steps == env.optimal_steps(start, goal)


def test_pretraining_is_deterministic():
    config = CurriculumConfig(max_sweeps=6)
    runs = []
    for _ in range(2):
        agent = ApproximateQAgent(rng=np.random.default_rng(42))
        result = pretrain_curriculum(agent, config)
        runs.append((agent.to_dict(), result.weight_changes, result.steps))
    assert runs[0] == runs[1]

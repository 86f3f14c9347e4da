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
    PretrainingWarning,
    SupportSquareEnv,
    curriculum_pairs,
    default_max_steps,
    lattice_distances,
    path_area,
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
    pytest.importorskip("gymnasium", reason="pip install -e '.[dev]' brings gymnasium")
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


@pytest.mark.parametrize(
    "world", [{}, {"slip": 0.3}, {"slip": 0.2, "position_noise": 0.15}], ids=str
)
def test_fused_episode_loop_equals_the_public_api_loop(world):
    results = []
    for reference in (False, True):
        env = SupportSquareEnv(6, rng=np.random.default_rng(4), **world)
        agent = ApproximateQAgent(
            rng=np.random.default_rng(11), parameters=AgentParameters(epsilon=0.3)
        )
        pairs = curriculum_pairs(6)
        episodes = [
            run_episode(env, agent, s, g, reference=reference, record_path=True)
            for s, g in pairs[:40]
        ]
        episodes += [
            run_episode(env, agent, s, g, greedy=True, learn=False, reference=reference)
            for s, g in pairs[40:]
        ]
        results.append((episodes, agent.to_dict()))
    assert results[0] == results[1]
    assert sum(e.penalty_hits for e in results[0][0]) > 0
    assert all(len(e.path) == e.steps + 1 for e in results[0][0][:40])


def executed_directions(slip, count=4000, seed=1):
    """Which way each of ``count`` N moves from the centre of a side-10 world went."""
    env = SupportSquareEnv(10, slip=slip, rng=np.random.default_rng(seed))
    moved = []
    for _ in range(count):
        env.reset(options={"start": (5, 5), "goal": (9, 9)})
        env.step(N)
        x, y = env.position
        moved.append(c.ACTION_DISPLACEMENTS.index((x - 5, y - 5)))
    return np.bincount(moved, minlength=8) / count


def test_slip_goes_to_the_neighbouring_directions():
    assert executed_directions(0.0)[N] == 1.0
    share = executed_directions(0.2)  # the thesis' 80 / 10 / 10
    assert share[N] == pytest.approx(0.8, abs=0.02)
    assert share[NE] == pytest.approx(0.1, abs=0.015)
    assert share[NW] == pytest.approx(0.1, abs=0.015)
    assert share[N] + share[NE] + share[NW] == 1.0
    always = executed_directions(1.0, count=1000)
    assert always[N] == 0.0 and always[NE] == pytest.approx(0.5, abs=0.05)


def test_position_noise_moves_off_the_lattice_with_that_spread():
    env = SupportSquareEnv(10, position_noise=0.1, rng=np.random.default_rng(2))
    ends = []
    for _ in range(3000):
        env.reset(options={"start": (5, 5), "goal": (9, 9)})
        env.step(W)
        ends.append(env.position)
    ends = np.array(ends) - (5, 6)
    assert np.abs(ends.mean(axis=0)).max() < 0.01
    assert ends.std(axis=0) == pytest.approx([0.1, 0.1], rel=0.05)
    again = SupportSquareEnv(10, position_noise=0.1, rng=np.random.default_rng(2))
    again.reset(options={"start": (5, 5), "goal": (9, 9)})
    again.step(W)
    assert again.position == tuple(ends[0] + (5, 6))


def test_noisy_states_agree_with_the_compass_of_real_vectors():
    env = SupportSquareEnv(10, slip=0.2, position_noise=0.3, rng=np.random.default_rng(3))
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(30):
        state, info = env.reset(options={"start": (2, 2), "goal": (8, 7)})
        for _ in range(12):
            state, _, terminated, truncated, info = env.step(int(rng.integers(8)))
            if terminated or truncated:
                break
            if info["punished"]:
                continue
            (x, y), goal = info["position"], info["goal"]
            assert not env.in_band((x, y)) and x != round(x)
            expected = c.state_from_vectors(
                (goal[0] - x, goal[1] - y), env.nearest_penalty_vector((x, y))
            )
            assert state == expected == env.state_of((x, y), goal)
            checked += 1
    assert checked > 200


def test_a_move_through_the_goal_region_stops_at_its_edge():
    env = SupportSquareEnv(10, position_noise=1e-3, rng=np.random.default_rng(0))
    env.reset(options={"start": (4, 4), "goal": (5, 5)})
    state, reward, terminated, _, info = env.step(NW)  # (1, 1) diagonal onto the goal
    assert terminated and state == c.GOAL and reward == REWARD_GOAL
    x, y = info["position"]
    assert np.hypot(5 - x, 5 - y) == pytest.approx(env.goal_tolerance)
    # on the lattice too, the CoM stops where it enters the goal region
    lattice = SupportSquareEnv(10)
    lattice.reset(options={"start": (4, 5), "goal": (5, 5)})
    assert lattice.step(N)[4]["position"] == (4.5, 5)


def test_a_noisy_move_into_the_band_is_punished_and_undone():
    env = SupportSquareEnv(10, position_noise=0.05, rng=np.random.default_rng(0))
    env.reset(options={"start": (1, 5), "goal": (5, 5)})
    state, reward, terminated, _, info = env.step(S)  # from x = 1 toward the edge row
    assert reward == REWARD_PENALTY and info["punished"] and not terminated
    assert info["position"] == (1, 5) and info["displacements"] == 2
    # along the edge the noise (0.05 << 0.5) never reaches the band
    for k in range(50):
        assert not env.step(E if k % 2 else W)[4]["punished"]


def test_bad_world_parameters_are_errors():
    for kwargs in ({"slip": 1.5}, {"position_noise": -0.1}, {"goal_tolerance": 0.8}):
        with pytest.raises(ValueError):
            SupportSquareEnv(10, **kwargs)
        with pytest.raises(ValueError):
            CurriculumConfig(**kwargs)


def test_optimal_paths_go_around_what_is_not_allowed():
    # A wall at x = 3 with one gap at y = 6: from (1, 1) to (5, 1) the way round is longer
    # than the 4 moves that would cross the wall.
    def allowed(q):
        return 0 <= q[0] <= 6 and 0 <= q[1] <= 6 and (q[0] != 3 or q[1] == 6)

    table = lattice_distances((5, 1), allowed)
    assert table[(1, 1)] == 5 + 5  # to the gap (3, 6) and back down, Chebyshev each way
    assert (3, 1) not in table
    # the environment's optimum is taken over the interior only: no band point in its table
    env = SupportSquareEnv(10)
    assert set(env.distances((3, 3))) == set(env.interior)
    assert env.optimal_steps((1, 1), (9, 9)) == 8


def test_path_area_by_hand():
    start, goal = (1, 1), (1, 5)
    assert path_area([start, (1, 2), (1, 3), goal], start, goal) == 0.0
    # one unit to the side for the whole way (a trapezoid of 1 x 4 less two half corners)
    assert path_area([start, (2, 2), (2, 3), (2, 4), goal], start, goal) == pytest.approx(3.0)
    # crossing the segment: the two triangles add up, they do not cancel
    zigzag = [start, (2, 2), (0, 4), goal]
    assert path_area(zigzag, start, goal) == pytest.approx(0.5 + 0.5 + 0.5 * 1.5 + 0.25)
    # a path ending at the goal region's edge is closed at the goal
    entry = (1 + 0.5 / np.sqrt(2), 5 - 0.5 / np.sqrt(2))  # on the last move, 0.5 before
    assert path_area([start, (2, 2), (2, 3), (2, 4), entry], start, goal) == pytest.approx(3.0)
    # the same path in metres, any frame: area scales with the square of the unit
    scaled = [(0.02 * x, 0.02 * y) for x, y in [start, (2, 2), (2, 3), (2, 4), goal]]
    assert path_area(scaled, scaled[0], scaled[-1]) == pytest.approx(3.0 * 0.02**2)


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


def test_curriculum_grows_3_6_9_and_converges(pretrained):
    agent, result = pretrained
    config = CurriculumConfig()
    assert result.converged and result.sweeps == len(result.sides)
    assert result.sides[:3] == [3, 6, 9] and set(result.sides) == {3, 6, 9}
    assert result.sides == sorted(result.sides) and result.final_side == 9
    grown = [i for i in range(1, len(result.sides)) if result.sides[i] > result.sides[i - 1]]
    assert all(result.all_reached[i - 1] for i in grown)  # growth only after a full success
    assert result.all_reached[-1]
    assert result.weight_changes[-1] <= config.weight_change_tolerance
    assert all(change > config.weight_change_tolerance for change in result.weight_changes[:-1])
    assert result.displacements >= result.steps > result.episodes
    assert all(np.isfinite(agent.weights))


def test_the_test_world_is_never_a_training_world():
    with pytest.raises(ValueError):
        CurriculumConfig(start_side=6, final_side=3)
    config = CurriculumConfig(slip=0.2, position_noise=0.1, max_sweeps=30)
    agent = ApproximateQAgent(rng=np.random.default_rng(1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PretrainingWarning)
        result = pretrain_curriculum(agent, config)
    assert max(result.sides) == 9 and result.displacements > result.steps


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


def test_pretraining_is_deterministic_and_warns_when_it_stops_unconverged():
    config = CurriculumConfig(max_sweeps=6, slip=0.2, position_noise=0.1)
    runs = []
    for _ in range(2):
        agent = ApproximateQAgent(rng=np.random.default_rng(42))
        with pytest.warns(PretrainingWarning, match="did not converge in 6 sweeps"):
            result = pretrain_curriculum(agent, config)
        runs.append((agent.to_dict(), result.weight_changes, result.steps))
        assert not result.converged and result.sweeps == 6
    assert runs[0] == runs[1]


def test_converged_pretraining_does_not_warn():
    agent = ApproximateQAgent(rng=np.random.default_rng(0))
    with warnings.catch_warnings():
        warnings.simplefilter("error", PretrainingWarning)
        assert pretrain_curriculum(agent, CurriculumConfig(max_sweeps=100)).converged

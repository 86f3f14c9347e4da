"""All of the walk's state lives in the Context: two simulators of one diagram share
nothing, and a re-initialised simulator repeats its first run."""

import copy

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from atlas_drake.planning.agents import make_agents
from atlas_drake.planning.planner import Learners
from atlas_drake.sim.scenario import Scenario
from atlas_drake.sim.station import build_station
from atlas_drake.sim.walk_diagram import walk_targets

DURATION = 1.2  # [s]: settle (0.5 s) and the start of the first shift, agents acting


@pytest.fixture(scope="module")
def station():
    scenario = Scenario()
    agents, _ = make_agents(np.random.SeedSequence(0), pretrain=False)
    return build_station(scenario, walk_targets(agents, np.random.default_rng(0)))


def _learners(seed: int):
    agents, _ = make_agents(np.random.SeedSequence(seed), pretrain=False)
    return agents, np.random.default_rng(seed)


def _simulator(station, seed: int) -> Simulator:
    """A simulator of the station's diagram with its own context and learners."""
    simulator = Simulator(station.diagram)
    _reset(station, simulator, seed)
    return simulator


def _reset(station, simulator, seed: int) -> None:
    """The simulator re-initialised on a new default context (reusing the old context
    object would keep the discrete plant's last-step accelerations on its output port,
    which the IMU reads)."""
    simulator.reset_context(station.diagram.CreateDefaultContext())
    context = simulator.get_mutable_context()
    plant_context = station.plant.GetMyMutableContextFromRoot(context)
    station.plant.SetPositions(plant_context, station.q_nominal)
    planner = station.targets.GetSubsystemByName("planner")
    planner.set_learners(planner.GetMyMutableContextFromRoot(context), *_learners(seed))
    simulator.Initialize()


def _outcome(station, simulator) -> dict:
    planner = station.targets.GetSubsystemByName("planner")
    context = planner.GetMyContextFromRoot(simulator.get_context())
    plan = planner.plan(context)
    return {
        "q_cmd": plan.q_cmd.copy(),
        "phases": [p["phase"] for p in plan.phase_log],
        "actions": plan.episode_steps,
        "weights": {n: a.weights for n, a in planner.agents(context).items()},
        "visits": {n: a.visit_count(0, 0) for n, a in planner.agents(context).items()},
    }


def _same(a: dict, b: dict) -> bool:
    return (
        np.array_equal(a["q_cmd"], b["q_cmd"])
        and a["phases"] == b["phases"]
        and a["weights"] == b["weights"]
    )


@pytest.mark.slow
def test_two_simulators_of_one_diagram_share_nothing(station):
    alone = _simulator(station, seed=0)
    alone.AdvanceTo(DURATION)
    reference = _outcome(station, alone)

    first, second = _simulator(station, seed=0), _simulator(station, seed=1)
    t = 0.0
    while t < DURATION - 1e-9:  # interleaved: each sees only its own context
        t = min(t + 0.1, DURATION)
        first.AdvanceTo(t)
        second.AdvanceTo(t)
    a, b = _outcome(station, first), _outcome(station, second)
    assert _same(a, reference)
    assert not np.array_equal(a["q_cmd"], b["q_cmd"])  # other random choices, other moves
    assert a["weights"] != b["weights"]
    # The diagram's default (the planner's model value) was not touched by either run.
    fresh = station.diagram.CreateDefaultContext()
    planner = station.targets.GetSubsystemByName("planner")
    default = planner.agents(planner.GetMyContextFromRoot(fresh))
    assert all(agent.weights == (0.0,) * 5 for agent in default.values())


@pytest.mark.slow
def test_a_reinitialised_simulator_repeats_its_first_run(station):
    simulator = _simulator(station, seed=0)
    simulator.AdvanceTo(DURATION)
    first = _outcome(station, simulator)
    assert first["weights"]["double"] != (0.0,) * 5  # the agent learned something
    _reset(station, simulator, seed=0)
    simulator.AdvanceTo(DURATION)
    assert _same(_outcome(station, simulator), first)


def test_learners_copied_on_write_never_change_each_other():
    """The planner's ``Learners`` (its abstract state, copied at each of its updates)
    share the agents and the generator until either side asks for them; then it copies
    them first, so a learning step or a random draw on one never reaches the other."""
    agents, rng = _learners(0)
    original = Learners(agents, rng)
    copied = copy.deepcopy(original)
    before = original.agents["double"].weights
    copied.agents["double"].update(0, 0, 1.0, 1, False)
    assert copied.agents["double"].weights != before
    assert original.agents["double"].weights == before
    later = copy.deepcopy(copied)
    draw = copied.rng.random()
    assert later.rng.random() == draw  # the same generator state, not the same generator
    assert copied.rng.random() != draw
    original.agents["double"].update(0, 1, -1.0, 2, True)
    assert later.agents["double"].weights == copied.agents["double"].weights

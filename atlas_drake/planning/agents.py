"""The planner's three learning agents: made (and pre-trained), saved and loaded.

The weights file (``weights.json`` of a run) holds all three agents::

    {"format": "atlas_drake.agents", "format_version": 1,
     "agents": {"double": {...}, "single_left": {...}, "single_right": {...}}}

each entry being ``ApproximateQAgent.to_dict()``. A file of one agent (what
``atlas-drake train`` writes, ``ApproximateQAgent.save``) is accepted too: the
three agents share one state space and are pre-trained alike, so all three start from
that agent.
"""

import json
from pathlib import Path

import numpy as np

from atlas_drake.learning import AgentFileError, ApproximateQAgent, pretrain_curriculum
from atlas_drake.learning.agent import FILE_FORMAT as AGENT_FILE_FORMAT
from atlas_drake.planning.plan import AGENT_NAMES

WEIGHTS_FORMAT = "atlas_drake.agents"
WEIGHTS_FORMAT_VERSION = 1


class WeightsFileError(ValueError):
    """A weights file that cannot be used; the message is one line."""


def make_agents(
    seed_sequence: np.random.SeedSequence, parameters=None, pretrain: bool = True, curriculum=None
) -> tuple[dict, dict]:
    """The three agents, each with its own generator; pre-trained by the curriculum.

    Returns (agents, pretraining results by name).
    """
    agents, results = {}, {}
    for name, child in zip(AGENT_NAMES, seed_sequence.spawn(len(AGENT_NAMES)), strict=True):
        rng = np.random.default_rng(child)
        agents[name] = ApproximateQAgent(rng=rng, parameters=parameters)
        if pretrain:
            results[name] = pretrain_curriculum(agents[name], curriculum, rng)
    return agents, results


def load_agents(path, seed_sequence: np.random.SeedSequence) -> dict:
    """The three agents from a weights.json; raises WeightsFileError (one line)."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise WeightsFileError(f"cannot read weights file {path}: {e}") from None
    if isinstance(data, dict) and data.get("format") == AGENT_FILE_FORMAT:
        data = {  # one agent (from train): it starts all three
            "format": WEIGHTS_FORMAT,
            "format_version": WEIGHTS_FORMAT_VERSION,
            "agents": {name: data for name in AGENT_NAMES},
        }
    if not isinstance(data, dict) or data.get("format") != WEIGHTS_FORMAT:
        raise WeightsFileError(
            f"{path} is neither a run's weights.json (format {WEIGHTS_FORMAT!r}) nor one "
            f"agent's file from train (format {AGENT_FILE_FORMAT!r})"
        )
    if data.get("format_version") != WEIGHTS_FORMAT_VERSION:
        raise WeightsFileError(f"{path}: weights format version {data.get('format_version')!r}")
    agents = {}
    for name, child in zip(AGENT_NAMES, seed_sequence.spawn(len(AGENT_NAMES)), strict=True):
        try:
            agents[name] = ApproximateQAgent.from_dict(
                data["agents"][name], rng=np.random.default_rng(child)
            )
        except (KeyError, TypeError):
            raise WeightsFileError(f"{path}: no agent {name!r}") from None
        except AgentFileError as e:
            raise WeightsFileError(f"{path}: agent {name}: {e}") from None
    return agents


def save_agents(agents: dict, path: Path) -> None:
    """Writes the agents (name -> ApproximateQAgent) as a weights file."""
    data = {
        "format": WEIGHTS_FORMAT,
        "format_version": WEIGHTS_FORMAT_VERSION,
        "agents": {name: agent.to_dict() for name, agent in agents.items()},
    }
    Path(path).write_text(json.dumps(data))

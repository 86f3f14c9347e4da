"""The learning core, plain Python + numpy, no Drake: the thesis' learners.

- :mod:`.compass`: the 8 compass directions (x north, y west), the 66 states, the 8 actions;
- :mod:`.agent`: :class:`ApproximateQAgent`, approximate Q-learning on the thesis' 5 features;
- :mod:`.gridworld`: the scaled support-polygon world (gymnasium API) and the curriculum;
- :mod:`.experiment`: the thesis' curriculum experiment (Fig. 33) and its ablation
  (``run_experiment``), :mod:`.experiment_figures` its figures (matplotlib).
"""

from .agent import (
    FEATURE_NAMES,
    REWARD_GOAL,
    REWARD_PENALTY,
    REWARD_STEP,
    AgentFileError,
    AgentParameters,
    ApproximateQAgent,
    action_features,
    exploration_bonus,
    exploration_value,
    transition_reward,
)
from .compass import (
    ACTION_DISPLACEMENTS,
    DIRECTION_NAMES,
    GOAL,
    NUM_ACTIONS,
    NUM_STATES,
    PENALTY,
    REVERSE_ACTION,
    STATE_NAMES,
    direction_index,
    is_terminal,
    state_from_vectors,
    state_index,
    state_name,
)
from .gridworld import (
    CurriculumConfig,
    CurriculumResult,
    EpisodeResult,
    PretrainingWarning,
    SupportSquareEnv,
    curriculum_pairs,
    greedy_path,
    path_area,
    pretrain_curriculum,
    run_episode,
)

__all__ = [
    "ACTION_DISPLACEMENTS",
    "DIRECTION_NAMES",
    "FEATURE_NAMES",
    "GOAL",
    "NUM_ACTIONS",
    "NUM_STATES",
    "PENALTY",
    "REVERSE_ACTION",
    "REWARD_GOAL",
    "REWARD_PENALTY",
    "REWARD_STEP",
    "STATE_NAMES",
    "AgentFileError",
    "AgentParameters",
    "ApproximateQAgent",
    "CurriculumConfig",
    "CurriculumResult",
    "EpisodeResult",
    "PretrainingWarning",
    "SupportSquareEnv",
    "action_features",
    "curriculum_pairs",
    "exploration_bonus",
    "greedy_path",
    "direction_index",
    "exploration_value",
    "is_terminal",
    "path_area",
    "pretrain_curriculum",
    "run_episode",
    "state_from_vectors",
    "state_index",
    "state_name",
    "transition_reward",
]

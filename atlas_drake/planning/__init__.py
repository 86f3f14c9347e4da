"""The planning layer: the gait planner and the scripted motions.

- ``planner``: ``GaitPlanner``, the LeafSystem (ports, state, events);
- ``phases``: the phase machine over a plan value; ``com_driver``: the agents' moves,
  rewards and checks; ``action_maps``: actions to joint targets; ``robot_view``: the
  measured state and FK of commands;
- ``plan``: the plan value, its records, GaitPhase and status names (free of Drake);
- ``agents``: the three agents, made, saved and loaded;
- ``scripted_step`` and ``motion_targets``: scripted sources of targets (exams);
- ``config``: ``GaitConfig`` and ``LoadTransferConfig``.
"""

"""The simulation layer: the scenario, the station (one diagram factory), the walk.

- ``scenario``: ``Scenario`` (every parameter of a run, YAML), ``load_scenario``;
- ``station``: ``build_station`` (plant, controller, a target source, loggers,
  Meshcat) and ``make_simulator``;
- ``walk_diagram``: ``walk_targets``, the walk's planner -> safety -> smoother source;
- ``walk``: ``walk(scenario, folder)``, a whole walk writing its run folder.
"""

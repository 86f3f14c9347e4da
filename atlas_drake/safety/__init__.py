"""The safety layer: static stability and falls.

- ``polygon``: the ground-plane geometry (support polygon, margins, penalty band,
  goal region), free of Drake;
- ``status``: the ``safety_status`` entries and fall reasons, free of Drake;
- ``falls``: the fall tests and the Simulator monitor;
- ``system``: ``SupportPolygonSafety``, the LeafSystem;
- ``config``: ``SafetyConfig``.
"""

"""The control layer: the joint controller and the target smoother.

- ``computed_torque``: ``ComputedTorqueController`` (the LeafSystem) and the
  ``pd_gravity`` baseline;
- ``acceleration``: joint PD made consistent with the stance soles;
- ``wrench``: friction pyramids, the contact-force distribution, feasibility checks;
- ``smoother``: ``TargetSmoother`` between the approved targets and the controller;
- ``config``: ``ControllerConfig``.
"""

"""The control layer: the joint controllers and the target smoother.

- ``whole_body_qp``: ``WholeBodyQpController`` (the default controller, a LeafSystem):
  one QP a control cycle over the stance soles' contact forces;
- ``qp_formulation``: that QP's cost and constraints from the tick's dynamics and tasks
  (numpy only);
- ``qp_solver``: the ``QpSolver`` interface and ``DaqpSolver``;
- ``computed_torque``: ``ComputedTorqueController`` (the LeafSystem) and the
  ``pd_gravity`` baseline;
- ``acceleration``: joint PD made consistent with the stance soles;
- ``wrench``: friction pyramids, the contact-force distribution, feasibility checks;
- ``smoother``: ``TargetSmoother`` between the approved targets and the controller;
- ``ports``: the ports every controller declares;
- ``config``: ``ControllerConfig``.
"""

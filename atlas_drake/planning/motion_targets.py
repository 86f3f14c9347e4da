"""MotionTargets: a fixed motion and support mode as the controller's target source."""

import numpy as np

from atlas_drake.robot.contact import SupportMode
from atlas_drake.robot.systems import NoWitnessLeafSystem


class MotionTargets(NoWitnessLeafSystem):
    """Outputs a motion (``kinematics.motion``) evaluated at the context time.

    (Not Drake's TrajectorySource: the controller takes the state and the acceleration
    on two ports, and the motions here are closed-form, exact at any time.)

    Output ports: ``desired_state`` (60: q_d, v_d in actuator order [rad, rad/s]),
    ``desired_acceleration`` (30 [rad/s^2]), ``support_mode`` (1, constant).
    """

    def __init__(self, motion, support_mode: SupportMode = SupportMode.DOUBLE):
        super().__init__()
        self._motion = motion
        n = len(motion.q_end)
        self.DeclareVectorOutputPort("desired_state", 2 * n, self._calc_state)
        self.DeclareVectorOutputPort("desired_acceleration", n, self._calc_acceleration)
        self.DeclareVectorOutputPort(
            "support_mode", 1, lambda context, out: out.SetFromVector([float(support_mode)])
        )

    def _calc_state(self, context, output):
        q, v, _ = self._motion.eval(context.get_time())
        output.SetFromVector(np.concatenate([q, v]))

    def _calc_acceleration(self, context, output):
        output.SetFromVector(self._motion.eval(context.get_time())[2])

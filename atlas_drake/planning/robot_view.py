"""The planner's view of the robot: the measured state and forward kinematics of commands."""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from atlas_drake.robot.contact import SIDES
from atlas_drake.robot.model import AtlasModel, com_position
from atlas_drake.safety.polygon import goal_point


class RobotView:
    """Two scratch plant contexts: ``measured`` (set from the estimated state at the start
    of every planner update) and one for forward kinematics of commanded positions.

    Neither carries information between updates: both are overwritten before use. Within
    an update the measured soles' poses are computed once, and the commanded context is
    set only when asked for other positions than it holds (a tick asks for the same
    commanded posture's kinematics several times).
    """

    def __init__(self, plant: MultibodyPlant, model: AtlasModel):
        self.plant, self.model = plant, model
        self.measured = plant.CreateDefaultContext()
        self._commanded = plant.CreateDefaultContext()
        self._sole_frames = {s: model.sole_frame(plant, s) for s in SIDES}
        self._measured_soles = {}  # side -> X_WS of this update's measured state
        self._commanded_q = None  # the positions in the commanded context, as bytes

    def set_measured(self, x: np.ndarray) -> None:
        """Plant positions and velocities (nq + nv) of this update."""
        self.plant.SetPositionsAndVelocities(self.measured, x)
        self._measured_soles = {}

    def sole_poses(self, sides=SIDES) -> dict:
        """side -> measured X_WS."""
        poses = self._measured_soles
        for s in sides:
            if s not in poses:
                poses[s] = self._sole_frames[s].CalcPoseInWorld(self.measured)
        return {s: poses[s] for s in sides}

    def com(self) -> np.ndarray:
        """Measured p_WCm (3) [m]."""
        return com_position(self.plant, self.measured, self.model)

    def com_velocity(self) -> np.ndarray:
        """Measured v_WCm (3) [m/s]."""
        return self.plant.CalcCenterOfMassTranslationalVelocityInWorld(
            self.measured, [self.model.instance]
        )

    def commanded_com(self, q_cmd: np.ndarray) -> np.ndarray:
        """p_WCm (3) of commanded plant positions [m]."""
        self._set_commanded(q_cmd)
        return com_position(self.plant, self._commanded, self.model)

    def commanded_sole_poses(self, q_cmd: np.ndarray, sides=SIDES) -> dict:
        """side -> X_WS of commanded plant positions."""
        self._set_commanded(q_cmd)
        return {s: self._sole_frames[s].CalcPoseInWorld(self._commanded) for s in sides}

    def goal_point(self, goal_kind: str) -> np.ndarray:
        """(2,) the CoM goal: the measured centre of the goal sole, or of both."""
        centres = {s: X.translation()[:2] for s, X in self.sole_poses().items()}
        return goal_point(centres, goal_kind)

    def _set_commanded(self, q_cmd: np.ndarray) -> None:
        q = np.asarray(q_cmd, dtype=float).tobytes()
        if q != self._commanded_q:
            self.plant.SetPositions(self._commanded, q_cmd)
            self._commanded_q = q

"""Action maps: how one compass action of an agent becomes new joint targets.

Each tick of an action is a displacement ``dp`` [m] of the CoM in the compass frame (x
forward = north, y left = west; ``planning.com_driver`` makes it from the action's
direction), applied to the commanded plant positions ``q_cmd`` with the stance soles
where they measure (``context``: a plant context at the measured state). Two maps
share the ``ActionMap`` protocol:

- ``ComJacobianMap`` (``com_jacobian``): the constrained CoM Jacobian step
  (``PostureSolver.com_step``): the CoM moves by the displacement with the stance soles
  fixed, the pelvis upright and at the nominal height; in single support only the
  stance leg and the base move.
  In a walk to a goal the displacement's axes are those of the compass frame
  (``heading``: the stance sole's yaw) and the pelvis keeps ``R_WP`` (a turning walk).
- ``ThesisMap`` (``thesis``): joint sets: double support, hip roll and ankle roll of
  both legs together (feet stay parallel to the ground) for the frontal component and
  torso pitch (``back_bky``) for the sagittal one; single support, the stance leg's hip
  and ankle roll (frontal) and hip and ankle pitch (sagittal), with the swing leg's hip
  angles changed alike so it stays aligned with the stance leg. In double support the
  left leg then takes a small IK correction that keeps its sole in place (the hips'
  mirrored offsets make the common roll only approximately a parallelogram). Each
  set's angle increment is ``increment`` divided by its CoM lever (dCoM / dangle at the
  nominal posture, by forward kinematics).
"""

from typing import Protocol

import numpy as np

from atlas_drake.kinematics.posture import (
    PostureSolver,
    PostureTasks,
    place_on_sole,
    sole_poses,
    swing_leg_ik,
)
from atlas_drake.robot.contact import SIDE_PREFIX, SIDES, other_side
from atlas_drake.robot.model import AtlasModel, com_position


class ActionMap(Protocol):
    """Maps a compass action to new commanded plant positions."""

    def apply(self, q_cmd, dp, stance, context, plant, model, heading=0.0, R_WP=None) -> np.ndarray:
        """q_cmd moved so the CoM goes by ``dp`` [m] (2), in the frame turned by
        ``heading`` [rad] from the world; ``R_WP``: the pelvis orientation to keep
        (None: upright with the stance soles' mean yaw); may raise ``PostureError``
        when no posture does it."""
        ...


def make_action_map(name: str, plant, model, q_nominal, solver, pelvis_z, config) -> ActionMap:
    """The action map called ``name`` ("com_jacobian" or "thesis")."""
    if name == "com_jacobian":
        return ComJacobianMap(solver, pelvis_z)
    return ThesisMap(plant, model, q_nominal, solver, config.thesis_limit_margin)


class ComJacobianMap:
    """Action -> the constrained CoM-Jacobian step (see the module docstring)."""

    def __init__(self, solver: PostureSolver, pelvis_z: float):
        self._solver, self._pelvis_z = solver, pelvis_z

    def apply(self, q_cmd, dp, stance, context, plant, model, heading=0.0, R_WP=None) -> np.ndarray:
        """q_cmd moved so the CoM goes by ``dp`` [m] (compass frame)."""
        soles = sole_poses(plant, context, model, stance)
        dp = np.asarray(dp, dtype=float)
        if heading != 0.0:  # the action's axes are those of the (stance) sole's frame
            c, s = np.cos(heading), np.sin(heading)
            dp = np.array([c * dp[0] - s * dp[1], s * dp[0] + c * dp[1]])
        tasks = PostureTasks(soles, None, R_WP=R_WP, pelvis_z=self._pelvis_z)
        return self._solver.com_step(q_cmd, tasks, dp, free_legs=stance)


class ThesisMap:
    """Action -> joint-set increments of the thesis (see the module docstring)."""

    def __init__(
        self, plant, model: AtlasModel, q_nominal, solver: PostureSolver, limit_margin: float
    ):
        self._model, self._solver = model, solver
        n = len(model.joint_names)

        def vec(entries):
            d = np.zeros(n)
            for name, sign in entries:
                d[model.index(name)] = sign
            return d

        roll_both = vec([("l_leg_hpx", 1), ("r_leg_hpx", 1), ("l_leg_akx", -1), ("r_leg_akx", -1)])
        pitch_torso = vec([("back_bky", 1)])
        self._double = (
            self._scaled(plant, q_nominal, pitch_torso, 0),
            self._scaled(plant, q_nominal, roll_both, 1),
        )
        self._single = {}
        for stance in SIDES:
            swing = other_side(stance)
            ps, pw = SIDE_PREFIX[stance], SIDE_PREFIX[swing]
            frontal = vec(
                [
                    (f"{ps}_leg_hpx", 1),
                    (f"{ps}_leg_akx", -1),
                    (f"{pw}_leg_hpx", 1),
                    (f"{pw}_leg_akx", -1),
                ]
            )
            sagittal = vec([(f"{ps}_leg_hpy", 1), (f"{ps}_leg_aky", -1), (f"{pw}_leg_hpy", 1)])
            self._single[stance] = (
                self._scaled(plant, q_nominal, sagittal, 0, stance),
                self._scaled(plant, q_nominal, frontal, 1, stance),
            )
        # Keep clear of the hard joint limits: a joint driven onto its stop jolts the body.
        self._lower = model.position_lower + limit_margin
        self._upper = model.position_upper - limit_margin

    def _scaled(self, plant, q_nominal, d, axis, stance="right"):
        """d scaled so it moves the CoM by 1 m per unit along +axis, to first order (FK
        with the stance sole kept where it is: it is the body that moves over the feet)."""
        model = self._model
        ctx = plant.CreateDefaultContext()
        plant.SetPositions(ctx, q_nominal)
        X = sole_poses(plant, ctx, model, (stance,))
        h = 1e-4
        coms = []
        for sign in (-1.0, 1.0):
            q = np.array(q_nominal)
            q[model.q_index] += sign * h * d
            q = place_on_sole(self._solver, q, stance, X[stance])
            plant.SetPositions(ctx, q)
            coms.append(com_position(plant, ctx, model)[axis])
        lever = (coms[1] - coms[0]) / (2 * h)
        return d / lever

    def apply(self, q_cmd, dp, stance, context, plant, model, heading=0.0, R_WP=None) -> np.ndarray:
        """q_cmd with the joint sets moved for a CoM displacement ``dp`` [m].

        The joint sets act in the body's frame, which in a turning walk is already
        (about) the stance sole's: ``heading`` and ``R_WP`` are not needed."""
        dx, dy = dp
        sets = self._double if len(stance) == 2 else self._single[stance[0]]
        q = np.array(q_cmd)
        joints = q[model.q_index] + dx * sets[0] + dy * sets[1]
        q[model.q_index] = np.clip(joints, self._lower, self._upper)
        soles = sole_poses(plant, context, model, stance)
        q = place_on_sole(self._solver, q, stance[-1], soles[stance[-1]])  # right in double
        if len(stance) == 2:
            # The legs' hip offsets are mirrored, so rolling both legs alike is not an
            # exact parallelogram: close the chain with the left leg (a small IK
            # correction of its six joints keeps the left sole where it is).
            q = swing_leg_ik(self._solver, q, "left", soles["left"])
        return q

"""Whole-body inverse kinematics for target postures: Gauss-Newton on Drake's Jacobians.

``PostureSolver`` finds plant positions q that put chosen frames where they must be
(the stance soles where they *actually* are, a swing sole on its path), keep the
pelvis upright and place the CoM's ground projection at a target, by moving only
the free floating base and the leg joints (the thesis' joint sets; arms, back and
neck keep their values). Each iteration takes the minimum-norm step of the stacked
task Jacobians (in velocity coordinates, mapped to q through the quaternion), so
the result is the posture closest to the start that meets the tasks.

The one-step version, ``com_step``, is the constrained CoM Jacobian used by the
``com_jacobian`` action map: the joint increment that moves the CoM by a given
ground displacement with the stance soles fixed and the pelvis orientation kept.

Why not Drake's ``InverseKinematics``: the planner solves a posture every tick from a
start a hair away from the answer; a few warm-started Gauss-Newton steps on Drake's
Jacobians do that without building and solving a nonlinear program each time.
"""

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from atlas_drake.kinematics.motion import JointPath, smoothstep5, swing_path
from atlas_drake.robot.contact import SIDES, other_side
from atlas_drake.robot.model import AtlasModel, com_position
from atlas_drake.validation import Range, check_ranges, positive

#: A frame's origin in its own frame: the point whose Jacobian the tasks take [m].
_ORIGIN = np.zeros(3)


class PostureError(RuntimeError):
    """No posture meets the tasks within tolerance and joint limits."""


@dataclass
class PostureTasks:
    """What a posture must satisfy (all in the world frame W).

    ``soles``: side -> X_WS, the pose each listed sole must have.
    ``p_WCm_xy``: the CoM's ground projection [m], or None to leave it free.
    ``R_WP``: the pelvis orientation, or None for upright with the soles' mean yaw.
    ``pelvis_z``: the pelvis origin's height [m], or None to leave it free.
    ``upright``: False drops the pelvis orientation task altogether.
    """

    soles: dict
    p_WCm_xy: np.ndarray | None = None
    R_WP: RotationMatrix | None = None
    pelvis_z: float | None = None
    upright: bool = True


class PostureSolver:
    """Gauss-Newton IK over the floating base and the leg joints (see module doc)."""

    def __init__(self, plant: MultibodyPlant, model: AtlasModel, max_iterations: int = 30):
        self._plant = plant
        self._model = model
        self._context = plant.CreateDefaultContext()
        self._world = plant.world_frame()
        self._pelvis = model.pelvis(plant).body_frame()
        self._soles = {s: model.sole_frame(plant, s) for s in SIDES}
        self._legs = {s: model.leg(s) for s in SIDES}
        self._nv = plant.num_velocities()
        self._max_iterations = max_iterations
        self._column_sets = {}  # (legs, base) -> the free velocity columns (_free_columns)
        self._base = True
        self._columns = self._free_columns(SIDES, True)

    def _free_columns(self, legs, base: bool) -> np.ndarray:
        """The velocity columns that move: the base's (if ``base``) and the legs' joints."""
        key = (tuple(legs), base)
        if key not in self._column_sets:
            joints = [self._model.v_index[self._legs[s]] for s in legs]
            self._column_sets[key] = np.concatenate(([np.arange(6)] if base else []) + joints)
        return self._column_sets[key]

    def solve(
        self,
        q_start: np.ndarray,
        tasks: PostureTasks,
        tolerance: float = 1e-7,
        free_legs=SIDES,
        free_base: bool = True,
    ) -> np.ndarray:
        """Plant positions meeting ``tasks``, starting from (and closest to) q_start.

        Only the joints of ``free_legs`` and (if ``free_base``) the floating base
        move; with the base fixed, the pelvis tasks are dropped.
        """
        plant, ctx = self._plant, self._context
        self._columns = self._free_columns(free_legs, free_base)
        self._base = free_base
        q = np.array(q_start, dtype=float)
        try:
            for _ in range(self._max_iterations):
                plant.SetPositions(ctx, q)
                J, err = self._stack(tasks)
                if np.max(np.abs(err)) < tolerance:
                    break
                q = self._step(q, J, err)
            else:
                plant.SetPositions(ctx, q)
                _, err = self._stack(tasks)
                if np.max(np.abs(err)) > 1e3 * tolerance:
                    raise PostureError(
                        f"posture tasks not met: max error {np.max(np.abs(err)):.2e}"
                    )
        finally:
            self._columns, self._base = self._free_columns(SIDES, True), True
        for s in free_legs:
            i = self._legs[s]
            legs = q[self._model.q_index[i]]
            if np.any(legs < self._model.position_lower[i] - 1e-9) or np.any(
                legs > self._model.position_upper[i] + 1e-9
            ):
                raise PostureError(f"posture outside the {s} leg's joint limits")
        return q

    def com_step(
        self, q: np.ndarray, tasks: PostureTasks, dp_xy: np.ndarray, free_legs=SIDES
    ) -> np.ndarray:
        """One constrained-CoM-Jacobian step: q moved so the CoM shifts by dp_xy [m].

        The other tasks (soles, pelvis) are held; only the base and ``free_legs`` move.
        """
        self._plant.SetPositions(self._context, q)
        p = com_position(self._plant, self._context, self._model)
        shifted = PostureTasks(
            tasks.soles, p[:2] + np.asarray(dp_xy), tasks.R_WP, tasks.pelvis_z, tasks.upright
        )
        self._columns = self._free_columns(free_legs, True)
        try:
            J, err = self._stack(shifted)
            return self._step(np.array(q, dtype=float), J, err)
        finally:
            self._columns = self._free_columns(SIDES, True)

    def _step(self, q, J, err) -> np.ndarray:
        Js = J[:, self._columns]
        dv_s = np.linalg.lstsq(Js, err, rcond=1e-9)[0]
        dv = np.zeros(self._nv)
        dv[self._columns] = dv_s
        qdot = self._plant.MapVelocityToQDot(self._context, dv)
        q = q + qdot
        q[:4] /= np.linalg.norm(q[:4])  # the pelvis quaternion
        return q

    def _stack(self, tasks: PostureTasks) -> tuple[np.ndarray, np.ndarray]:
        """Stacked task Jacobians (rows, nv) and errors (rows) at the current context."""
        plant, ctx, W = self._plant, self._context, self._world
        rows, errs = [], []
        for side, X_WS_goal in tasks.soles.items():
            frame = self._soles[side]
            X_WS = frame.CalcPoseInWorld(ctx)
            rows.append(
                plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, frame, _ORIGIN, W, W)
            )
            errs.append(_pose_error(X_WS, X_WS_goal))
        if not self._base or not tasks.upright:
            if len(rows) == 1:  # one sole (placing the base, a swing leg): nothing to stack
                return rows[0], errs[0]
            return np.vstack(rows), np.concatenate(errs)
        R_WP_goal = tasks.R_WP if tasks.R_WP is not None else _upright(tasks.soles)
        X_WP = self._pelvis.CalcPoseInWorld(ctx)
        J_P = plant.CalcJacobianSpatialVelocity(
            ctx, JacobianWrtVariable.kV, self._pelvis, _ORIGIN, W, W
        )
        rows.append(J_P[:3])
        errs.append(_rotation_error(X_WP.rotation(), R_WP_goal))
        if tasks.pelvis_z is not None:
            rows.append(J_P[5:6])
            errs.append([tasks.pelvis_z - X_WP.translation()[2]])
        if tasks.p_WCm_xy is not None:
            J_com = plant.CalcJacobianCenterOfMassTranslationalVelocity(
                ctx, [self._model.instance], JacobianWrtVariable.kV, W, W
            )
            rows.append(J_com[:2])
            errs.append(np.asarray(tasks.p_WCm_xy) - com_position(plant, ctx, self._model)[:2])
        return np.vstack(rows), np.concatenate(errs)


def _rotation_error(R: RotationMatrix, R_goal: RotationMatrix) -> np.ndarray:
    """Rotation vector (in W) that turns R into R_goal."""
    aa = (R_goal @ R.inverse()).ToAngleAxis()
    return aa.axis() * aa.angle()


def _pose_error(X: RigidTransform, X_goal: RigidTransform) -> np.ndarray:
    """[rotation error; translation error] in W, matching a spatial velocity."""
    return np.concatenate(
        [_rotation_error(X.rotation(), X_goal.rotation()), X_goal.translation() - X.translation()]
    )


def _upright(soles: dict) -> RotationMatrix:
    """Upright orientation with the mean yaw of the given soles."""
    yaws = [RollPitchYaw(X.rotation()).yaw_angle() for X in soles.values()]
    return RotationMatrix.MakeZRotation(
        float(np.arctan2(np.mean(np.sin(yaws)), np.mean(np.cos(yaws))))
    )


def sole_poses(plant: MultibodyPlant, context, model: AtlasModel, sides=SIDES) -> dict:
    """side -> X_WS of the sole frames in a plant context."""
    return {s: model.sole_frame(plant, s).CalcPoseInWorld(context) for s in sides}


@dataclass
class SwingPlan:
    """How the swing sole travels (``motion.swing_path`` then a touch-down probe) and how
    its touch-down is confirmed."""

    lift_height: float = 0.05  # clearance above the higher end point [m]
    duration: float = 2.0  # lift + forward + lower [s]
    landing_depth: float = 0.001  # the path ends this far below the floor [m]
    probe_depth: float = 0.01  # then keeps descending this much further [m]
    probe_duration: float = 1.5  # over this time; no touch-down by then is a failure [s]
    # Swing-foot normal force that confirms touch-down [N]; the walk's planner raises it to
    # five standard deviations of the sensors' noise where that is more
    # (``robot.contact.touchdown_threshold``); the scripted step reads exact forces:
    touchdown_force: float = 5.0
    samples: int = 61  # IK samples along the path of a precomputed joint path [-]
    # The horizontal move starts this much of the path before the lift ends, and ends as
    # much after the lowering begins (``motion.swing_path``; 0: one after the other) [-]:
    overlap: float = 0.0
    # A sole that moves forward (more than 5 cm along its own x) pitches toe-down by up
    # to this much as it lifts, level again when the move ends: the rear leg of a long
    # step cannot lift its sole flat within the ankle's pitch range [rad].
    toe_off_pitch: float = 0.0

    RANGES: ClassVar[dict] = {
        "lift_height": Range(0.0, 0.3, "m"),
        "duration": positive(60.0, "s"),
        "landing_depth": Range(0.0, 0.05, "m"),
        "probe_depth": Range(0.0, 0.1, "m"),
        "probe_duration": positive(60.0, "s"),
        "touchdown_force": positive(1000.0, "N"),
        "samples": Range(2, 10000),
        "overlap": Range(0.0, 1.0 / 6.0),
        "toe_off_pitch": Range(0.0, 0.6, "rad"),
    }

    def validate(self, section: str) -> "SwingPlan":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check_ranges(section, self)
        return self


#: A swing sole pitches toe-down (``SwingPlan.toe_off_pitch``) when it moves forward by
#: more than this along its own x [m].
TOE_OFF_TRAVEL = 0.05


class SwingSolePath:
    """Where the swing sole centre must be at time t, in the world frame.

    ``motion.swing_path`` from ``p_start`` to the landing point (z = -landing_depth)
    over ``plan.duration``, then a straight probe down by ``plan.probe_depth`` over
    ``plan.probe_duration`` (touch-down is found by contact force even where the floor
    is lower than expected). The sole keeps its start orientation ``R_WS``, or, given a
    landing yaw ``yaw_land`` [rad], turns about the world z to it while it moves over
    the ground (the middle third of the path, with the same time law), lifted. A sole
    that moves forward pitches toe-down by ``plan.toe_off_pitch`` as it lifts, level
    again by the end of the move.
    """

    def __init__(
        self,
        X_WS_start: RigidTransform,
        p_W_land,
        plan: SwingPlan,
        t0: float,
        yaw_land: float | None = None,
    ):
        self.R_WS = X_WS_start.rotation()
        self.p_start = X_WS_start.translation().copy()
        self.p_end = np.array([p_W_land[0], p_W_land[1], -plan.landing_depth])
        self.plan, self.t0 = plan, float(t0)
        self.end_time = self.t0 + plan.duration + plan.probe_duration
        self.turn = 0.0
        if yaw_land is not None:
            R = self.R_WS.matrix()
            self.turn = float(
                np.remainder(yaw_land - np.arctan2(R[1, 0], R[0, 0]) + np.pi, 2 * np.pi) - np.pi
            )
        forward = (self.p_end - self.p_start) @ self.R_WS.matrix()[:, 0]
        self.toe_off = plan.toe_off_pitch if forward > TOE_OFF_TRAVEL else 0.0

    def pose(self, t: float) -> RigidTransform:
        plan, tau = self.plan, t - self.t0
        if tau <= plan.duration:
            p = swing_path(
                self.p_start,
                self.p_end,
                plan.lift_height,
                max(tau, 0.0) / plan.duration,
                plan.overlap,
            )
        else:
            s = min((tau - plan.duration) / plan.probe_duration, 1.0)
            p = self.p_end - np.array([0.0, 0.0, plan.probe_depth * s])
        if self.turn == 0.0 and self.toe_off == 0.0:
            return RigidTransform(self.R_WS, p)
        s = min(max(3.0 * tau / plan.duration - 1.0, 0.0), 1.0)
        R = RotationMatrix.MakeZRotation(smoothstep5(s)[0] * self.turn) @ self.R_WS
        if self.toe_off != 0.0:  # rises with the lift, back to level by the move's end
            lift = min(max(3.0 * tau / plan.duration, 0.0), 1.0)
            pitch = self.toe_off * (smoothstep5(lift)[0] - smoothstep5(s)[0])
            R = R @ RotationMatrix.MakeYRotation(pitch)
        return RigidTransform(R, p)


class PutDownPath:
    """The swing sole put straight down where it is (the planner's recovery): from
    ``X_WS_start`` its height follows a quintic (zero velocity at both ends) down to
    ``-plan.landing_depth`` over ``duration``, then ``plan``'s probe; x, y and the
    orientation are kept. A sole already below the landing depth keeps descending."""

    def __init__(self, X_WS_start: RigidTransform, plan: SwingPlan, t0: float, duration: float):
        self.R_WS = X_WS_start.rotation()
        self.p_start = X_WS_start.translation().copy()
        self.z_end = min(-plan.landing_depth, float(self.p_start[2]))
        self.plan, self.t0, self.duration = plan, float(t0), float(duration)
        self.end_time = self.t0 + self.duration + plan.probe_duration

    def pose(self, t: float) -> RigidTransform:
        tau, p = t - self.t0, self.p_start.copy()
        if tau <= self.duration:
            s = smoothstep5(max(tau, 0.0) / self.duration)[0]
            p[2] = self.p_start[2] + (self.z_end - self.p_start[2]) * s
        else:
            s = min((tau - self.duration) / self.plan.probe_duration, 1.0)
            p[2] = self.z_end - self.plan.probe_depth * s
        return RigidTransform(self.R_WS, p)


def place_on_sole(solver: PostureSolver, q: np.ndarray, side: str, X_WS: RigidTransform):
    """q with its floating base moved so that sole ``side`` is at X_WS."""
    return solver.solve(q, PostureTasks({side: X_WS}, upright=False), free_legs=())


def swing_leg_ik(solver: PostureSolver, q: np.ndarray, swing: str, X_WS: RigidTransform):
    """q with the swing leg's six joints moved so its sole is at X_WS (body fixed)."""
    return solver.solve(q, PostureTasks({swing: X_WS}), free_legs=(swing,), free_base=False)


def swing_joint_path(
    solver: PostureSolver,
    model: AtlasModel,
    q_body: np.ndarray,
    X_WS_stance: RigidTransform,
    stance: str,
    p_W_land: np.ndarray,
    plan: SwingPlan,
    t0: float,
) -> JointPath:
    """Joint path that moves the swing leg alone along a ``SwingSolePath``.

    The body (stance leg, pelvis, torso, arms) keeps its targets ``q_body`` (plant
    positions), with the base placed so the stance sole is at ``X_WS_stance``: moving
    the stance leg during the swing would accelerate the whole body over the stance
    foot and ask for centre-of-pressure shifts the sole cannot give. ``p_W_land`` is
    the landing point (x, y) of the swing sole centre.
    """
    swing = other_side(stance)
    plant, ctx = solver._plant, solver._context
    q = place_on_sole(solver, q_body, stance, X_WS_stance)
    plant.SetPositions(ctx, q)
    path = SwingSolePath(model.sole_frame(plant, swing).CalcPoseInWorld(ctx), p_W_land, plan, t0)
    probe = max(2, int(plan.samples * plan.probe_duration / plan.duration))
    times = np.concatenate(
        [
            t0 + plan.duration * np.linspace(0.0, 1.0, plan.samples),
            t0 + plan.duration + plan.probe_duration * np.linspace(0.0, 1.0, probe)[1:],
        ]
    )
    samples = []
    for t in times:
        q = swing_leg_ik(solver, q, swing, path.pose(t))
        samples.append(q[model.q_index])
    return JointPath(times, np.array(samples))

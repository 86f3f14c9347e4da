"""StateEstimator: the plant state as the robot knows it, from its instruments.

Each sensing cycle (``config.period``, in its ``robot.cycle.SENSING`` phase: after the
plant's step to the tick, before the planner and the controller read the estimate):

1. Orientation R_WP from the IMU's attitude output; angular velocity w_WP = R_WP w_P
   from the gyroscope.
2. Joint positions from the encoders; joint velocities low-pass filtered (first order,
   ``velocity_cutoff``).
3. Contact from the foot force-torque sensors: a foot whose normal force exceeds
   ``contact_force`` stands (a sensor that reads nothing, NaN, keeps its foot's last
   contact, weighted as ``contact_force``; an encoder that reads nothing keeps the last
   estimate of its joint). When a foot starts standing, its sole's position is
   anchored in the world where the current estimate puts it.
4. Leg odometry: with the joints and R_WP, forward kinematics gives each standing
   sole's position p_PS and velocity relative to the pelvis; the pelvis is where the
   anchors say, ``p_WP = anchor - p_PS`` (feet weighted by their normal forces), and
   moves with ``v_WP = -v_PS`` (the sole is still). The IMU's acceleration carries the
   velocity between odometry corrections (a complementary filter of bandwidth
   ``imu_fusion``), and alone when no foot stands.

The estimate starts from the robot's known start pose (``x0``). Its output
``estimated_state`` has the plant state's layout, so every system that read the plant's
state reads it unchanged.
"""

import math

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import EventStatus

from atlas_drake.robot.contact import SIDES
from atlas_drake.robot.cycle import SENSING, event_offset
from atlas_drake.robot.joints import JOINT_GROUPS
from atlas_drake.robot.model import AtlasModel
from atlas_drake.robot.systems import NoWitnessLeafSystem
from atlas_drake.sensing.config import SensorsConfig
from atlas_drake.sensing.sensors import GRAVITY_W

# Discrete state layout.
_P, _V, _ANCHOR_L, _ANCHOR_R, _CONTACT, _VJ = (
    slice(0, 3),
    slice(3, 6),
    slice(6, 9),
    slice(9, 12),
    slice(12, 14),
    slice(14, 44),
)
_ANCHORS = {"left": _ANCHOR_L, "right": _ANCHOR_R}
STATE_SIZE = 44


class StateEstimator(NoWitnessLeafSystem):
    """Pelvis pose and velocity by leg odometry and the IMU; joints by the encoders.

    Input ports: ``joint_positions`` (30) [rad], ``joint_velocities`` (30) [rad/s] (both
    actuator order), ``imu_angular_velocity`` (3, in P) [rad/s],
    ``imu_linear_acceleration`` (3, specific force in P) [m/s^2], ``imu_orientation``
    (4, quaternion wxyz of R_WP), ``foot_wrenches`` (12: per foot [torque; force] about So
    in S) [N m, N].

    Output port: ``estimated_state`` (nq + nv), the plant state's layout [m, rad, m/s,
    rad/s], from the discrete state (no direct feedthrough).

    Discrete state (44): p_WP (3) [m], v_WP (3) [m/s], the two sole anchors (3 + 3) [m],
    contact flags (2), filtered joint velocities (30) [rad/s].
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        model: AtlasModel,
        config: SensorsConfig,
        x0: np.ndarray,
        time_step: float,
    ):
        super().__init__()
        self._plant, self._model, self._dt = plant, model, float(config.period)
        self._context = plant.CreateDefaultContext()  # scratch: set each update
        self._nq, self._nv = plant.num_positions(), plant.num_velocities()
        self._qi, self._vi = model.q_index, model.v_index
        self._soles = {s: model.sole_frame(plant, s) for s in SIDES}
        self._contact_force = config.contact_force
        wc_dt = self._dt * config.velocity_cutoff
        self._alpha_v = wc_dt / (1.0 + wc_dt)  # first-order low-pass, discretised
        self._k_fuse = min(1.0, self._dt * config.imu_fusion)
        self._x0 = np.array(x0, dtype=float)
        self._latency = float(config.latency)  # made up by prediction (``_predict``)
        n = len(model.joint_names)
        self._ports = {
            name: self.DeclareVectorInputPort(name, size)
            for name, size in (
                ("joint_positions", n),
                ("joint_velocities", n),
                ("imu_angular_velocity", 3),
                ("imu_linear_acceleration", 3),
                ("imu_orientation", 4),
                ("foot_wrenches", 12),
            )
        }
        # Optional (may be left unconnected): the FaultMonitor's flags of the encoders
        # not to trust.
        self._faults_port = self.DeclareVectorInputPort("encoder_faults", n)
        self._leg_side = {
            i: side
            for i, name in enumerate(model.joint_names)
            for side, group in (("left", "left_leg"), ("right", "right_leg"))
            if JOINT_GROUPS[group](name)
        }
        self._state = self.DeclareDiscreteState(self._initial_state(self._x0))
        # The output starts at x0 (other systems' initialization events read it).
        self._estimate = self.DeclareDiscreteState(self._x0.copy())
        self.DeclarePeriodicDiscreteUpdateEvent(
            config.period, event_offset(config.period, time_step, SENSING), self._update
        )
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclareStateOutputPort("estimated_state", self._estimate)

    def _initial_state(self, x0: np.ndarray) -> np.ndarray:
        s = np.zeros(STATE_SIZE)
        s[_P] = x0[4:7]
        s[_VJ] = x0[self._nq + self._vi]
        return s

    def set_start(self, context, x0: np.ndarray) -> None:
        """The robot's known start state (plant layout) in a (estimator) context."""
        x0 = np.asarray(x0, dtype=float)
        context.SetDiscreteState(int(self._state), self._initial_state(x0))
        context.SetDiscreteState(int(self._estimate), x0)

    def _initialize(self, context, discrete_state):
        s = context.get_discrete_state(self._state).get_value().copy()
        start = context.get_discrete_state(self._estimate).get_value()
        self._odometry(context, s, first=True)
        discrete_state.get_mutable_vector(self._state).SetFromVector(s)
        discrete_state.get_mutable_vector(self._estimate).SetFromVector(start)
        return EventStatus.Succeeded()

    def _update(self, context, discrete_state):
        s = context.get_discrete_state(self._state).get_value().copy()
        x = self._odometry(context, s, first=False)
        if self._latency > 0.0:
            x = self._predict(x, self._latency)
        discrete_state.get_mutable_vector(self._state).SetFromVector(s)
        discrete_state.get_mutable_vector(self._estimate).SetFromVector(x)
        return EventStatus.Succeeded()

    def _odometry(self, context, s: np.ndarray, first: bool) -> np.ndarray:
        """Advances the estimator's state ``s`` by one step (in place); returns the
        estimated plant state."""
        plant, ctx, ports = self._plant, self._context, self._ports
        q_j = ports["joint_positions"].Eval(context)
        v_meas = ports["joint_velocities"].Eval(context)
        if np.isnan(q_j).any() or np.isnan(v_meas).any():  # an encoder reads nothing
            q_j, v_meas = self._fill_dropouts(context, s, q_j, v_meas)
        s[_VJ] = v_meas if first else s[_VJ] + self._alpha_v * (v_meas - s[_VJ])
        q_WP = _unit_quaternion(ports["imu_orientation"].Eval(context))
        R_WP = _rotation_matrix(q_WP)
        w_W = R_WP @ ports["imu_angular_velocity"].Eval(context)
        a_W = R_WP @ ports["imu_linear_acceleration"].Eval(context) + GRAVITY_W
        wrenches = ports["foot_wrenches"].Eval(context)

        # FK with the pelvis at the origin, oriented R_WP, moving with w_W only: the
        # soles' positions and velocities relative to the pelvis, in W.
        x = np.zeros(self._nq + self._nv)
        x[:4] = q_WP
        x[self._qi] = q_j
        x[self._nq : self._nq + 3] = w_W
        x[self._nq + self._vi] = s[_VJ]
        plant.SetPositionsAndVelocities(ctx, x)
        faulty = self._faulty_leg_joints(context)
        for side, joints in faulty.items():  # a standing sole is level: its leg's joints
            i = SIDES.index(side)
            fz = wrenches[6 * i + 5]
            if fz > self._contact_force or (math.isnan(fz) and s[12 + i] > 0.5):
                self._level_the_sole(context, x, s, side, joints)
                plant.SetPositionsAndVelocities(ctx, x)
        p_rel, v_rel, weight = {}, {}, {}
        for i, side in enumerate(SIDES):
            fz = wrenches[6 * i + 5]
            standing = fz > self._contact_force
            if math.isnan(fz):  # the foot's F/T sensor reads nothing: keep its contact
                standing, fz = s[12 + i] > 0.5, self._contact_force
            p_rel[side] = self._soles[side].CalcPoseInWorld(ctx).translation()
            if standing:
                v_rel[side] = self._soles[side].CalcSpatialVelocityInWorld(ctx).translational()
                weight[side] = fz
                if s[12 + i] < 0.5 or first:  # touched down: anchor it where it is now
                    s[_ANCHORS[side]] = s[_P] + p_rel[side]
            s[12 + i] = 1.0 if standing else 0.0
        if faulty and len(weight) == 2:  # the pelvis from the leg whose encoders read
            for side in faulty:
                weight.pop(side, None)

        v_pred = s[_V] + self._dt * a_W
        if weight:
            total = sum(weight.values())
            p_odo = sum(w * (s[_ANCHORS[k]] - p_rel[k]) for k, w in weight.items()) / total
            v_odo = sum(w * -v_rel[k] for k, w in weight.items()) / total
            s[_V] = v_pred + self._k_fuse * (v_odo - v_pred)
            s[_P] = p_odo
        else:  # no foot on the ground: the IMU alone
            s[_V] = v_pred
            s[_P] = s[_P] + self._dt * s[_V]
        if first:
            s[_V] = 0.0
        for side, joints in faulty.items():
            if weight and side not in weight and s[12 + SIDES.index(side)] > 0.5:
                self._close_the_chain(context, x, s, side, joints)
        x[4:7] = s[_P]
        x[self._nq + 3 : self._nq + 6] = s[_V]
        return x

    def _predict(self, x: np.ndarray, horizon: float) -> np.ndarray:
        """The estimate ``x`` (of the readings' instant) carried ``horizon`` [s] on at its
        velocities: the readings' latency made up (positions only; a constant-velocity
        prediction, as a robot does for its known sensing delay)."""
        x = x.copy()
        nq = self._nq
        w_W = x[nq : nq + 3]
        angle = float(np.linalg.norm(w_W)) * horizon
        if angle > 0.0:
            axis = w_W / np.linalg.norm(w_W)
            turn = Quaternion(np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * axis]))
            x[:4] = (turn.multiply(Quaternion(_unit_quaternion(x[:4])))).wxyz()
        x[4:7] += horizon * x[nq + 3 : nq + 6]
        x[self._qi] += horizon * x[nq + self._vi]
        return x

    def _faulty_leg_joints(self, context) -> dict:
        """side -> the leg joints (actuator indices) whose encoders the FaultMonitor
        flags ({} when none, or the port is not connected)."""
        if not self._faults_port.HasValue(context):
            return {}
        flags = self._faults_port.Eval(context)
        out = {}
        for i in np.flatnonzero(flags > 0.5):
            if int(i) in self._leg_side:
                out.setdefault(self._leg_side[int(i)], []).append(int(i))
        return out

    def _level_the_sole(self, context, x, s, side, joints) -> None:
        """A standing leg with an encoder not to trust: its joints are where its sole
        lies level on the (flat) ground, with the pelvis's orientation from the IMU (a
        few Gauss-Newton steps from the last estimate on the sole's tilt; ``x`` changed
        in place: the joints' positions and their velocities by difference). The tilt
        fixes the leg's pitch and roll joints, not its hip yaw."""
        plant, ctx = self._plant, self._context
        last = context.get_discrete_state(self._estimate).get_value()
        qi = [self._qi[j] for j in joints]
        vi = [self._vi[j] for j in joints]
        x[qi] = last[qi]
        frame, world = self._soles[side], plant.world_frame()
        for _ in range(3):
            plant.SetPositions(ctx, x[: self._nq])
            z_S = frame.CalcPoseInWorld(ctx).rotation().matrix()[:, 2]
            error = np.cross(z_S, [0.0, 0.0, 1.0])  # the turn that levels the sole
            J = plant.CalcJacobianAngularVelocity(ctx, JacobianWrtVariable.kV, frame, world, world)[
                :, vi
            ]
            step = np.linalg.lstsq(J, error, rcond=1e-3)[0]
            x[qi] += np.clip(step, -0.2, 0.2)
        v = (x[qi] - last[qi]) / self._dt
        s[_VJ][joints] = v
        x[[self._nq + k for k in vi]] = v

    def _close_the_chain(self, context, x, s, side, joints) -> None:
        """A standing leg with an encoder not to trust, the pelvis placed by the other
        leg: its joints are where its sole stays on its anchor (the closed kinematic
        chain; a few Gauss-Newton steps from ``_level_the_sole``'s, ``x`` changed in
        place: the joints' positions and their velocities by difference)."""
        plant, ctx = self._plant, self._context
        last = context.get_discrete_state(self._estimate).get_value()
        qi = [self._qi[j] for j in joints]
        vi = [self._vi[j] for j in joints]
        target = s[_ANCHORS[side]] - s[_P]  # the sole relative to the pelvis, in W
        frame, world = self._soles[side], plant.world_frame()
        for _ in range(3):
            plant.SetPositions(ctx, x[: self._nq])
            error = target - frame.CalcPoseInWorld(ctx).translation()
            J = plant.CalcJacobianTranslationalVelocity(
                ctx, JacobianWrtVariable.kV, frame, np.zeros(3), world, world
            )[:, vi]
            step = np.linalg.lstsq(J, error, rcond=1e-3)[0]
            x[qi] += np.clip(step, -0.2, 0.2)
        v = (x[qi] - last[qi]) / self._dt
        s[_VJ][joints] = v
        x[[self._nq + k for k in vi]] = v

    def _fill_dropouts(self, context, s, q_j, v_meas):
        """Encoders that read nothing (NaN) keep the last estimate's position, and the
        filtered velocity holds."""
        last = context.get_discrete_state(self._estimate).get_value()
        q_j, v_meas = q_j.copy(), v_meas.copy()
        lost = np.isnan(q_j)
        q_j[lost] = last[self._qi][lost]
        lost = np.isnan(v_meas)
        v_meas[lost] = s[_VJ][lost]
        return q_j, v_meas

    def estimate_pose(self, context) -> RigidTransform:
        """X_WP of the current estimate in a (estimator) context."""
        x = context.get_discrete_state(self._estimate).get_value()
        q = x[:4] / np.linalg.norm(x[:4])
        return RigidTransform(Quaternion(q), x[4:7])


def _unit_quaternion(q: np.ndarray) -> np.ndarray:
    """q (w, x, y, z) normalised, with w >= 0 (the same rotation)."""
    w, x, y, z = q.tolist()
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if w < 0.0:
        n = -n
    return np.array([w / n, x / n, y / n, z / n])


def _rotation_matrix(q: np.ndarray) -> np.ndarray:
    """The rotation matrix (3, 3) of a unit quaternion q (w, x, y, z)."""
    w, x, y, z = q.tolist()
    return np.array(
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
        ]
    )

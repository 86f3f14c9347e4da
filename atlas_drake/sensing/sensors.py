"""The simulated instruments: joint encoders, a pelvis IMU and foot force-torque sensors.

``add_sensors(builder, plant, model, config, time_step)`` adds to a diagram builder:

- Drake's ``Gyroscope`` and ``Accelerometer`` on the pelvis (sensor frame = pelvis
  frame P), fed by the plant's body poses, velocities and accelerations;
- a ``RandomSource`` of standard normal samples, one vector per sensing cycle
  ``config.period`` (every reading in a cycle sees the same sample): the noise, whose
  generator state lives in the Context (``diagram.SetRandomContext`` seeds it);
- ``Instruments``, which turns the true state, the ankle joints' reaction forces, the
  IMU's ideal measurements and the noise into what a robot reads.

Frames: W world, P pelvis (the IMU frame), S a sole frame (origin So at the centre of
the sole's contact rectangle). Quaternions are (w, x, y, z).
"""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import RandomSource
from pydrake.systems.sensors import Accelerometer, Gyroscope

from atlas_drake.robot.contact import SIDES
from atlas_drake.robot.cycle import SENSING, event_offset
from atlas_drake.robot.model import AtlasModel
from atlas_drake.robot.systems import NoWitnessLeafSystem
from atlas_drake.sensing.config import SensorsConfig

#: The noise vector's blocks: name -> size, in order.
NOISE_BLOCKS = {
    "q": 30,
    "v": 30,
    "gyro": 3,
    "accel": 3,
    "attitude": 3,
    "wrench": 12,
    "drift": 3,
}
_SLICES = {}
_start = 0
for _name, _size in NOISE_BLOCKS.items():
    _SLICES[_name] = slice(_start, _start + _size)
    _start += _size
NOISE_SIZE = _start
#: The Instruments' outputs (readings) and their sizes.
READING_SIZES = {
    "joint_positions": 30,
    "joint_velocities": 30,
    "imu_angular_velocity": 3,
    "imu_linear_acceleration": 3,
    "imu_orientation": 4,
    "foot_wrenches": 12,
    "foot_normal_forces": 2,
}
GRAVITY_W = np.array([0.0, 0.0, -9.81])  # [m/s^2]


def skew(p: np.ndarray) -> np.ndarray:
    """[p]x: the matrix with [p]x f = p x f."""
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


class AnkleForceTorque:
    """A 6-axis force-torque sensor in the ankle: between the shank's last link and the
    foot F (Atlas's ankle load cells), read as the ground's wrench on the sole.

    The sensor measures the wrench across the ankle joint (the plant's reaction force
    at the joint's child frame Jc, in Jc). With the foot in equilibrium, the ground's
    wrench is minus that, minus the foot's weight (compensated, as a robot does with its
    known foot mass and the foot's orientation); the foot's own inertia is not, so in
    swing the reading is off by m_F a_F (a few N, well under the contact threshold).
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        model: AtlasModel,
        side: str,
        nominal_plant: MultibodyPlant | None = None,
    ):
        """``plant``: the simulated plant (its joint and body indices); ``nominal_plant``:
        the robot's own model (default ``plant``), whose foot mass the sensor compensates."""
        foot = model.foot(plant, side)
        known = model.foot(nominal_plant or plant, side)  # the foot as the robot knows it
        joint = next(
            plant.get_joint(j)
            for j in plant.GetJointIndices(model.instance)
            if plant.get_joint(j).child_body().index() == foot.index()
        )
        self.joint_index = int(joint.index())
        self.foot_index = int(foot.index())
        X_FJc = joint.frame_on_child().GetFixedPoseInBodyFrame()
        X_FS = model.sole_frame(plant, side).GetFixedPoseInBodyFrame()
        R_SF = X_FS.rotation().matrix().T
        R_FJc = X_FJc.rotation().matrix()
        p_SoJc_F = X_FJc.translation() - X_FS.translation()
        p_SoFcm_F = known.default_com() - X_FS.translation()
        # The ground's wrench about So in S is -(K [tau; f]_Jc + L g_F): the ankle's
        # wrench and the foot's weight g_F (in F, at Fcm), shifted to So and turned to S.
        self._K = np.zeros((6, 6))
        self._K[:3, :3] = self._K[3:, 3:] = R_SF @ R_FJc
        self._K[:3, 3:] = R_SF @ skew(p_SoJc_F) @ R_FJc
        self._L = np.vstack([R_SF @ skew(p_SoFcm_F), R_SF])
        self._weight_W = known.default_mass() * GRAVITY_W  # [N]

    def ground_wrench_S(self, F_CJc_Jc, X_WF: RigidTransform) -> np.ndarray:
        """The ground's wrench on the foot about So, in S: [torque (3) N m; force (3) N],
        from the ankle's reaction ``F_CJc_Jc`` (SpatialForce on the foot at Jc, in Jc)
        and the foot's pose X_WF."""
        g_F = X_WF.rotation().matrix().T @ self._weight_W
        return -(self._K @ F_CJc_Jc.get_coeffs() + self._L @ g_F)


class Instruments(NoWitnessLeafSystem):
    """What the robot reads: the true signals with noise (see the module docstring).

    Input ports:
    - ``true_state`` (nq + nv): the plant state [m, rad, m/s, rad/s].
    - ``reaction_forces`` (list of SpatialForce, the plant's): the ankle sensors' wrench.
    - ``body_poses`` (list of RigidTransform, the plant's): the feet's orientation.
    - ``gyro`` (3): the Gyroscope's angular velocity of P in W, in P [rad/s].
    - ``accelerometer`` (3): the Accelerometer's specific force of P, in P [m/s^2].
    - ``noise`` (NOISE_SIZE): standard normal samples (NOISE_BLOCKS).

    Output ports (``READING_SIZES``), each the reading of the last sensing instant:
    - ``joint_positions`` (30): encoder angles, actuator order, noisy and quantised [rad].
    - ``joint_velocities`` (30): joint velocities, actuator order, noisy [rad/s].
    - ``imu_angular_velocity`` (3): w_WP in P, noisy [rad/s].
    - ``imu_linear_acceleration`` (3): specific force in P, noisy [m/s^2].
    - ``imu_orientation`` (4): the quaternion of R_WP with a slow drift and noise [-].
    - ``foot_wrenches`` (12): per foot (left, right) the ground's wrench about So in S,
      [torque; force], noisy [N m, N].
    - ``foot_normal_forces`` (2): the f_z of ``foot_wrenches`` (left, right) [N].

    Discrete state: the attitude drift (3), a rotation vector [rad] (a random walk, one
    step per sensing cycle); then the readings, one group per output port.

    The instruments are sampled once per sensing cycle ``config.period``, in its
    ``robot.cycle.SENSING`` phase (an unrestricted update, so the estimator's discrete
    update at the same instant reads the new readings), at initialization, and on a
    forced unrestricted update (``ExecuteForcedEvents``; tests); between samples the
    outputs hold (the planner reads ``foot_normal_forces``, for touch-down, at its own
    rate). The outputs are the state: no Python runs when they are read.

    ``faults`` (``sensing.config.Fault``, the scenario's ``faults:``) change what is
    sampled from their time on (``apply_faults``: a gyro bias or drift added, a stuck
    encoder repeating its last reading with velocity 0, a dropout reading NaN). With
    ``config.latency`` > 0 each sample is taken ``latency`` before the sensing instant
    that publishes it (a queue of samples in the discrete state, after the readings;
    taken by a second periodic event ``latency mod period`` before each instant, or at
    the instant itself when the latency is a whole number of periods).
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        model: AtlasModel,
        config: SensorsConfig,
        time_step: float,
        nominal_plant: MultibodyPlant | None = None,
        faults: list | tuple = (),
    ):
        super().__init__()
        self._plant, self._model = plant, model
        k = config.noise_scale
        self._sigma = {
            "q": k * config.encoder_noise,
            "v": k * config.velocity_noise,
            "gyro": k * config.gyro_noise,
            "accel": k * config.accelerometer_noise,
            "attitude": k * config.attitude_noise,
            "force": k * config.force_noise,
            "torque": k * config.torque_noise,
            "drift": k * config.attitude_drift * np.sqrt(config.period),
        }
        self._resolution = config.encoder_resolution
        self._nq = plant.num_positions()
        self._qi, self._vi = model.q_index, model.v_index
        self._v_in_x = self._nq + self._vi  # joint velocities in the plant state
        # Per foot [torque (3); force (3)] noise levels, matching the wrench blocks.
        self._wrench_sigma = np.tile(
            np.repeat([self._sigma["torque"], self._sigma["force"]], 3), len(SIDES)
        )
        self._ankles = [AnkleForceTorque(plant, model, s, nominal_plant) for s in SIDES]
        pelvis = model.pelvis(plant)
        assert pelvis.is_floating_base_body() and pelvis.floating_positions_start() == 0, (
            "q[:4]: R_WP"
        )
        nx = plant.num_positions() + plant.num_velocities()
        self._state_port = self.DeclareVectorInputPort("true_state", nx)
        self._reaction_port = self.DeclareAbstractInputPort(
            "reaction_forces", plant.get_reaction_forces_output_port().Allocate()
        )
        self._poses_port = self.DeclareAbstractInputPort(
            "body_poses", plant.get_body_poses_output_port().Allocate()
        )
        self._gyro_port = self.DeclareVectorInputPort("gyro", 3)
        self._accel_port = self.DeclareVectorInputPort("accelerometer", 3)
        self._noise_port = self.DeclareVectorInputPort("noise", NOISE_SIZE)
        self._drift = self.DeclareDiscreteState(3)
        # The readings, held from one sensing instant to the next (a sample-and-hold),
        # one discrete-state group per output port.
        self._readings = {
            name: self.DeclareDiscreteState(size) for name, size in READING_SIZES.items()
        }
        for name, index in self._readings.items():
            self.DeclareStateOutputPort(name, index)
        # Sampled in the SENSING phase (robot.cycle) as an unrestricted update, applied
        # before the estimator's discrete update of the same instant reads the outputs;
        # also at initialization, and as a forced update (tests).
        offset = event_offset(config.period, time_step, SENSING)
        self._faults = _compile_faults(faults, model.joint_names)
        self._reading_slices, start = {}, 0
        for name, size in READING_SIZES.items():
            self._reading_slices[name] = slice(start, start + size)
            start += size
        self._lag = _latency_plan(config.latency, config.period, time_step)
        if self._lag is None:  # no latency: each sensing instant reads and publishes
            self.DeclarePeriodicUnrestrictedUpdateEvent(config.period, offset, self._sample)
        else:
            # The samples not yet published (oldest first), each the readings laid end
            # to end (READING_SIZES' order); published ``latency`` after they were taken.
            queue_length, take_lead = self._lag
            self._queue = self.DeclareDiscreteState(queue_length * start)
            self.DeclarePeriodicUnrestrictedUpdateEvent(config.period, offset, self._publish)
            if take_lead > 0.0:  # taken between two sensing instants
                self.DeclarePeriodicUnrestrictedUpdateEvent(
                    config.period, offset - take_lead, self._take
                )
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        self.DeclareForcedUnrestrictedUpdateEvent(self._sample_readings)

    def _sample(self, context, state):
        """A sensing instant: the readings, then one random-walk step of the drift."""
        self._sample_readings(context, state)
        self._step_drift(context, state)
        return EventStatus.Succeeded()

    def _step_drift(self, context, state) -> None:
        noise = self._noise_port.Eval(context)[_SLICES["drift"]]
        drift = context.get_discrete_state(self._drift).get_value()
        state.get_mutable_discrete_state(self._drift).SetFromVector(
            drift + self._sigma["drift"] * noise
        )

    def _initialize(self, context, state):
        """The first sample (a stuck encoder repeats it)."""
        return self._sample_readings(context, state, first=True)

    def _sample_readings(self, context, state, first: bool = False):
        """The readings at the context's inputs (the drift unchanged); with latency the
        queue is filled with them too (the first ``latency`` reads the start)."""
        readings = self._read(context, None if first else self._last_positions(context))
        self._set_readings(state, readings)
        if self._lag is not None:
            flat = np.concatenate([readings[name] for name in READING_SIZES])
            state.get_mutable_discrete_state(self._queue).SetFromVector(np.tile(flat, self._lag[0]))
        return EventStatus.Succeeded()

    def _set_readings(self, state, readings: dict) -> None:
        for name, index in self._readings.items():
            state.get_mutable_discrete_state(index).SetFromVector(readings[name])

    def _read(self, context, last_q: np.ndarray | None) -> dict:
        """The instruments' readings at the context's inputs and time, with the faults
        active then (``last_q``: the encoders' previous reading, which a stuck one
        repeats; None at the first sample)."""
        readings = {**self._body_readings(context), **self._foot_readings(context)}
        if self._faults:
            apply_faults(readings, context.get_time(), self._faults, last_q)
        return readings

    def _last_positions(self, context) -> np.ndarray:
        """The encoders' last reading taken (published or, with latency, queued)."""
        if self._lag is None:
            return context.get_discrete_state(self._readings["joint_positions"]).get_value()
        queue = context.get_discrete_state(self._queue).get_value()
        size = queue.size // self._lag[0]
        return queue[queue.size - size :][self._reading_slices["joint_positions"]]

    def _take(self, context, state):
        """With latency: a sample into the queue (its oldest entry leaves)."""
        self._push(context, state)
        return EventStatus.Succeeded()

    def _push(self, context, state) -> None:
        readings = self._read(context, self._last_positions(context))
        flat = np.concatenate([readings[name] for name in READING_SIZES])
        queue = context.get_discrete_state(self._queue).get_value()
        state.get_mutable_discrete_state(self._queue).SetFromVector(
            np.concatenate([queue[flat.size :], flat])
        )

    def _publish(self, context, state):
        """With latency, a sensing instant: the queue's oldest sample becomes the
        readings (taken ``latency`` ago), then (latency a whole number of sensing
        cycles) this instant's sample joins the queue; one step of the drift."""
        queue = context.get_discrete_state(self._queue).get_value()
        self._set_readings(
            state,
            {name: queue[sl] for name, sl in self._reading_slices.items()},
        )
        if self._lag[1] == 0.0:
            self._push(context, state)
        self._step_drift(context, state)
        return EventStatus.Succeeded()

    def _body_readings(self, context) -> dict:
        """The encoders' and the IMU's readings."""
        sigma = self._sigma
        x = self._state_port.Eval(context)
        noise = self._noise_port.Eval(context)
        q = x[self._qi] + sigma["q"] * noise[_SLICES["q"]]
        if self._resolution > 0.0:
            q = self._resolution * np.rint(q / self._resolution)
        v = x[self._v_in_x] + sigma["v"] * noise[_SLICES["v"]]
        gyro = self._gyro_port.Eval(context) + sigma["gyro"] * noise[_SLICES["gyro"]]
        accel = self._accel_port.Eval(context) + sigma["accel"] * noise[_SLICES["accel"]]
        drift = context.get_discrete_state(self._drift).get_value()
        error = drift + sigma["attitude"] * noise[_SLICES["attitude"]]
        return {
            "joint_positions": q,
            "joint_velocities": v,
            "imu_angular_velocity": gyro,
            "imu_linear_acceleration": accel,
            "imu_orientation": _attitude_reading(x[:4].tolist(), error.tolist()),
        }

    def _foot_readings(self, context) -> dict:
        """The foot force-torque sensors' readings."""
        reactions = self._reaction_port.Eval(context)
        poses = self._poses_port.Eval(context)
        wrenches = np.empty(12)
        for i, ankle in enumerate(self._ankles):
            wrenches[6 * i : 6 * i + 6] = ankle.ground_wrench_S(
                reactions[ankle.joint_index], poses[ankle.foot_index]
            )
        wrenches += self._wrench_sigma * self._noise_port.Eval(context)[_SLICES["wrench"]]
        return {"foot_wrenches": wrenches, "foot_normal_forces": wrenches[[5, 11]]}


def _latency_plan(latency: float, period: float, time_step: float):
    """None without latency; else (the queue's length, how long before a sensing
    instant its samples are taken [s]): with ``latency`` = m periods + r (r a whole
    number of plant steps), samples are taken r before each sensing instant and
    published m + 1 instants later (r = 0: at the instant, published m later)."""
    if latency <= 0.0:
        return None
    steps, per = round(latency / time_step), round(period / time_step)
    m, r = divmod(steps, per)
    return (m + 1, r * time_step) if r else (m, 0.0)


@dataclass(frozen=True)
class _Fault:
    """A fault in the instruments' terms: kind, [start, end) [s], the joint's index in
    the actuator order or the side's index, the gyro's bias or drift [rad/s, rad/s^2]."""

    kind: str
    start: float
    end: float
    index: int = -1
    vector: tuple = ()


def _compile_faults(faults, joint_names) -> tuple:
    out = []
    for f in faults:
        index = -1
        if f.joint is not None:
            index = list(joint_names).index(f.joint)
        elif f.side is not None:
            index = SIDES.index(f.side)
        deg = f.rate_deg_s if f.kind == "gyro_bias" else f.drift_deg_s2
        vector = tuple(np.radians(deg)) if deg is not None else ()
        out.append(_Fault(f.kind, f.time, f.end, index, vector))
    return tuple(out)


def apply_faults(readings: dict, t: float, faults, last_q: np.ndarray | None) -> None:
    """The faults active at ``t`` [s] applied to a sample's ``readings`` (in place; the
    Instruments' output names): a gyro bias or drift added; a stuck encoder repeating
    ``last_q`` (its velocity 0; with ``last_q`` None, the first sample, it keeps what it
    reads); a dropout reading NaN (an encoder's position and velocity, a foot's wrench
    and normal force) while ``start <= t < end``."""
    for f in faults:
        if not f.start - 1e-9 <= t < f.end - 1e-9:
            continue
        if f.kind == "gyro_bias":
            readings["imu_angular_velocity"] = readings["imu_angular_velocity"] + f.vector
        elif f.kind == "gyro_drift":
            bias = np.asarray(f.vector) * (t - f.start)
            readings["imu_angular_velocity"] = readings["imu_angular_velocity"] + bias
        elif f.kind == "encoder_stuck":
            if last_q is not None:
                readings["joint_positions"][f.index] = last_q[f.index]
            readings["joint_velocities"][f.index] = 0.0
        elif f.kind == "encoder_dropout":
            readings["joint_positions"][f.index] = np.nan
            readings["joint_velocities"][f.index] = np.nan
        elif f.kind == "ft_dropout":
            readings["foot_wrenches"][6 * f.index : 6 * f.index + 6] = np.nan
            readings["foot_normal_forces"] = readings["foot_wrenches"][[5, 11]]


def _attitude_reading(q_WP: list, error: list) -> np.ndarray:
    """The unit quaternion (w, x, y, z) of R_WP (``q_WP``, not necessarily unit) turned by
    the rotation vector ``error`` [rad]: q(error) * q_WP, normalised (scalar arithmetic:
    a few hundred ns where numpy's small-array calls cost microseconds)."""
    w2, x2, y2, z2 = q_WP
    n = math.sqrt(w2 * w2 + x2 * x2 + y2 * y2 + z2 * z2)
    w2, x2, y2, z2 = w2 / n, x2 / n, y2 / n, z2 / n
    ex, ey, ez = error
    angle = math.sqrt(ex * ex + ey * ey + ez * ez)
    if angle < 1e-12:
        w1, x1, y1, z1 = 1.0, 0.5 * ex, 0.5 * ey, 0.5 * ez
    else:
        k = math.sin(0.5 * angle) / angle
        w1, x1, y1, z1 = math.cos(0.5 * angle), k * ex, k * ey, k * ez
    w = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
    x = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2
    y = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2
    z = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2
    n = math.sqrt(w * w + x * x + y * y + z * z)
    return np.array([w / n, x / n, y / n, z / n])


class TrueFootForces(NoWitnessLeafSystem):
    """The ground's normal force on each foot from the contact results, exactly.

    Input ``contact_results`` (ContactResults); output ``foot_normal_forces`` (2: left,
    right) [N]: the sum of the world-z contact forces (``robot.model.foot_normal_forces``).
    Used with ``sensors: {mode: perfect}``.
    """

    def __init__(self, plant: MultibodyPlant, model: AtlasModel):
        super().__init__()
        from atlas_drake.robot.model import foot_normal_forces

        self._plant, self._model, self._forces = plant, model, foot_normal_forces
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults())
        )
        self.DeclareVectorOutputPort("foot_normal_forces", 2, self._calc)

    def _calc(self, context, output):
        forces = self._forces(self._plant, self._contact_port.Eval(context), self._model)
        output.SetFromVector([forces[s] for s in SIDES])


def add_sensors(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    model: AtlasModel,
    config: SensorsConfig,
    time_step: float,
    nominal_plant: MultibodyPlant | None = None,
    faults: list | tuple = (),
) -> Instruments:
    """Adds the IMU, the noise source and the ``Instruments`` (named ``instruments``),
    connected to the plant; returns the Instruments.

    The sensing cycle is ``config.period`` (``robot.cycle``); ``nominal_plant`` (the
    robot's own model; default ``plant``) gives the feet's masses the force-torque
    sensors compensate."""
    pelvis = model.pelvis(plant)
    gyro = builder.AddNamedSystem("gyroscope", Gyroscope(pelvis, RigidTransform()))
    accel = builder.AddNamedSystem(
        "accelerometer", Accelerometer(pelvis, RigidTransform(), GRAVITY_W)
    )
    for sensor in (gyro, accel):
        builder.Connect(plant.get_body_poses_output_port(), sensor.get_body_poses_input_port())
        builder.Connect(
            plant.get_body_spatial_velocities_output_port(),
            sensor.get_body_velocities_input_port(),
        )
    builder.Connect(
        plant.get_body_spatial_accelerations_output_port(),
        accel.get_body_accelerations_input_port(),
    )
    noise = builder.AddNamedSystem(
        "sensor_noise", RandomSource(RandomDistribution.kGaussian, NOISE_SIZE, config.period)
    )
    instruments = builder.AddNamedSystem(
        "instruments", Instruments(plant, model, config, time_step, nominal_plant, faults)
    )
    builder.Connect(
        plant.get_state_output_port(model.instance), instruments.GetInputPort("true_state")
    )
    builder.Connect(
        plant.get_reaction_forces_output_port(), instruments.GetInputPort("reaction_forces")
    )
    builder.Connect(plant.get_body_poses_output_port(), instruments.GetInputPort("body_poses"))
    builder.Connect(gyro.get_measurement_output_port(), instruments.GetInputPort("gyro"))
    builder.Connect(accel.get_measurement_output_port(), instruments.GetInputPort("accelerometer"))
    builder.Connect(noise.get_output_port(), instruments.GetInputPort("noise"))
    return instruments

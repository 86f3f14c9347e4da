"""The simulated instruments: joint encoders, a pelvis IMU and foot force-torque sensors.

``add_sensors(builder, plant, model, config, time_step)`` adds to a diagram builder:

- Drake's ``Gyroscope`` and ``Accelerometer`` on the pelvis (sensor frame = pelvis
  frame P), fed by the plant's body poses, velocities and accelerations;
- a ``RandomSource`` of standard normal samples, one vector per plant step: the noise,
  whose generator state lives in the Context (``diagram.SetRandomContext`` seeds it);
- ``Instruments``, which turns the true state, the contact results, the IMU's ideal
  measurements and the noise into what a robot reads.

Frames: W world, P pelvis (the IMU frame), S a sole frame (origin So at the centre of
the sole's contact rectangle). Quaternions are (w, x, y, z).
"""

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.systems.framework import (
    BasicVector,
    DiagramBuilder,
    EventStatus,
    LeafSystem,
    ValueProducer,
)
from pydrake.systems.primitives import RandomSource
from pydrake.systems.sensors import Accelerometer, Gyroscope

from atlas_drake.robot.contact import SIDES
from atlas_drake.robot.model import AtlasModel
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
GRAVITY_W = np.array([0.0, 0.0, -9.81])  # [m/s^2]


def rotation_from_vector(theta: np.ndarray) -> RotationMatrix:
    """R = exp([theta]x): the rotation by |theta| [rad] about theta's direction."""
    angle = float(np.linalg.norm(theta))
    if angle < 1e-12:
        return RotationMatrix()
    from pydrake.common.eigen_geometry import AngleAxis

    return RotationMatrix(AngleAxis(angle, theta / angle))


def sole_wrenches_S(plant, contact_results, feet: dict, X_WS: dict) -> dict:
    """side -> the ground's wrench on that foot about So, in S: [torque (3) N m;
    force (3) N].

    Sums the point contacts between each foot (``feet``: side -> body index) and the world
    (``contact_force()`` acts on body B: the reaction on A is its negative).
    """
    world = plant.world_body().index()
    side_of = {index: side for side, index in feet.items()}
    points = {side: [] for side in feet}
    forces = {side: [] for side in feet}
    for i in range(contact_results.num_point_pair_contacts()):
        info = contact_results.point_pair_contact_info(i)
        a, b = info.bodyA_index(), info.bodyB_index()
        if a in side_of and b == world:
            side, sign = side_of[a], -1.0
        elif b in side_of and a == world:
            side, sign = side_of[b], 1.0
        else:
            continue
        points[side].append(info.contact_point())
        forces[side].append(sign * info.contact_force())
    out = {}
    for side in feet:
        R_SW = X_WS[side].rotation().matrix().T
        if not forces[side]:
            out[side] = np.zeros(6)
            continue
        f = np.array(forces[side])
        r = np.array(points[side]) - X_WS[side].translation()
        tau_W = np.array(  # sum of r x f, written out (np.cross costs more at this size)
            [
                np.dot(r[:, 1], f[:, 2]) - np.dot(r[:, 2], f[:, 1]),
                np.dot(r[:, 2], f[:, 0]) - np.dot(r[:, 0], f[:, 2]),
                np.dot(r[:, 0], f[:, 1]) - np.dot(r[:, 1], f[:, 0]),
            ]
        )
        out[side] = np.concatenate([R_SW @ tau_W, R_SW @ f.sum(axis=0)])
    return out


class Instruments(LeafSystem):
    """What the robot reads: the true signals with noise (see the module docstring).

    Input ports:
    - ``true_state`` (nq + nv): the plant state [m, rad, m/s, rad/s].
    - ``contact_results`` (ContactResults): for the foot force-torque sensors.
    - ``gyro`` (3): the Gyroscope's angular velocity of P in W, in P [rad/s].
    - ``accelerometer`` (3): the Accelerometer's specific force of P, in P [m/s^2].
    - ``noise`` (NOISE_SIZE): standard normal samples (NOISE_BLOCKS).

    Output ports:
    - ``joint_positions`` (30): encoder angles, actuator order, noisy and quantised [rad].
    - ``joint_velocities`` (30): joint velocities, actuator order, noisy [rad/s].
    - ``imu_angular_velocity`` (3): w_WP in P, noisy [rad/s].
    - ``imu_linear_acceleration`` (3): specific force in P, noisy [m/s^2].
    - ``imu_orientation`` (4): the quaternion of R_WP with a slow drift and noise [-].
    - ``foot_wrenches`` (12): per foot (left, right) the ground's wrench about So in S,
      [torque; force], noisy [N m, N].
    - ``foot_normal_forces`` (2): the f_z of ``foot_wrenches`` (left, right) [N].

    Discrete state (3): the attitude drift, a rotation vector [rad] (a random walk).
    """

    def __init__(
        self, plant: MultibodyPlant, model: AtlasModel, config: SensorsConfig, time_step: float
    ):
        super().__init__()
        self._plant, self._model = plant, model
        self._context = plant.CreateDefaultContext()  # scratch: set from the input each use
        k = config.noise_scale
        self._sigma = {
            "q": k * config.encoder_noise,
            "v": k * config.velocity_noise,
            "gyro": k * config.gyro_noise,
            "accel": k * config.accelerometer_noise,
            "attitude": k * config.attitude_noise,
            "force": k * config.force_noise,
            "torque": k * config.torque_noise,
            "drift": k * config.attitude_drift * np.sqrt(time_step),
        }
        self._resolution = config.encoder_resolution
        self._nq = plant.num_positions()
        self._qi, self._vi = model.q_index, model.v_index
        self._feet = {s: model.foot(plant, s).index() for s in SIDES}
        self._soles = {s: model.sole_frame(plant, s) for s in SIDES}
        self._pelvis = model.pelvis(plant)
        nx = plant.num_positions() + plant.num_velocities()
        self._state_port = self.DeclareVectorInputPort("true_state", nx)
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults())
        )
        self._gyro_port = self.DeclareVectorInputPort("gyro", 3)
        self._accel_port = self.DeclareVectorInputPort("accelerometer", 3)
        self._noise_port = self.DeclareVectorInputPort("noise", NOISE_SIZE)
        self._drift = self.DeclareDiscreteState(3)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update_drift)
        self._readings = self.DeclareCacheEntry(
            description="instrument readings",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make({}), calc=self._calc_readings
            ),
            prerequisites_of_calc={self.all_input_ports_ticket(), self.xd_ticket()},
        )
        ticket = {self._readings.ticket()}
        for name, size in (
            ("joint_positions", 30),
            ("joint_velocities", 30),
            ("imu_angular_velocity", 3),
            ("imu_linear_acceleration", 3),
            ("imu_orientation", 4),
            ("foot_wrenches", 12),
            ("foot_normal_forces", 2),
        ):
            self.DeclareVectorOutputPort(
                name, BasicVector(size), self._output(name), prerequisites_of_calc=ticket
            )

    def _output(self, name: str):
        def calc(context, output):
            output.SetFromVector(self._readings.Eval(context)[name])

        return calc

    def _update_drift(self, context, discrete_state):
        noise = self._noise_port.Eval(context)[_SLICES["drift"]]
        drift = context.get_discrete_state(self._drift).get_value()
        discrete_state.get_mutable_vector(self._drift).SetFromVector(
            drift + self._sigma["drift"] * noise
        )
        return EventStatus.Succeeded()

    def _calc_readings(self, context, value):
        plant, ctx, sigma = self._plant, self._context, self._sigma
        x = self._state_port.Eval(context)
        noise = self._noise_port.Eval(context)
        plant.SetPositionsAndVelocities(ctx, x)
        q = x[self._qi] + sigma["q"] * noise[_SLICES["q"]]
        if self._resolution > 0.0:
            q = self._resolution * np.round(q / self._resolution)
        v = x[self._nq + self._vi] + sigma["v"] * noise[_SLICES["v"]]
        gyro = self._gyro_port.Eval(context) + sigma["gyro"] * noise[_SLICES["gyro"]]
        accel = self._accel_port.Eval(context) + sigma["accel"] * noise[_SLICES["accel"]]
        drift = context.get_discrete_state(self._drift).get_value()
        error = drift + sigma["attitude"] * noise[_SLICES["attitude"]]
        R_WP = plant.EvalBodyPoseInWorld(ctx, self._pelvis).rotation()
        attitude = (rotation_from_vector(error) @ R_WP).ToQuaternion().wxyz()
        results = self._contact_port.Eval(context)
        X_WS = {side: self._soles[side].CalcPoseInWorld(ctx) for side in SIDES}
        true = sole_wrenches_S(plant, results, self._feet, X_WS)
        wrenches = []
        n = noise[_SLICES["wrench"]]
        for i, side in enumerate(SIDES):
            F = true[side]
            F[:3] += sigma["torque"] * n[6 * i : 6 * i + 3]
            F[3:] += sigma["force"] * n[6 * i + 3 : 6 * i + 6]
            wrenches.append(F)
        wrenches = np.concatenate(wrenches)
        value.set_value(
            {
                "joint_positions": q,
                "joint_velocities": v,
                "imu_angular_velocity": gyro,
                "imu_linear_acceleration": accel,
                "imu_orientation": attitude,
                "foot_wrenches": wrenches,
                "foot_normal_forces": wrenches[[5, 11]],
            }
        )


class TrueFootForces(LeafSystem):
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
) -> Instruments:
    """Adds the IMU, the noise source and the ``Instruments`` (named ``instruments``),
    connected to the plant; returns the Instruments."""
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
        "sensor_noise", RandomSource(RandomDistribution.kGaussian, NOISE_SIZE, time_step)
    )
    instruments = builder.AddNamedSystem(
        "instruments", Instruments(plant, model, config, time_step)
    )
    builder.Connect(
        plant.get_state_output_port(model.instance), instruments.GetInputPort("true_state")
    )
    builder.Connect(
        plant.get_contact_results_output_port(), instruments.GetInputPort("contact_results")
    )
    builder.Connect(gyro.get_measurement_output_port(), instruments.GetInputPort("gyro"))
    builder.Connect(accel.get_measurement_output_port(), instruments.GetInputPort("accelerometer"))
    builder.Connect(noise.get_output_port(), instruments.GetInputPort("noise"))
    return instruments

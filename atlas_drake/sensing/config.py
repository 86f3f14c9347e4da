"""Configuration of the simulated instruments and the state estimator, with ranges.

The default noise levels are those of an Atlas-class robot's instruments (each number's
source is on its line); ``noise_scale`` multiplies every one of them, and
``mode: perfect`` bypasses sensors and estimator (every system reads the plant's exact
state, as before the sensors existed).
"""

import math
from dataclasses import dataclass, fields
from typing import ClassVar

from atlas_drake.validation import (
    Range,
    check,
    check_choice,
    check_ranges,
    check_value,
    positive,
)

SENSOR_MODES = ("noisy", "perfect")


@dataclass
class SensorsConfig:
    """The instruments (``sensing.sensors``) and the estimator (``sensing.estimator``)."""

    mode: str = "noisy"  # "noisy": sensors and estimator; "perfect": the plant's exact state
    # The robot computer's sensing cycle: the instruments are read and the estimator
    # updated once per period (100 Hz), before the planner and the controller's solve of
    # the same cycle (robot.cycle). A multiple of plant_config.time_step. The baselines
    # (computed_torque, pd_gravity) act at every plant step on the estimate of the last
    # reading: they hold up better with 0.005 (README, `--controller`).
    period: float = 0.01  # [s]
    noise_scale: float = 1.0  # multiplies every noise level below [-]
    # Joint encoders: a 16-bit absolute encoder per joint (humanoid joint encoders are
    # 14-20 bit absolute; 16 bit is 9.6e-5 rad a count), white noise of half a count.
    encoder_resolution: float = 2.0 * math.pi / 2**16  # quantisation step [rad]
    encoder_noise: float = 5e-5  # position noise, standard deviation [rad]
    # Joint velocity as a robot's servo loop reports it (differentiated counts, filtered
    # on board): white noise [rad/s], then the estimator's low-pass filter.
    velocity_noise: float = 0.01
    # Pelvis IMU: the KVH 1750 class (Atlas's IMU): angle random walk 0.012 deg/sqrt(h),
    # i.e. 3.5e-6 rad/s/sqrt(Hz): at 1 kHz a standard deviation of 1.1e-4 rad/s a sample.
    # The IMU's figures are per 1 kHz sample, kept for the 10 ms cycle's one reading: a
    # reading averaged over the cycle would be sqrt(10) quieter (these err on the noisy side).
    gyro_noise: float = 1.1e-4  # [rad/s]
    # Accelerometer velocity random walk 0.12 mg/sqrt(Hz): 0.026 m/s^2 a sample at 1 kHz.
    accelerometer_noise: float = 0.026  # [m/s^2]
    # The IMU's attitude output (its on-board filter): white noise and a slow random walk
    # (yaw-dominated drift of an unaided filter, 0.01 deg/sqrt(s): 0.08 deg in a minute).
    attitude_noise: float = 8.7e-4  # 0.05 deg, standard deviation [rad]
    attitude_drift: float = 1.7e-4  # 0.01 deg/sqrt(s), random walk density [rad/sqrt(s)]
    # Foot force-torque sensors (ankle 6-axis load cells of the ATI Omega160 class:
    # resolution 0.5 N in f_z, 0.04 N m in torque; noise taken as one resolution step).
    # The planner's touch-down threshold (5 N) is then ten standard deviations; above
    # noise_scale 2 it rises to keep five (``robot.contact.touchdown_threshold``).
    force_noise: float = 0.5  # [N]
    torque_noise: float = 0.05  # [N m]
    # The estimator.
    contact_force: float = 40.0  # a foot is in contact above this F/T normal force [N]
    velocity_cutoff: float = 100.0  # low-pass filter of the joint velocities [rad/s]
    imu_fusion: float = 20.0  # bandwidth of the odometry correction of the IMU velocity [rad/s]
    # Sensing-to-actuation delay: each sensing instant the estimator gets the readings
    # the instruments took ``latency`` earlier (the bus and the robot computer's
    # filtering), and carries its estimate on by ``latency`` at its velocities (as a
    # robot makes up its known delay). A whole multiple of plant_config.time_step, 0 to
    # 0.02 (0: none) [s].
    latency: float = 0.0

    RANGES: ClassVar[dict] = {
        "period": Range(1e-4, 0.01, "s"),
        "noise_scale": Range(0.0, 100.0),
        "encoder_resolution": Range(0.0, 0.01, "rad"),
        "encoder_noise": Range(0.0, 0.01, "rad"),
        "velocity_noise": Range(0.0, 1.0, "rad/s"),
        "gyro_noise": Range(0.0, 0.1, "rad/s"),
        "accelerometer_noise": Range(0.0, 10.0, "m/s^2"),
        "attitude_noise": Range(0.0, 0.1, "rad"),
        "attitude_drift": Range(0.0, 0.01, "rad/sqrt(s)"),
        "force_noise": Range(0.0, 100.0, "N"),
        "torque_noise": Range(0.0, 10.0, "N m"),
        "contact_force": positive(1000.0, "N"),
        "velocity_cutoff": positive(1e4, "rad/s"),
        "imu_fusion": positive(1e3, "rad/s"),
        "latency": Range(0.0, 0.02, "s"),
    }

    def normal_force_noise(self) -> float:
        """Standard deviation of a foot F/T sensor's normal-force reading [N] (0 with
        exact sensing)."""
        return 0.0 if self.mode == "perfect" else self.noise_scale * self.force_noise

    def validate(self, section: str = "sensors") -> "SensorsConfig":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check_choice(f"{section}.mode", self.mode, SENSOR_MODES)
        check_ranges(section, self)
        return self


#: Fault kinds -> the fields each needs besides ``kind`` and ``time`` (README "Sensor
#: faults and latency"); every other field must be left out.
FAULT_FIELDS = {
    "gyro_bias": ("rate_deg_s",),
    "gyro_drift": ("drift_deg_s2",),
    "encoder_stuck": ("joint",),
    "encoder_dropout": ("joint", "duration"),
    "ft_dropout": ("side", "duration"),
}
FAULT_SIDES = ("left", "right")  # robot.contact.SIDES


@dataclass
class Fault:
    """One instrument fault from ``time`` on (``sensing.sensors.Instruments``)::

        faults:
          - {kind: gyro_bias, time: 2.0, rate_deg_s: [0.5, 0, 0]}    # constant bias
          - {kind: gyro_drift, time: 2.0, drift_deg_s2: [0, 0, 0.1]}  # bias (t - time) * drift
          - {kind: encoder_stuck, time: 2.0, joint: l_leg_kny}       # holds its last reading
          - {kind: encoder_dropout, time: 2.0, joint: l_leg_kny, duration: 0.5}
          - {kind: ft_dropout, time: 3.0, side: left, duration: 0.5}

    A dropout reads NaN (no value: the bus delivered nothing) while
    ``time <= t < time + duration``; a stuck encoder repeats the reading it took before
    ``time``, and its velocity reads 0 (the servo loop differentiates constant counts).
    Only the fields of the fault's kind (``FAULT_FIELDS``) may be given.
    """

    kind: str = ""  # one of FAULT_FIELDS
    time: float = 0.0  # start [s]
    rate_deg_s: list[float] | None = None  # gyro_bias: bias of w_WP in P [deg/s]
    drift_deg_s2: list[float] | None = None  # gyro_drift: growth of the bias [deg/s^2]
    joint: str | None = None  # encoder_*: a joint name of the model (l_leg_kny, ...)
    side: str | None = None  # ft_dropout: left or right
    duration: float | None = None  # *_dropout: how long it reads nothing [s]

    RANGES: ClassVar[dict] = {"time": Range(0.0, 3600.0, "s"), "duration": positive(3600.0, "s")}
    #: Limits of the kind-specific fields.
    VECTOR_LIMITS: ClassVar[dict] = {
        "rate_deg_s": Range(-100.0, 100.0, "deg/s"),
        "drift_deg_s2": Range(-10.0, 10.0, "deg/s^2"),
    }

    def validate(self, section: str) -> "Fault":
        """Raise ScenarioError (one line, naming the field) on an entry that cannot be
        used; return self. Joint names are checked against the model at build
        (``sim.station.check_disturbance_bodies``)."""
        check_choice(f"{section}.kind", self.kind, tuple(FAULT_FIELDS))
        check_ranges(section, self)
        needed = FAULT_FIELDS[self.kind]
        for f in fields(self):
            if f.name in ("kind", "time"):
                continue
            given = getattr(self, f.name) is not None
            check(
                given or f.name not in needed,
                f"{section}.{f.name} is needed by kind {self.kind}",
            )
            check(
                not given or f.name in needed,
                f"{section}.{f.name} is not a field of kind {self.kind} "
                f"(it takes {', '.join(('time', *needed))})",
            )
        for name, limit in self.VECTOR_LIMITS.items():
            value = getattr(self, name)
            if value is not None:
                check(len(value) == 3, f"{section}.{name} must have 3 entries, got {len(value)}")
                for k, v in enumerate(value):
                    check_value(f"{section}.{name}[{k}]", v, limit)
        if self.side is not None:
            check_choice(f"{section}.side", self.side, FAULT_SIDES)
        if self.joint is not None:
            check(bool(self.joint), f"{section}.joint must be a joint name")
        return self

    @property
    def end(self) -> float:
        """When the fault ends [s] (inf for a bias, a drift or a stuck encoder)."""
        return self.time + self.duration if self.duration is not None else math.inf

"""What the robot can notice of its own instruments' faults: plain functions over a
window of readings (numpy only; the ``sensing.monitor.FaultMonitor`` system calls them
once a sensing cycle, the tests call them on synthetic sequences).

- A stuck encoder: its position reading exactly the same over the whole window (a live
  encoder's reading changes by counts as its joint moves, its noise flickers the last
  count) while the joint was commanded to move (the commanded position's range over the
  window at least ``move``) or stands off its command by at least ``error``; or, sooner
  (``frozen_window``), its position exactly the same and its velocity (the servo loop's
  differentiated counts) exactly 0 (a live joint's reading never is: its noise, or with
  noise-free sensors its motion's last digits).
- An encoder or a force-torque sensor that reads nothing (NaN) for ``lost_cycles``
  cycles in a row.
- A dead (flat) force-torque sensor: its normal force below ``flat_force`` over the
  window while its foot should carry weight: the only stance foot of single support
  reading under ``share`` of the weight, or in double support the two feet together
  under ``share`` of it (the weight the dead foot carries is missing).

A detection is a ``SensorFault``: its code (``FAULT_CODES``), the joint's or the side's
index and the time the fault was first seen (a stuck reading's first repeat, which
for a joint held still may be a natural repeat of its last count a few cycles before;
the first NaN; a flat reading's window start) [s]; ``message`` gives the end reason.
"""

from dataclasses import dataclass

import numpy as np

#: Fault codes of the ``sensor_fault`` vector [code, index, since].
NO_FAULT, ENCODER_STUCK, ENCODER_LOST, FT_DEAD, FT_LOST = 0, 1, 2, 3, 4
FAULT_CODES = {
    ENCODER_STUCK: "encoder {name} stuck",
    ENCODER_LOST: "encoder {name} reads nothing",
    FT_DEAD: "{name} foot force-torque sensor reads no load",
    FT_LOST: "{name} foot force-torque sensor reads nothing",
}


@dataclass(frozen=True)
class DetectorConfig:
    """The detectors' thresholds (module docstring)."""

    window: int = 10  # cycles of the window (0.1 s at the 10 ms cycle) [-]
    frozen_window: int = 5  # cycles of frozen counts, velocity exactly 0, that are stuck [-]
    move: float = 0.005  # commanded range over the window that says "should move" [rad]
    # |command - reading| that says "should move" [rad]: above the tracking errors of a
    # joint held still, which a quantised encoder reads constant: the left wrist's 2 deg
    # standing, and 0.11 rad of the rear ankle's pitch in the deep crouch of
    # examples/fast_gait.yaml (where 0.1 flagged a healthy encoder).
    error: float = 0.25
    lost_cycles: int = 3  # NaN readings in a row that make a lost sensor [-]
    flat_force: float = 5.0  # |f_z| under this is no load [N]
    # Of the robot's weight the standing feet's readings sum to at least (a static gait:
    # the CoM's vertical acceleration is a few percent of g) [-].
    share: float = 0.7


@dataclass(frozen=True)
class SensorFault:
    """A detected fault: ``code`` (``FAULT_CODES``), the joint's or side's ``index``,
    ``since`` [s]."""

    code: int
    index: int
    since: float

    def vector(self) -> list:
        return [float(self.code), float(self.index), float(self.since)]


def message(code: int, index: int, since: float, joint_names, sides=("left", "right")) -> str:
    """The end reason of a fault: 'sensor fault: encoder l_leg_kny stuck since 2.01 s'."""
    code, index = int(round(code)), int(round(index))
    name = joint_names[index] if code in (ENCODER_STUCK, ENCODER_LOST) else sides[index]
    return f"sensor fault: {FAULT_CODES[code].format(name=name)} since {since:.2f} s"


def stuck_encoders(
    q_read: np.ndarray,
    q_cmd: np.ndarray,
    v_read: np.ndarray | None = None,
    config=DetectorConfig(),
    tracked: np.ndarray | None = None,
) -> np.ndarray:
    """Indices of the joints whose encoder is stuck over a window: ``q_read`` and
    ``q_cmd`` (window, joints) the readings and the commanded positions [rad], ``v_read``
    (window, joints) the velocity readings [rad/s] (None: not used), oldest first (NaN
    readings are not stuck: ``lost_sensors``). ``tracked`` (joints, bool; None: all):
    the joints whose commands the controller holds them to (the legs and the back), the
    only ones a frozen reading off or away from its command tells as stuck: the arms and
    the neck, on a weak posture task, wander from their commands (with a 20 kg payload,
    past ``error``) while their quantised counts repeat."""
    q_read, q_cmd = np.asarray(q_read, float), np.asarray(q_cmd, float)
    stuck = np.zeros(q_read.shape[1], dtype=bool)
    n = config.frozen_window
    if v_read is not None and len(q_read) >= n:
        q, v = q_read[-n:], np.asarray(v_read, float)[-n:]
        stuck |= np.all(q == q[-1], axis=0) & np.isfinite(q[-1]) & np.all(v == 0.0, axis=0)
    if len(q_read) >= config.window:
        q, cmd = q_read[-config.window :], q_cmd[-config.window :]
        frozen = np.all(q == q[-1], axis=0) & np.isfinite(q[-1])
        moving = np.ptp(cmd, axis=0) >= config.move
        off = np.abs(cmd[-1] - q[-1]) >= config.error
        watched = True if tracked is None else np.asarray(tracked, dtype=bool)
        stuck |= frozen & (moving | off) & watched
    return np.flatnonzero(stuck)


def lost_sensors(readings: np.ndarray, config=DetectorConfig()) -> np.ndarray:
    """Indices of the channels (columns of ``readings``, (window, channels), oldest
    first) that read NaN in each of the last ``lost_cycles`` cycles."""
    readings = np.asarray(readings, float)
    if len(readings) < config.lost_cycles:
        return np.array([], dtype=int)
    return np.flatnonzero(np.all(np.isnan(readings[-config.lost_cycles :]), axis=0))


def dead_force_sensors(
    forces: np.ndarray, stance: np.ndarray, weight: float, config=DetectorConfig()
) -> np.ndarray:
    """Indices of the feet (0 left, 1 right) whose F/T sensor reads no load though the
    foot carries weight, over a window: ``forces`` (window, 2) the normal-force readings
    [N], ``stance`` (window, 2) whether each foot is commanded to stand (the support
    mode), ``weight`` the robot's weight [N]."""
    forces, stance = np.asarray(forces, float), np.asarray(stance, bool)
    if len(forces) < config.window:
        return np.array([], dtype=int)
    forces, stance = forces[-config.window :], stance[-config.window :]
    if np.isnan(forces).any():
        return np.array([], dtype=int)  # lost, not flat: lost_sensors
    flat = np.abs(forces) < config.flat_force
    low = forces.sum(axis=1) < config.share * weight  # the weight is missing
    dead = flat & stance & low[:, None]
    return np.flatnonzero(np.all(dead, axis=0))


def first_fault(
    t: np.ndarray,
    q_read: np.ndarray,
    q_cmd: np.ndarray,
    forces: np.ndarray,
    stance: np.ndarray,
    weight: float,
    v_read: np.ndarray | None = None,
    config=DetectorConfig(),
    tracked: np.ndarray | None = None,
) -> SensorFault | None:
    """The first fault the window shows (lost sensors, then stuck encoders, then dead
    F/T sensors; the lowest index first), or None: ``t`` (window,) the samples' times
    [s], the other arguments as the detectors take them (``tracked``: ``stuck_encoders``)."""
    t = np.asarray(t, float)
    lost_q = lost_sensors(q_read, config)
    if lost_q.size:
        return SensorFault(ENCODER_LOST, int(lost_q[0]), float(t[-config.lost_cycles]))
    lost_f = lost_sensors(forces, config)
    if lost_f.size:
        return SensorFault(FT_LOST, int(lost_f[0]), float(t[-config.lost_cycles]))
    stuck = stuck_encoders(q_read, q_cmd, v_read, config, tracked)
    if stuck.size:
        j = int(stuck[0])
        q = np.asarray(q_read, float)[:, j]
        first = len(q) - 1  # the first sample that repeated the one before it
        while first > 1 and q[first - 2] == q[-1]:
            first -= 1
        return SensorFault(ENCODER_STUCK, j, float(t[first]))
    dead = dead_force_sensors(forces, stance, weight, config)
    if dead.size:
        return SensorFault(FT_DEAD, int(dead[0]), float(t[-config.window]))
    return None

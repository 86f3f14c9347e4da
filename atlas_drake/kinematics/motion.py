"""Smooth joint-space motions for the controller's ``desired_state``, and the swing path.

A motion maps time t [s] to (q_d, v_d, a_d) of the 30 actuated joints in actuator
order [rad, rad/s, rad/s^2]:
- ``Hold``: a fixed posture.
- ``PostureShift``: from one posture to another with the quintic (minimum-jerk)
  time law, zero velocity and acceleration at both ends.
- ``JointPath``: a C2 cubic spline through IK samples (the swing leg's motion).

``swing_path`` is the computed (never learned) swing-foot path of the thesis
(Fig. 35): lift, move forward, lower, each part with the quintic time law, so the
foot leaves and reaches the ground vertically and at rest.
"""

import numpy as np
from pydrake.trajectories import PiecewisePolynomial


def smoothstep5(s: float) -> tuple[float, float, float]:
    """Quintic s -> (h, dh/ds, d2h/ds2) with h(0) = 0, h(1) = 1, zero slopes at the ends."""
    s = min(max(s, 0.0), 1.0)
    h = s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
    dh = 30.0 * s * s * (1.0 - s) ** 2
    d2h = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
    return h, dh, d2h


class Hold:
    """A fixed posture q (30)."""

    def __init__(self, q: np.ndarray):
        self.q = np.array(q, dtype=float)
        self.end_time = -np.inf

    def eval(self, t: float):
        z = np.zeros_like(self.q)
        return self.q, z, z

    @property
    def q_end(self) -> np.ndarray:
        return self.q


class PostureShift:
    """q0 -> q1 between t0 and t0 + duration with the quintic time law."""

    def __init__(self, q0: np.ndarray, q1: np.ndarray, t0: float, duration: float):
        self.q0, self.q1 = np.array(q0, dtype=float), np.array(q1, dtype=float)
        self.t0, self.duration = float(t0), float(duration)
        self.end_time = self.t0 + self.duration

    def eval(self, t: float):
        h, dh, d2h = smoothstep5((t - self.t0) / self.duration)
        dq = self.q1 - self.q0
        return self.q0 + h * dq, dh / self.duration * dq, d2h / self.duration**2 * dq

    @property
    def q_end(self) -> np.ndarray:
        return self.q1


class JointPath:
    """A C2 cubic spline through postures Q (N, 30) at times (N), at rest at both ends."""

    def __init__(self, times: np.ndarray, Q: np.ndarray):
        z = np.zeros(Q.shape[1])
        self._pp = PiecewisePolynomial.CubicWithContinuousSecondDerivatives(
            np.asarray(times, dtype=float), np.asarray(Q, dtype=float).T, z, z
        )
        self._v = self._pp.derivative(1)
        self._a = self._pp.derivative(2)
        self.end_time = float(times[-1])
        self._q_end = np.array(Q[-1], dtype=float)

    def eval(self, t: float):
        t = min(max(t, self._pp.start_time()), self.end_time)
        return self._pp.value(t)[:, 0], self._v.value(t)[:, 0], self._a.value(t)[:, 0]

    @property
    def q_end(self) -> np.ndarray:
        return self._q_end


def swing_path(
    p_start: np.ndarray, p_end: np.ndarray, lift_height: float, s: float, overlap: float = 0.0
) -> np.ndarray:
    """Swing-sole position at path parameter s in [0, 1] [m].

    Lift (s in [0, 1/3]) straight up to ``lift_height`` above the higher end point;
    move (s in [1/3, 2/3]) horizontally to above p_end; lower (s in [2/3, 1]) onto
    p_end. Each part uses the quintic time law, so the path is C2 in s except at the
    two corners, where the velocity is zero. ``overlap`` (at most 1/6) starts the
    horizontal move that much of the path before the lift ends and ends it as much
    after the lowering begins: a smooth path whose horizontal speed is lower.
    """
    p_start, p_end = np.asarray(p_start, dtype=float), np.asarray(p_end, dtype=float)
    top = max(p_start[2], p_end[2]) + lift_height
    if overlap > 0.0:
        h = smoothstep5(min(max((s - 1.0 / 3.0 + overlap) / (1.0 / 3.0 + 2.0 * overlap), 0.0), 1.0))
        xy = p_start[:2] + h[0] * (p_end[:2] - p_start[:2])
        if s <= 1.0 / 3.0:
            z = p_start[2] + smoothstep5(3.0 * s)[0] * (top - p_start[2])
        elif s <= 2.0 / 3.0:
            z = top
        else:
            z = top + smoothstep5(3.0 * s - 2.0)[0] * (p_end[2] - top)
        return np.array([xy[0], xy[1], z])
    if s <= 1.0 / 3.0:
        h = smoothstep5(3.0 * s)[0]
        return np.array([p_start[0], p_start[1], p_start[2] + h * (top - p_start[2])])
    if s <= 2.0 / 3.0:
        h = smoothstep5(3.0 * s - 1.0)[0]
        xy = p_start[:2] + h * (p_end[:2] - p_start[:2])
        return np.array([xy[0], xy[1], top])
    h = smoothstep5(3.0 * s - 2.0)[0]
    return np.array([p_end[0], p_end[1], top + h * (p_end[2] - top)])


class Sinusoid:
    """q0 + amplitude * sin(2 pi f t): a scripted move about a posture (30 joints)."""

    def __init__(self, q0: np.ndarray, amplitude: np.ndarray, frequency: float):
        self.q0, self.amplitude = np.array(q0, dtype=float), np.array(amplitude, dtype=float)
        self.omega = 2.0 * np.pi * frequency
        self.end_time = np.inf

    def eval(self, t: float):
        s, c = np.sin(self.omega * t), np.cos(self.omega * t)
        w = self.omega
        return self.q0 + self.amplitude * s, self.amplitude * w * c, -self.amplitude * w * w * s

    @property
    def q_end(self) -> np.ndarray:
        return self.q0

"""Contact vocabulary of Atlas, free of Drake: sides, the sole rectangle, support modes.

Everything here is plain Python and numpy, so the analysis code (plots of a saved
trace) can use it without pydrake.

Frames: F a foot's body frame; S its sole frame (origin So at the centre of the sole's
contact rectangle, on the sole plane, axes parallel to F); W the world (z up, x forward).
"""

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

SIDES = ("left", "right")
SIDE_PREFIX = {"left": "l", "right": "r"}


def other_side(side: str) -> str:
    """The other foot: "left" <-> "right"."""
    return "left" if side == "right" else "right"


@dataclass(frozen=True)
class SoleGeometry:
    """The rectangle of a sole's contact points, in the foot body frame F [m].

    The contact points are the reference model's foot spheres (radius 0): x in
    [x_min, x_max], y in [y_min, y_max] (the left foot's y range is mirrored for the
    right foot), all on the plane z = z_sole.
    """

    x_min: float = -0.0876
    x_max: float = 0.1728
    y_outer: float = 0.066  # |y| of the outer edge (left: +y, right: -y)
    y_inner: float = 0.0626  # |y| of the inner edge (left: -y, right: +y)
    z_sole: float = -0.07645

    @property
    def length(self) -> float:
        return self.x_max - self.x_min

    @property
    def width(self) -> float:
        return self.y_outer + self.y_inner

    def p_FSo(self, side: str) -> np.ndarray:
        """Position of the sole centre So in the foot frame F."""
        y = 0.5 * (self.y_outer - self.y_inner) * (1.0 if side == "left" else -1.0)
        return np.array([0.5 * (self.x_min + self.x_max), y, self.z_sole])

    def corners_S(self, inset: float = 0.0) -> np.ndarray:
        """The 4 corners of the contact rectangle in the sole frame S, (4, 3), each moved
        ``inset`` [m] inward along x and y (0: the contact points' rectangle).

        Order: heel-right, toe-right, toe-left, heel-left (counter-clockwise seen
        from above).
        """
        hx, hy = 0.5 * self.length - inset, 0.5 * self.width - inset
        if inset < 0.0:
            raise ValueError(f"the inset must be >= 0 m, got {inset}")
        if hx <= 0.0 or hy <= 0.0:
            raise ValueError(f"an inset of {inset} m leaves no sole rectangle")
        return np.array([[-hx, -hy, 0.0], [hx, -hy, 0.0], [hx, hy, 0.0], [-hx, hy, 0.0]])


SOLE = SoleGeometry()

#: How far below z = 0 the nominal posture puts the soles [m].
SOLE_PRELOAD_DEPTH = 1e-4


class SupportMode(IntEnum):
    """Which soles are on the ground and constrained; the value of ``support_mode``."""

    DOUBLE = 0
    LEFT = 1  # standing on the left foot only
    RIGHT = 2  # standing on the right foot only


STANCE_SIDES = {
    SupportMode.DOUBLE: ("left", "right"),
    SupportMode.LEFT: ("left",),
    SupportMode.RIGHT: ("right",),
    -1: (),  # no stance foot (a flight phase; only for completeness)
}


def normalize_mode(mode) -> SupportMode:
    """A ``support_mode`` value as a SupportMode; any value but LEFT / RIGHT is DOUBLE."""
    mode = int(mode)
    return (
        SupportMode(mode) if mode in (SupportMode.LEFT, SupportMode.RIGHT) else SupportMode.DOUBLE
    )


def stance_sides(mode) -> tuple:
    """The stance sides of a support mode; any mode but LEFT / RIGHT counts as DOUBLE."""
    return STANCE_SIDES[normalize_mode(mode)]


def single_support(stance: str) -> SupportMode:
    """The SupportMode of standing on ``stance`` ("left" or "right") alone."""
    return SupportMode.LEFT if stance == "left" else SupportMode.RIGHT


def left_load_share(p_left, p_right, p_com) -> float:
    """The left foot's load share in double support [0, 1].

    Where the CoM's ground projection lies on the segment from the right sole centre
    (0) to the left one (1), clipped: the rule by which the controller unloads a foot
    before it lifts and the safety system blends its two CoM predictions. Arguments
    are positions in W (x, y used) [m].
    """
    xl, yl, xr, yr = float(p_left[0]), float(p_left[1]), float(p_right[0]), float(p_right[1])
    dx, dy = xl - xr, yl - yr
    t = ((float(p_com[0]) - xr) * dx + (float(p_com[1]) - yr) * dy) / (dx * dx + dy * dy)
    return min(max(t, 0.0), 1.0)


#: A touch-down threshold is at least this many standard deviations of the normal-force
#: reading's noise (``touchdown_threshold``): zero-mean Gaussian noise alone crosses it
#: once in 3.5 million samples (read at 100 Hz for the ~1 s each landing is searched
#: for: about one false touch-down in 3 500 ten-step walks). The swinging foot's own
#: acceleration, which the sensors do not compensate (``sensing.sensors.AnkleForceTorque``),
#: adds a few newtons this does not cover: at 3x noise the readings of the last 0.2 s of a
#: swing in the air spanned -4.6 to 3.9 N.
TOUCHDOWN_NOISE_SIGMAS = 5.0


def touchdown_threshold(configured: float, force_noise: float) -> float:
    """The swing foot's normal force [N] that confirms touch-down: the configured
    threshold, raised to ``TOUCHDOWN_NOISE_SIGMAS`` standard deviations of the reading's
    noise ``force_noise`` [N] where that is more. The planner reads one sample a tick,
    so a threshold of 3.3 sigma (5 N at 3x the default noise) was crossed by noise
    alone, with the foot still 3 cm up. Not more than five: a landing foot on its probe
    presses with only 5-14 N in the first second, so ten sigma (15 N) missed real
    touch-downs. For the same reason, from about 4x the default noise (10 N) touch-downs
    may be missed again (the walk then stops: "touch-down was not confirmed")."""
    return max(float(configured), TOUCHDOWN_NOISE_SIGMAS * float(force_noise))


def touched_down(normal_force: float, threshold: float, lowering: bool) -> bool:
    """Touch-down is confirmed by contact force: the swing foot is being lowered and
    its ground normal force [N] has reached ``threshold`` [N]."""
    return lowering and normal_force >= threshold

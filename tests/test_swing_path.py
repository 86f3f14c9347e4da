"""The swing sole's path (kinematics.motion.swing_path, kinematics.posture.SwingSolePath)."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from atlas_drake.kinematics.motion import swing_path
from atlas_drake.kinematics.posture import SwingPlan, SwingSolePath

START, END, LIFT = np.array([0.0, -0.1, 0.0]), np.array([0.3, -0.1, -0.001]), 0.06


def _path(overlap, n=601):
    return np.array([swing_path(START, END, LIFT, s, overlap) for s in np.linspace(0, 1, n)])


def test_the_box_path_lifts_moves_and_lowers_one_after_the_other():
    p = _path(0.0)
    s = np.linspace(0, 1, len(p))
    lifting = s <= 1 / 3
    assert np.all(p[lifting, 0] == START[0])  # no forward move while lifting
    assert np.all(p[s >= 2 / 3, 0] == END[0])  # none while lowering
    assert p[:, 2].max() == pytest.approx(LIFT)
    assert np.allclose(p[0], START) and np.allclose(p[-1], END)


def test_an_overlapped_path_moves_forward_while_lifted_and_slower():
    box, smooth = _path(0.0), _path(1 / 6)
    assert np.allclose(smooth[0], START) and np.allclose(smooth[-1], END)
    s = np.linspace(0, 1, len(smooth))
    # The forward move starts at s = 1/6, half way up, and ends at 5/6, half way down.
    assert np.all(smooth[s <= 1 / 6, 0] == START[0])
    assert smooth[np.searchsorted(s, 1 / 6 + 0.02), 2] > 0.5 * LIFT
    assert np.all(smooth[s >= 5 / 6, 0] == END[0])
    # Its top forward speed is lower: the move spans twice the box's third.
    ds = s[1] - s[0]
    assert np.max(np.diff(smooth[:, 0])) / ds < 0.6 * np.max(np.diff(box[:, 0])) / ds
    assert np.all(smooth[:, 2] >= END[2] - 1e-12)  # never below the landing point


def _pitch(X: RigidTransform) -> float:
    return RollPitchYaw(X.rotation()).pitch_angle()


def test_a_forward_swing_pitches_toe_down_while_lifting_and_lands_level():
    plan = SwingPlan(duration=1.0, toe_off_pitch=0.3)
    path = SwingSolePath(RigidTransform(START), END, plan, t0=0.0)
    assert _pitch(path.pose(0.0)) == pytest.approx(0.0)
    assert _pitch(path.pose(1 / 3)) == pytest.approx(0.3)  # the lift's end: toe down
    assert _pitch(path.pose(2 / 3)) == pytest.approx(0.0, abs=1e-12)  # level by the move's end
    assert _pitch(path.pose(1.0)) == pytest.approx(0.0, abs=1e-12)
    # Toe down is a positive pitch about the sole's y: its x axis points below level.
    assert path.pose(1 / 3).rotation().matrix()[2, 0] < 0


def test_a_sideways_swing_keeps_its_sole_level():
    plan = SwingPlan(duration=1.0, toe_off_pitch=0.3)
    path = SwingSolePath(RigidTransform(START), START + [0.0, -0.06, 0.0], plan, t0=0.0)
    assert all(_pitch(path.pose(t)) == 0.0 for t in np.linspace(0, 1, 7))

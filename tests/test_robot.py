"""robot.py: joint groups, limits, the nominal posture and the soles."""

import numpy as np
import pytest

from atlas_drake.robot import model as robot
from atlas_drake.robot.contact import touchdown_threshold, touched_down


def test_groups_cover_all_joints_once(atlas):
    m = atlas.model
    all_idx = np.sort(np.concatenate(list(m.groups.values())))
    assert np.array_equal(all_idx, np.arange(30))
    assert len(m.groups["left_leg"]) == 6 and len(m.groups["back"]) == 3
    assert [m.joint_names[i] for i in m.leg("right")] == [
        f"r_leg_{s}" for s in robot.LEG_JOINT_SUFFIXES
    ]


def test_mass_and_limits(atlas):
    plant = atlas.plant
    ctx = plant.CreateDefaultContext()
    assert abs(plant.CalcTotalMass(ctx) - 175.117964) < 1e-6
    m = atlas.model
    assert np.all(m.effort_limits > 0)
    assert np.all(m.position_lower < m.position_upper)


def test_nominal_posture_soles_on_ground_and_com_inside(atlas):
    plant, m = atlas.plant, atlas.model
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, atlas.q_nominal)
    corners = []
    for side in robot.SIDES:
        foot = m.foot(plant, side)
        X_WF = plant.EvalBodyPoseInWorld(ctx, foot)
        for p_F in robot.sole_contact_points_F(side):
            p_W = X_WF @ p_F
            assert abs(p_W[2]) < 1e-3  # every contact point on the ground (< 1 mm)
            corners.append(p_W[:2])
        assert abs(X_WF.rotation().matrix()[2, 2] - 1.0) < 1e-9  # flat
    com = robot.com_position(plant, ctx, m)
    corners = np.array(corners)
    assert corners[:, 0].min() < com[0] < corners[:, 0].max()
    left = m.sole_frame(plant, "left").CalcPoseInWorld(ctx).translation()
    right = m.sole_frame(plant, "right").CalcPoseInWorld(ctx).translation()
    assert right[1] < com[1] < left[1]
    assert abs(com[0] - 0.5 * (left[0] + right[0])) < 1e-6  # over the feet's centre
    assert abs(com[1] - 0.5 * (left[1] + right[1])) < 5e-3
    q = atlas.q_nominal[m.q_index]
    assert q[m.index("l_leg_kny")] == atlas.scenario.stand.knee_bend


def test_sole_geometry_matches_model_contact_points(atlas):
    inspector = atlas.scene_graph.model_inspector()
    plant, m = atlas.plant, atlas.model
    for side in robot.SIDES:
        foot = m.foot(plant, side)
        found = []
        for gid in plant.GetCollisionGeometriesForBody(foot):
            name = inspector.GetName(gid).split("::")[-1]
            if name.startswith(f"{robot.SIDE_PREFIX[side]}_foot_sole_"):
                found.append(inspector.GetPoseInFrame(gid).translation())
        expected = robot.sole_contact_points_F(side)
        assert len(found) == len(expected) == 8
        for p in expected:
            assert min(np.linalg.norm(np.array(found) - p, axis=1)) < 1e-9


def test_bad_model_url_is_clear():
    import pytest
    from pydrake.multibody.plant import MultibodyPlant

    with pytest.raises(ValueError, match="cannot load Atlas"):
        robot.add_atlas(MultibodyPlant(1e-3), "package://atlas_drake_models/urdf/nope.urdf")


def test_level_pose_keeps_origin_and_heading_and_turns_z_vertical():
    from pydrake.math import RigidTransform, RollPitchYaw

    X = RigidTransform(RollPitchYaw(0.3, -0.2, 0.7), [0.1, -0.2, 0.05])
    L = robot.level_pose(X)
    np.testing.assert_array_equal(L.translation(), X.translation())
    np.testing.assert_allclose(L.rotation().matrix()[:, 2], [0.0, 0.0, 1.0], atol=1e-12)
    x_X, x_L = X.rotation().matrix()[:, 0], L.rotation().matrix()[:, 0]
    assert np.arctan2(x_L[1], x_L[0]) == pytest.approx(np.arctan2(x_X[1], x_X[0]))  # heading
    # A sole standing on its toe (x vertical): the heading is its y axis'.
    X_up = RigidTransform(RollPitchYaw(0.0, -np.pi / 2, 0.4), [0.0, 0.0, 0.1])
    y_L = robot.level_pose(X_up).rotation().matrix()[:, 1]
    np.testing.assert_allclose(y_L, X_up.rotation().matrix()[:, 1], atol=1e-9)
    # A level pose is its own level pose.
    np.testing.assert_allclose(robot.level_pose(L).GetAsMatrix4(), L.GetAsMatrix4(), atol=1e-12)


def test_touchdown_threshold_is_five_sigma_of_the_force_noise_or_the_configured_one():
    assert touchdown_threshold(5.0, 0.0) == 5.0
    assert touchdown_threshold(5.0, 0.5) == 5.0  # the default noise: 10 sigma already
    assert touchdown_threshold(5.0, 1.5) == pytest.approx(7.5)
    assert touched_down(7.5, touchdown_threshold(5.0, 1.5), lowering=True)
    assert not touched_down(7.4, touchdown_threshold(5.0, 1.5), lowering=True)
    assert not touched_down(100.0, 5.0, lowering=False)


def test_a_no_witness_system_updates_and_has_no_witness_functions():
    """robot.systems.NoWitnessLeafSystem: pydrake finds a C++ method under the name it
    looks up after each unrestricted update (so it asks Python nothing), and a system of it
    updates like any LeafSystem."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import EventStatus, LeafSystem

    from atlas_drake.robot.systems import NoWitnessLeafSystem

    class Counter(NoWitnessLeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareDiscreteState(1)
            self.DeclarePeriodicUnrestrictedUpdateEvent(0.01, 0.0, self._count)

        def _count(self, context, state):
            x = context.get_discrete_state(0).get_value()
            state.get_mutable_discrete_state(0).SetFromVector(x + 1.0)
            return EventStatus.Succeeded()

    assert Counter.DoGetWitnessFunctions is LeafSystem.GetWitnessFunctions
    dut = Counter()
    simulator = Simulator(dut)
    simulator.AdvanceTo(0.095)  # updates at 0, 0.01, ..., 0.09
    assert simulator.get_context().get_discrete_state(0).get_value()[0] == 10.0
    assert dut.GetWitnessFunctions(simulator.get_context()) == []

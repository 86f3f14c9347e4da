"""Tests of atlas_drake.safety: support-polygon geometry, the veto system, fall detection."""

import numpy as np
import pytest
from conftest import add_atlas_plant, rolled_about_sole
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import ContactResults
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from atlas_drake.robot import model as robot
from atlas_drake.robot.contact import SupportMode
from atlas_drake.safety.config import SafetyConfig
from atlas_drake.safety.falls import non_sole_geometry_ids
from atlas_drake.safety.polygon import (
    contains,
    distance_along,
    convex_hull,
    goal_point,
    in_goal_region,
    in_penalty,
    nearest_band_point,
    nearest_edge_point,
    penalty_direction,
    polygon_area,
    signed_distance,
    sole_polygon,
    support_polygon,
)
from atlas_drake.safety.status import SAFETY_STATUS_NAMES, FallReason
from atlas_drake.safety.system import SupportPolygonSafety, fall_monitor
from atlas_drake.sim.scenario import Scenario

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
S = {name: i for i, name in enumerate(SAFETY_STATUS_NAMES)}


# ---------------------------------------------------------------------------- geometry
@pytest.mark.parametrize(
    "p, expected",
    [
        ((0.5, 0.5), 0.5),
        ((0.9, 0.5), 0.1),
        ((0.5, 0.02), 0.02),
        ((1.0, 0.5), 0.0),  # on the edge
        ((0.0, 0.0), 0.0),  # on a vertex
        ((1.5, 0.5), -0.5),
        ((0.5, -0.25), -0.25),
        ((2.0, 2.0), -np.sqrt(2.0)),  # nearest to a vertex
    ],
)
def test_signed_distance_unit_square(p, expected):
    assert signed_distance(SQUARE, p) == pytest.approx(expected, abs=1e-12)


def test_nearest_edge_point_and_contains():
    np.testing.assert_allclose(nearest_edge_point(SQUARE, (0.5, 0.2)), [0.5, 0.0])
    np.testing.assert_allclose(nearest_edge_point(SQUARE, (1.7, 0.4)), [1.0, 0.4])
    np.testing.assert_allclose(nearest_edge_point(SQUARE, (-1.0, 3.0)), [0.0, 1.0])
    assert contains(SQUARE, (0.3, 0.3)) and contains(SQUARE, (1.0, 1.0))
    assert not contains(SQUARE, (1.01, 0.3))
    # Accepts xyz points (the CoM) and uses only x, y.
    assert signed_distance(SQUARE, np.array([0.5, 0.75, 0.9])) == pytest.approx(0.25)


def test_hull_of_two_aligned_rectangles_drops_collinear_points():
    a = SQUARE
    b = SQUARE + [2.0, 0.0]
    hull = support_polygon([a, b])
    np.testing.assert_allclose(hull, [[0, 0], [3, 0], [3, 1], [0, 1]])
    assert polygon_area(hull) == pytest.approx(3.0)


def test_hull_of_two_staggered_rectangles():
    a = SQUARE
    b = SQUARE + [0.5, 2.0]
    hull = support_polygon([a, b])
    expected = [[0, 0], [1, 0], [1.5, 2], [1.5, 3], [0.5, 3], [0, 1]]
    np.testing.assert_allclose(hull, expected)
    # 1.5 x 3 box minus two corner triangles of 0.5 each; positive = counter-clockwise.
    assert polygon_area(hull) == pytest.approx(3.5)
    # Input order does not matter.
    np.testing.assert_allclose(support_polygon([b[::-1], a[[2, 0, 3, 1]]]), expected)


def test_one_sole_is_its_own_support_polygon():
    """Single support: the sole's polygon as it is, the same vertices and margins as
    their convex hull (for a turned, tilted sole too)."""
    from pydrake.math import RigidTransform, RollPitchYaw

    for rpy in ((0.0, 0.0, 0.0), (0.05, -0.08, 2.5)):
        sole = sole_polygon(RigidTransform(RollPitchYaw(*rpy), [0.3, -0.1, 0.0]))
        single, hull = support_polygon([sole]), convex_hull(sole)
        assert polygon_area(single) > 0.0
        assert {tuple(p) for p in single.tolist()} == {tuple(p) for p in hull.tolist()}
        for point in ((0.31, -0.12), (0.5, 0.0), (0.2, -0.2)):
            assert signed_distance(single, point) == pytest.approx(signed_distance(hull, point))


def test_hull_degenerate():
    assert convex_hull(np.array([[1.0, 2.0], [1.0, 2.0]])).shape == (1, 2)
    assert len(convex_hull(np.array([[0, 0], [1, 1], [2, 2.0]]))) == 2  # collinear


def test_penalty_band_membership():
    band = 0.1
    assert not in_penalty(SQUARE, (0.5, 0.5), band)
    assert not in_penalty(SQUARE, (0.5, 0.1), band)  # exactly on the inner boundary
    assert in_penalty(SQUARE, (0.95, 0.5), band)
    assert in_penalty(SQUARE, (0.5, 0.0), band)
    assert in_penalty(SQUARE, (1.2, 0.5), band)  # beyond the edge counts as penalty


def test_nearest_band_point_and_direction():
    band = 0.1
    np.testing.assert_allclose(nearest_band_point(SQUARE, (0.5, 0.3), band), [0.5, 0.1])
    np.testing.assert_allclose(penalty_direction(SQUARE, (0.5, 0.3), band), [0.0, -0.2])
    np.testing.assert_allclose(penalty_direction(SQUARE, (0.75, 0.5), band), [0.15, 0.0])
    # In the band or outside: the point itself, a zero direction.
    np.testing.assert_allclose(nearest_band_point(SQUARE, (0.5, 0.05), band), [0.5, 0.05])
    np.testing.assert_allclose(penalty_direction(SQUARE, (0.5, 0.05), band), [0.0, 0.0])
    np.testing.assert_allclose(penalty_direction(SQUARE, (3.0, 0.5), band), [0.0, 0.0])
    # The band point lies on the inner boundary.
    p = nearest_band_point(SQUARE, (0.3, 0.6), band)
    assert signed_distance(SQUARE, p) == pytest.approx(band)


def test_goal_region():
    centres = {"left": np.array([0.1, 0.2, 0.0]), "right": np.array([0.1, -0.2, 0.0])}
    np.testing.assert_allclose(goal_point(centres, "both"), [0.1, 0.0])
    np.testing.assert_allclose(goal_point(centres, "right"), [0.1, -0.2])
    goal = goal_point(centres, "left")
    assert in_goal_region(goal, (0.1, 0.2), 0.01)
    assert in_goal_region(goal, (0.1 + 0.0059, 0.2 + 0.0079), 0.01)  # 0.00986 away
    assert not in_goal_region(goal, (0.1, 0.2 + 0.0101), 0.01)


def test_sole_polygon_at_a_yawed_pose():
    yaw = 0.7
    X_WS = RigidTransform(RotationMatrix.MakeZRotation(yaw), [1.0, 2.0, 0.3])
    polygon = sole_polygon(X_WS)
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -s], [s, c]])
    expected = robot.SOLE.corners_S()[:, :2] @ R.T + [1.0, 2.0]
    np.testing.assert_allclose(polygon, expected, atol=1e-12)
    assert polygon_area(polygon) == pytest.approx(robot.SOLE.length * robot.SOLE.width)
    assert signed_distance(polygon, (1.0, 2.0)) == pytest.approx(0.5 * robot.SOLE.width)
    # Upside down (seen from above the corners turn clockwise): still listed CCW.
    flipped = sole_polygon(RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0, 0, 0]))
    assert polygon_area(flipped) == pytest.approx(robot.SOLE.length * robot.SOLE.width)


def test_config_validation():
    with pytest.raises(ValueError):
        SafetyConfig(update_period=0.0).validate()
    assert SafetyConfig().validate().penalty_band_width == 0.03


# ------------------------------------------------------------------------ the system
@pytest.fixture(scope="module")
def atlas():
    """(plant, scene_graph, model, q_nominal) of one plant for this module's tests."""
    return add_atlas_plant(DiagramBuilder(), Scenario())


def _state(plant, q):
    return np.concatenate([q, np.zeros(plant.num_velocities())])


def _targets(qj):
    return np.concatenate([qj, np.zeros_like(qj)])


def _leaned(model, qj, angle):
    """Both legs rolled at the hip and counter-rolled at the ankle: the pelvis (and CoM)
    slide sideways (to the right for angle > 0) with the soles flat."""
    q = qj.copy()
    for p in "lr":
        q[model.index(f"{p}_leg_hpx")] += angle
        q[model.index(f"{p}_leg_akx")] -= angle
    return q


class Harness:
    """dut + context with fixed inputs; ``step`` runs one forced discrete update."""

    def __init__(self, plant, model, q, mode=SupportMode.DOUBLE, config=None):
        self.plant, self.model = plant, model
        self.dut = SupportPolygonSafety(plant, model, config or SafetyConfig())
        self.context = self.dut.CreateDefaultContext()
        self.dut.GetInputPort("estimated_state").FixValue(self.context, _state(plant, q))
        self.dut.GetInputPort("support_mode").FixValue(self.context, [float(mode)])
        self.dut.GetInputPort("contact_results").FixValue(
            self.context, AbstractValue.Make(ContactResults())
        )
        self.state = self.dut.AllocateDiscreteVariables()

    def step(self, proposal):
        self.dut.GetInputPort("proposed_joint_targets").FixValue(self.context, proposal)
        self.dut.CalcForcedDiscreteVariableUpdate(self.context, self.state)
        self.context.SetDiscreteState(self.state)
        status = self.dut.GetOutputPort("safety_status").Eval(self.context)
        approved = self.dut.GetOutputPort("approved_joint_targets").Eval(self.context)
        return status, approved


def _hand_margin(plant, model, q, sides):
    """Distance of the CoM projection to the edge of the soles' bounding box, assuming
    the soles are axis-aligned side by side (true at the nominal posture)."""
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    corners = np.vstack(
        [
            model.sole_frame(plant, s).CalcPoseInWorld(ctx).multiply(robot.SOLE.corners_S().T).T
            for s in sides
        ]
    )
    com = robot.com_position(plant, ctx, model)
    lo, hi = corners[:, :2].min(axis=0), corners[:, :2].max(axis=0)
    return float(min(com[0] - lo[0], hi[0] - com[0], com[1] - lo[1], hi[1] - com[1])), com


def test_ports_and_no_feedthrough(atlas):
    plant, _, model, _ = atlas
    dut = SupportPolygonSafety(plant, model, SafetyConfig())
    assert dut.GetInputPort("estimated_state").size() == 73
    assert dut.GetInputPort("proposed_joint_targets").size() == 60
    assert dut.GetOutputPort("approved_joint_targets").size() == 60
    assert dut.GetOutputPort("safety_status").size() == len(SAFETY_STATUS_NAMES)
    assert not dut.HasAnyDirectFeedthrough()


def test_nominal_proposal_is_approved_with_the_hand_margin(atlas):
    plant, _, model, q0 = atlas
    h = Harness(plant, model, q0)
    proposal = _targets(q0[model.q_index])
    status, approved = h.step(proposal)
    margin, com = _hand_margin(plant, model, q0, robot.SIDES)
    assert status[S["vetoed"]] == 0.0
    np.testing.assert_array_equal(approved, proposal)
    assert status[S["margin"]] == pytest.approx(margin, abs=1e-9)
    assert status[S["margin"]] == pytest.approx(0.5 * robot.SOLE.length, abs=1e-6)
    assert status[S["predicted_margin"]] == pytest.approx(margin, abs=1e-9)
    np.testing.assert_allclose(status[[S["com_x"], S["com_y"]]], com[:2], atol=1e-12)
    np.testing.assert_allclose(
        status[[S["predicted_com_x"], S["predicted_com_y"]]], com[:2], atol=1e-9
    )
    assert status[S["in_penalty"]] == 0.0 and status[S["fallen"]] == 0.0
    assert status[S["polygon_vertices"]] == 4
    assert status[S["pelvis_z"]] > 0.8
    band = h.dut.config.penalty_band_width
    np.testing.assert_allclose(
        status[[S["penalty_dx"], S["penalty_dy"]]],
        penalty_direction(h.dut.support_polygon_now(h.context), com, band),
    )
    assert np.linalg.norm(status[[S["penalty_dx"], S["penalty_dy"]]]) == pytest.approx(
        margin - band, abs=1e-9
    )


@pytest.mark.parametrize("yaw", [0.0, 0.6])
def test_prediction_anchors_at_the_level_sole_when_the_stance_foot_rolls(atlas, yaw):
    """Turned by yaw and tipped 10 deg about the left sole's x axis in single support:
    the nominal proposal's CoM is predicted where it is with that sole flat and its
    heading kept (as the controller's reference), not with the tipped sole."""
    plant, _, model, q0 = atlas
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, rolled_about_sole(plant, model, q0, "left", 0.0, yaw))
    flat = robot.com_position(plant, ctx, model)
    q = rolled_about_sole(plant, model, q0, "left", np.radians(-10.0), yaw)
    h = Harness(plant, model, q, SupportMode.LEFT)
    status, _ = h.step(_targets(q0[model.q_index]))
    np.testing.assert_allclose(
        status[[S["predicted_com_x"], S["predicted_com_y"]]], flat[:2], atol=1e-9
    )
    assert np.hypot(status[S["com_x"]] - flat[0], status[S["com_y"]] - flat[1]) > 0.1  # tipped


def test_leaning_proposal_is_vetoed_and_the_last_approval_held(atlas):
    plant, _, model, q0 = atlas
    h = Harness(plant, model, q0)
    qj = q0[model.q_index]
    h.step(_targets(qj))
    # A small lean is fine ...
    small = _targets(_leaned(model, qj, 0.02))
    small[30:] = 0.01  # a velocity target, to see that a veto zeroes it
    status, approved = h.step(small)
    assert status[S["vetoed"]] == 0.0
    np.testing.assert_array_equal(approved, small)
    # ... a large one would put the CoM outside the polygon.
    status, approved = h.step(_targets(_leaned(model, qj, 0.3)))
    assert status[S["vetoed"]] == 1.0
    assert status[S["predicted_margin"]] < 0.0
    assert status[S["predicted_com_y"]] < -0.15  # leaned to the right
    assert status[S["margin"]] == pytest.approx(0.5 * robot.SOLE.length, abs=1e-6)
    np.testing.assert_array_equal(approved[:30], small[:30])  # held posture
    np.testing.assert_array_equal(approved[30:], 0.0)  # at rest
    assert status[S["veto_count"]] == 1
    # Vetoed again: still holding the same posture.
    status, approved = h.step(_targets(_leaned(model, qj, -0.3)))
    assert status[S["vetoed"]] == 1.0 and status[S["veto_count"]] == 2
    np.testing.assert_array_equal(approved[:30], small[:30])


@pytest.mark.parametrize("inside", [0.01, 0.025])
def test_proposal_ending_in_the_band_is_vetoed(atlas, inside):
    """A lean predicting a CoM ``inside`` [m] inside the edge is vetoed: both are within
    the 3 cm default band (a 2 cm band approved 2.5 cm; with a 20 kg payload the CoM then
    overshot by 1.8 cm and the robot tipped over that edge)."""
    plant, _, model, q0 = atlas
    qj = q0[model.q_index]
    h = Harness(plant, model, q0)
    h.step(_targets(qj))
    angles = np.linspace(0.0, 0.3, 61)
    margins = []
    for a in angles:
        status, _ = h.step(_targets(_leaned(model, qj, a)))
        margins.append(status[S["predicted_margin"]])
    margins = np.array(margins)
    a = float(np.interp(-inside, -margins, angles))
    status, _ = h.step(_targets(_leaned(model, qj, a)))
    assert status[S["predicted_margin"]] == pytest.approx(inside, abs=1e-3)
    assert status[S["vetoed"]] == 1.0


def test_single_support_at_nominal_is_in_penalty_and_inward_moves_pass(atlas):
    plant, _, model, q0 = atlas
    qj = q0[model.q_index]
    h = Harness(plant, model, q0, mode=SupportMode.RIGHT)
    status, _ = h.step(_targets(qj))
    margin = status[S["margin"]]
    assert margin < 0.0  # the CoM is between the feet, outside the right sole
    assert status[S["in_penalty"]] == 1.0
    assert status[S["support_mode"]] == SupportMode.RIGHT
    np.testing.assert_array_equal(status[[S["penalty_dx"], S["penalty_dy"]]], 0.0)
    # Holding the posture does not move the CoM inward: vetoed.
    assert status[S["vetoed"]] == 1.0
    # Deadlock rule: a lean toward the right sole still ends in the band but moves inward.
    status, approved = h.step(_targets(_leaned(model, qj, 0.01)))
    assert margin < status[S["predicted_margin"]] < h.dut.config.penalty_band_width
    assert status[S["vetoed"]] == 0.0
    # A lean away from it is vetoed.
    status, _ = h.step(_targets(_leaned(model, qj, -0.01)))
    assert status[S["predicted_margin"]] < margin
    assert status[S["vetoed"]] == 1.0
    np.testing.assert_allclose(
        h.dut.support_polygon_now(h.context),
        sole_polygon(model.sole_frame(plant, "right").CalcPoseInWorld(_plant_context(plant, q0))),
    )


def _plant_context(plant, q):
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    return ctx


def test_fallen_when_the_pelvis_is_low(atlas):
    plant, _, model, q0 = atlas
    ctx = _plant_context(plant, q0)
    pelvis = model.pelvis(plant)
    X_WP = plant.GetFreeBodyPose(ctx, pelvis)
    plant.SetFreeBodyPose(ctx, pelvis, RigidTransform(X_WP.rotation(), [0.0, 0.0, 0.3]))
    q_low = plant.GetPositions(ctx)
    h = Harness(plant, model, q_low)
    status, _ = h.step(_targets(q0[model.q_index]))
    assert status[S["pelvis_z"]] == pytest.approx(0.3)
    assert status[S["fallen"]] == 1.0
    assert status[S["fall_reason"]] == FallReason.PELVIS_LOW
    # Latched: standing up again does not clear it.
    h.dut.GetInputPort("estimated_state").FixValue(h.context, _state(plant, q0))
    status, _ = h.step(_targets(q0[model.q_index]))
    assert status[S["fallen"]] == 1.0


def test_fallen_when_the_com_is_far_outside(atlas):
    plant, _, model, q0 = atlas
    q = q0.copy()
    q[model.q_index[model.index("r_leg_hpx")]] -= 0.3  # right leg spread outward
    h = Harness(plant, model, q, mode=SupportMode.RIGHT)
    status, _ = h.step(_targets(q[model.q_index]))
    assert status[S["margin"]] < -h.dut.config.fall_com_outside_distance
    assert status[S["fall_reason"]] == FallReason.COM_OUTSIDE
    assert status[S["fallen"]] == 1.0


def test_initialization_holds_the_measured_posture_when_the_first_proposal_is_unsafe(atlas):
    plant, _, model, q0 = atlas
    qj = q0[model.q_index]
    for proposal, expected in (
        (_targets(qj + 0.001), _targets(qj + 0.001)),  # safe: approved
        (_targets(_leaned(model, qj, 0.3)), _targets(qj)),  # unsafe: the measured posture
    ):
        dut = SupportPolygonSafety(plant, model, SafetyConfig())
        simulator = Simulator(dut)
        context = simulator.get_mutable_context()
        dut.GetInputPort("estimated_state").FixValue(context, _state(plant, q0))
        dut.GetInputPort("support_mode").FixValue(context, [0.0])
        dut.GetInputPort("proposed_joint_targets").FixValue(context, proposal)
        simulator.Initialize()
        approved = dut.GetOutputPort("approved_joint_targets").Eval(context)
        np.testing.assert_allclose(approved, expected, atol=1e-12)
        simulator.AdvanceTo(0.05)  # periodic updates, contact_results unconnected
        np.testing.assert_allclose(
            dut.GetOutputPort("approved_joint_targets").Eval(context), expected, atol=1e-12
        )


def test_fall_monitor_reads_the_status(atlas):
    plant, _, model, q0 = atlas
    dut = SupportPolygonSafety(plant, model, SafetyConfig())
    monitor = fall_monitor(dut, dut)
    context = dut.CreateDefaultContext()
    assert monitor(context).severity() == EventStatus.Severity.kDidNothing
    status = np.zeros(len(SAFETY_STATUS_NAMES))
    status[S["fallen"]] = 1.0
    status[S["fall_reason"]] = FallReason.PELVIS_LOW
    context.SetDiscreteState(dut.status_index, status)
    result = monitor(context)
    assert result.severity() == EventStatus.Severity.kReachedTermination
    assert result.message() == "fell: pelvis below 0.60 m"


def test_non_sole_geometry_ids(atlas):
    plant, scene_graph, model, _ = atlas
    ids = non_sole_geometry_ids(plant, scene_graph, model)
    inspector = scene_graph.model_inspector()
    names = {inspector.GetName(i).split("::")[-1] for i in ids}
    assert "pelvis_collision" in names and "l_lleg_collision" in names
    assert not any(n.startswith(("l_foot_sole_", "r_foot_sole_")) for n in names)
    # The default (every collision geometry off the feet) is the same set for this model.
    assert SupportPolygonSafety(plant, model)._body_ids == {i.get_value() for i in ids}


def test_unactuated_robot_falls_and_the_simulation_stops():
    """Atlas with zero torques collapses; a body touches the ground; the run ends early."""
    builder = DiagramBuilder()
    plant, scene_graph, model, q0 = add_atlas_plant(builder, Scenario())
    # Thresholds out of the way: only the body-contact rule can fire.
    config = SafetyConfig(fall_pelvis_height=0.0, fall_com_outside_distance=10.0)
    body_ids = non_sole_geometry_ids(plant, scene_graph, model)
    safety = builder.AddNamedSystem("safety", SupportPolygonSafety(plant, model, config, body_ids))
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(30)))
    mode = builder.AddSystem(ConstantVectorSource([0.0]))
    proposal = builder.AddSystem(ConstantVectorSource(_targets(q0[model.q_index])))
    builder.Connect(zero.get_output_port(), plant.get_actuation_input_port(model.instance))
    builder.Connect(plant.get_state_output_port(), safety.GetInputPort("estimated_state"))
    builder.Connect(mode.get_output_port(), safety.GetInputPort("support_mode"))
    builder.Connect(proposal.get_output_port(), safety.GetInputPort("proposed_joint_targets"))
    builder.Connect(plant.get_contact_results_output_port(), safety.GetInputPort("contact_results"))
    log = LogVectorOutput(safety.GetOutputPort("safety_status"), builder, 0.01)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), q0)
    simulator.set_monitor(fall_monitor(diagram, safety))
    simulator.Initialize()
    result = simulator.AdvanceTo(3.0)
    assert result.reason() == result.ReturnReason.kReachedTerminationCondition
    assert result.message() == "fell: a body part other than a sole touches the ground"
    assert 0.1 < result.return_time() < 3.0
    times = log.FindLog(context).sample_times()
    assert times[-1] == pytest.approx(result.return_time(), abs=0.011)
    status = safety.status(safety.GetMyContextFromRoot(context))
    assert status["fall_reason"] == FallReason.BODY_CONTACT


def test_distance_along_a_ray_to_a_shrunk_polygon():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])  # counter-clockwise
    p = [0.25, 0.5]
    assert distance_along(square, p, [1.0, 0.0]) == pytest.approx(0.75)
    assert distance_along(square, p, [-1.0, 0.0]) == pytest.approx(0.25)
    assert distance_along(square, p, [1.0, 0.0], inset=0.1) == pytest.approx(0.65)
    d = np.array([1.0, 1.0]) / np.sqrt(2.0)  # to the top edge first (0.5 up)
    assert distance_along(square, p, d) == pytest.approx(0.5 * np.sqrt(2.0))
    assert distance_along(square, [0.05, 0.5], [1.0, 0.0], inset=0.1) == 0.0  # in the band
    assert distance_along(square, [2.0, 0.5], [-1.0, 0.0]) == 0.0  # outside

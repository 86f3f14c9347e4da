"""Tests of the project's Atlas URDF (models/atlas/urdf/atlas.urdf).

The reference-comparison tests need Drake's atlas_minimal_contact.urdf in the
``shared/reference`` folder beside the repository; they are skipped when it is
absent (the project itself never needs the reference at run time).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from pydrake.geometry import Box, Capsule, HalfSpace, Sphere
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    CoulombFriction,
    MultibodyPlant,
)
from pydrake.multibody.tree import JointActuatorIndex, RevoluteJoint
from pydrake.systems.framework import DiagramBuilder

PACKAGE_DIR = Path(__file__).resolve().parents[1] / "models" / "atlas"
URDF_PATH = PACKAGE_DIR / "urdf" / "atlas.urdf"
ATLAS_URL = "package://atlas_drake_models/urdf/atlas.urdf"
REFERENCE = (
    Path(__file__).resolve().parents[2] / "shared" / "reference" / "atlas_minimal_contact.urdf"
)

ACTUATOR_ORDER = (
    "back_bkz back_bky back_bkx l_arm_elx l_arm_ely l_arm_mwx l_arm_shx l_arm_shz "
    "l_arm_uwy l_arm_lwy l_leg_kny l_leg_akx l_leg_hpy l_leg_hpx l_leg_aky l_leg_hpz "
    "neck_ay r_arm_elx r_arm_ely r_arm_mwx r_arm_shx r_arm_shz r_arm_uwy r_arm_lwy "
    "r_leg_kny r_leg_akx r_leg_hpy r_leg_hpx r_leg_aky r_leg_hpz"
).split()

PHYSICAL_LINKS = {"pelvis", "ltorso", "mtorso", "utorso", "head"} | {
    f"{s}_{n}"
    for s in "lr"
    for n in (
        "clav",
        "scap",
        "uarm",
        "larm",
        "ufarm",
        "lfarm",
        "hand",
        "uglut",
        "lglut",
        "uleg",
        "lleg",
        "talus",
        "foot",
    )
}

# Massive sensor links of the reference and the physical link each is lumped into.
EXPECTED_LUMPING = {
    "utorso": {"l_situational_awareness_camera_link", "r_situational_awareness_camera_link"},
    "head": {
        "hokuyo_link",
        "head_hokuyo_frame",
        "left_camera_frame",
        "right_camera_frame",
        "center_top_led_frame",
        "center_bottom_led_frame",
        "left_led_frame",
        "right_led_frame",
    },
    "l_hand": {"l_hand_force_torque"},
    "r_hand": {"r_hand_force_torque"},
}
REFERENCE_TOTAL_MASS = 175.117964  # sum over all links of the reference, kg

# Frames the project relies on: name -> body.
KEPT_FRAMES = {
    "left_camera_frame": "head",
    "left_camera_optical_frame": "head",
    "right_camera_frame": "head",
    "right_camera_optical_frame": "head",
    "hokuyo_link": "head",
    "head_hokuyo_frame": "head",
    "l_situational_awareness_camera_link": "utorso",
    "r_situational_awareness_camera_link": "utorso",
    "l_hand_force_torque": "l_hand",
    "r_hand_force_torque": "r_hand",
    "l_hand_mount": "l_hand",
    "r_hand_mount": "r_hand",
    "l_foot_sole": "l_foot",
    "r_foot_sole": "r_foot",
    "l_foot_toe": "l_foot",
    "r_foot_toe": "r_foot",
}

SOLE_PREFIX = {"l_foot": "l_foot_sole_", "r_foot": "r_foot_sole_"}
BODY_COLLISION_LINKS = ["pelvis", "utorso", "head"] + [
    f"{s}_{n}" for s in "lr" for n in ("uleg", "lleg", "uarm", "larm", "hand")
]
SOLE_Z = -0.07645

STANDING = dict(
    l_leg_hpy=-0.25,
    r_leg_hpy=-0.25,
    l_leg_kny=0.5,
    r_leg_kny=0.5,
    l_leg_aky=-0.25,
    r_leg_aky=-0.25,
    l_arm_shx=-1.3,
    r_arm_shx=1.3,
)


def needs_reference():
    return pytest.mark.skipif(
        not REFERENCE.exists(),
        reason=f"reference model not found at {REFERENCE}: put the project's shared/ folder "
        "(reference/atlas_minimal_contact.urdf) beside the repository, as CI does",
    )


def short(name: str) -> str:
    """SceneGraph scopes names by model instance ('atlas::x'); return 'x'."""
    return name.split("::")[-1]


def add_atlas(plant: MultibodyPlant):
    parser = Parser(plant)
    parser.SetStrictParsing()  # any parser warning becomes an error
    parser.package_map().Add("atlas_drake_models", str(PACKAGE_DIR))
    (model,) = parser.AddModelsFromUrl(ATLAS_URL)
    return model


def reference_text_without_visuals() -> str:
    root = ET.parse(REFERENCE).getroot()
    for parent in root.iter():
        for child in list(parent):
            if child.tag == "visual":
                parent.remove(child)
    return ET.tostring(root, encoding="unicode")


class World:
    """Atlas + ground half-space in a diagram (for geometry queries)."""

    def __init__(self):
        builder = DiagramBuilder()
        self.plant, self.scene_graph = AddMultibodyPlantSceneGraph(builder, 1e-3)
        self.model = add_atlas(self.plant)
        self.ground = self.plant.RegisterCollisionGeometry(
            self.plant.world_body(),
            RigidTransform(),
            HalfSpace(),
            "ground",
            CoulombFriction(1.0, 1.0),
        )
        self.plant.Finalize()
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        self.plant_context = self.plant.GetMyContextFromRoot(self.context)
        self.sg_context = self.scene_graph.GetMyContextFromRoot(self.context)

    def set_posture(self, angles: dict, X_WP: RigidTransform):
        for i in self.plant.GetJointIndices(self.model):
            joint = self.plant.get_joint(i)
            if isinstance(joint, RevoluteJoint):
                joint.set_angle(self.plant_context, angles.get(joint.name(), 0.0))
        self.plant.SetFreeBodyPose(self.plant_context, self.plant.GetBodyByName("pelvis"), X_WP)

    def stand(self, angles: dict, sink: float = 0.0):
        """Pose with the left sole frame at height -sink (pelvis upright)."""
        self.set_posture(angles, RigidTransform([0, 0, 1.0]))
        z = (
            self.plant.GetFrameByName("l_foot_sole")
            .CalcPoseInWorld(self.plant_context)
            .translation()[2]
        )
        self.set_posture(angles, RigidTransform([0, 0, 1.0 - z - sink]))

    def query(self):
        return self.scene_graph.get_query_output_port().Eval(self.sg_context)


@pytest.fixture(scope="module")
def world() -> World:
    return World()


@pytest.fixture(scope="module")
def urdf_xml() -> ET.Element:
    return ET.parse(URDF_PATH).getroot()


@pytest.fixture(scope="module")
def reference():
    if not REFERENCE.exists():
        pytest.skip(
            f"reference model not found at {REFERENCE}: put the project's shared/ folder "
            "beside the repository, as CI does"
        )
    plant = MultibodyPlant(1e-3)
    Parser(plant).AddModelsFromString(reference_text_without_visuals(), "urdf")
    plant.Finalize()
    return plant, ET.parse(REFERENCE).getroot()


# ---------------------------------------------------------------- the model itself


def test_parses_without_warnings_and_counts(world):
    plant = world.plant
    assert plant.time_step() == 1e-3
    assert plant.num_actuators() == 30
    revolute = [
        plant.get_joint(i)
        for i in plant.GetJointIndices(world.model)
        if isinstance(plant.get_joint(i), RevoluteJoint)
    ]
    assert len(revolute) == 30
    bodies = plant.GetBodyIndices(world.model)
    assert {plant.get_body(b).name() for b in bodies} == PHYSICAL_LINKS
    # Floating base: the pelvis is free, 7 + 30 positions.
    assert plant.GetBodyByName("pelvis").is_floating_base_body()
    assert plant.num_positions() == 37 and plant.num_velocities() == 36


def test_urdf_has_no_fixed_joints_and_one_transmission_per_joint(urdf_xml):
    joints = urdf_xml.findall("joint")
    assert len(joints) == 30 and all(j.get("type") == "revolute" for j in joints)
    trans = urdf_xml.findall("transmission")
    assert [t.find("joint").get("name") for t in trans] == ACTUATOR_ORDER
    for t in trans:
        assert t.get("type") == "SimpleTransmission"
        assert t.find("mechanicalReduction").text.strip() == "1"


def test_actuator_order_and_effort_limits(world, urdf_xml):
    plant = world.plant
    effort = {
        j.get("name"): float(j.find("limit").get("effort")) for j in urdf_xml.findall("joint")
    }
    names = []
    for i in range(plant.num_actuators()):
        actuator = plant.get_joint_actuator(JointActuatorIndex(i))
        names.append(actuator.joint().name())
        assert actuator.effort_limit() == effort[actuator.joint().name()]
    assert names == ACTUATOR_ORDER


def test_total_mass(world):
    plant = world.plant
    mass = sum(plant.get_body(b).default_mass() for b in plant.GetBodyIndices(world.model))
    expected = REFERENCE_TOTAL_MASS
    if REFERENCE.exists():
        expected = sum(
            float(m.get("value"))
            for m in ET.parse(REFERENCE).getroot().findall("link/inertial/mass")
        )
    assert mass == pytest.approx(expected, rel=1e-6)
    assert mass == pytest.approx(175.1, abs=0.05)


def test_kept_frames(world):
    plant = world.plant
    for name, body in KEPT_FRAMES.items():
        frame = plant.GetFrameByName(name, world.model)
        assert frame.body().name() == body, name


def test_foot_box_bottom_is_sole_plane(urdf_xml):
    for foot in ("l_foot", "r_foot"):
        link = urdf_xml.find(f"link[@name='{foot}']")
        bottoms = []
        for v in link.findall("visual"):
            b = v.find("geometry/box")
            o = v.find("origin")
            if b is None or any(float(a) != 0 for a in o.get("rpy").split()):
                continue
            z = float(o.get("xyz").split()[2]) - float(b.get("size").split()[2]) / 2
            bottoms.append(z)
        assert min(bottoms) == pytest.approx(SOLE_Z, abs=1e-9)


# ---------------------------------------------------------------- contact geometry


def collision_names(world, body_name: str) -> dict[str, object]:
    inspector = world.scene_graph.model_inspector()
    body = world.plant.GetBodyByName(body_name)
    return {short(inspector.GetName(g)): g for g in world.plant.GetCollisionGeometriesForBody(body)}


def test_sole_points(world):
    inspector = world.scene_graph.model_inspector()
    for foot, prefix in SOLE_PREFIX.items():
        geoms = collision_names(world, foot)
        assert len(geoms) == 8, "feet carry only the 8 sole points"
        for name, g in geoms.items():
            assert name.startswith(prefix)
            shape = inspector.GetShape(g)
            assert isinstance(shape, Sphere) and shape.radius() == 0.0
            p = inspector.GetPoseInFrame(g).translation()
            assert p[2] == SOLE_Z
            assert -0.0876 <= p[0] <= 0.1728
    # Left/right y values as in the reference (not exactly mirrored).
    ys = {
        foot: sorted(
            {
                round(inspector.GetPoseInFrame(g).translation()[1], 6)
                for g in collision_names(world, foot).values()
            }
        )
        for foot in SOLE_PREFIX
    }
    assert ys == {"l_foot": [-0.0626, 0.066], "r_foot": [-0.066, 0.0626]}


@needs_reference()
def test_sole_points_match_reference(world, reference):
    _, ref_xml = reference
    inspector = world.scene_graph.model_inspector()
    for foot in SOLE_PREFIX:
        ref_pts = sorted(
            tuple(float(v) for v in c.find("origin").get("xyz").split())
            for c in ref_xml.find(f"link[@name='{foot}']").findall("collision")
        )
        ours = sorted(
            tuple(inspector.GetPoseInFrame(g).translation())
            for g in collision_names(world, foot).values()
        )
        assert ours == ref_pts


def test_body_collision_shapes_and_names(world):
    plant = world.plant
    for link in BODY_COLLISION_LINKS:
        assert collision_names(world, link), f"{link} has no collision shape"
    for b in plant.GetBodyIndices(world.model):
        body = plant.get_body(b)
        for name in collision_names(world, body.name()):
            if body.name() in SOLE_PREFIX:
                assert name.startswith(SOLE_PREFIX[body.name()])
            else:
                assert name.startswith(body.name() + "_") and name.endswith("_collision"), name
                assert not name.startswith(("l_foot_sole_", "r_foot_sole_"))


def test_robot_never_collides_with_itself(world):
    inspector = world.scene_graph.model_inspector()
    robot = [
        g
        for g in inspector.GetAllGeometryIds()
        if g != world.ground and inspector.GetProximityProperties(g) is not None
    ]
    assert len(robot) > 16
    for i, a in enumerate(robot):
        for b in robot[i + 1 :]:
            assert inspector.CollisionFiltered(a, b), (inspector.GetName(a), inspector.GetName(b))
        assert not inspector.CollisionFiltered(a, world.ground)
    # q = 0, pelvis at 1 m: no robot-robot pair is reported.
    world.set_posture({}, RigidTransform([0, 0, 1.0]))
    pairs = world.query().ComputePointPairPenetration()
    assert all(world.ground in (p.id_A, p.id_B) for p in pairs)
    assert not pairs


def test_standing_touches_ground_only_with_soles(world):
    world.stand(STANDING, sink=0.001)
    inspector = world.scene_graph.model_inspector()
    pairs = world.query().ComputePointPairPenetration()
    names = sorted(
        short(inspector.GetName(p.id_B if p.id_A == world.ground else p.id_A)) for p in pairs
    )
    assert len(names) == 16
    assert all(n.startswith(("l_foot_sole_", "r_foot_sole_")) for n in names)


def test_body_shapes_clear_ground_in_crouch(world):
    # Deep crouch, feet flat: the shins still end well above the ground.
    crouch = dict(
        STANDING,
        l_leg_hpy=-0.7,
        r_leg_hpy=-0.7,
        l_leg_kny=1.4,
        r_leg_kny=1.4,
        l_leg_aky=-0.7,
        r_leg_aky=-0.7,
    )
    world.stand(crouch, sink=0.001)
    inspector = world.scene_graph.model_inspector()
    plant, ctx = world.plant, world.plant_context
    for side in "lr":
        body = plant.GetBodyByName(f"{side}_lleg")
        X_WB = body.EvalPoseInWorld(ctx)
        for g in plant.GetCollisionGeometriesForBody(body):
            shape = inspector.GetShape(g)
            assert isinstance(shape, Capsule)
            X_WG = X_WB @ inspector.GetPoseInFrame(g)
            axis = X_WG.rotation().col(2)
            ends = [X_WG.translation() + s * shape.length() / 2 * axis for s in (-1, 1)]
            lowest = min(e[2] for e in ends) - shape.radius()
            assert lowest > 0.08, f"{side}_lleg collision only {lowest:.3f} m above ground"
    pairs = world.query().ComputePointPairPenetration()
    assert all(
        short(inspector.GetName(p.id_B if p.id_A == world.ground else p.id_A)).startswith(
            ("l_foot_sole_", "r_foot_sole_")
        )
        for p in pairs
    )


def test_fallen_robot_lies_on_body_shapes(world):
    inspector = world.scene_graph.model_inspector()
    # Lying on its back (pitched back by 90 degrees), pelvis 0.12 m above the floor.
    world.set_posture(STANDING, RigidTransform(RollPitchYaw(0, -np.pi / 2, 0), [0, 0, 0.12]))
    pairs = world.query().ComputePointPairPenetration()
    names = {short(inspector.GetName(p.id_B if p.id_A == world.ground else p.id_A)) for p in pairs}
    assert names & {"pelvis_collision", "utorso_backpack_collision", "utorso_chest_collision"}
    assert not any(n.startswith(("l_foot_sole_", "r_foot_sole_")) for n in names)
    # Face down.
    world.set_posture(STANDING, RigidTransform(RollPitchYaw(0, np.pi / 2, 0), [0, 0, 0.12]))
    pairs = world.query().ComputePointPairPenetration()
    names = {short(inspector.GetName(p.id_B if p.id_A == world.ground else p.id_A)) for p in pairs}
    assert names & {"pelvis_collision", "utorso_chest_collision", "head_collision"}


def test_box_shapes_used(world):
    # The torso, pelvis and head collisions are boxes (a quick structural check).
    inspector = world.scene_graph.model_inspector()
    for link in ("pelvis", "utorso", "head"):
        for g in collision_names(world, link).values():
            assert isinstance(inspector.GetShape(g), Box)


# ---------------------------------------------------------------- against the reference


@needs_reference()
def test_joints_match_reference(world, reference):
    ref_plant, _ = reference
    plant = world.plant
    ours = {
        plant.get_joint(i).name(): plant.get_joint(i)
        for i in plant.GetJointIndices(world.model)
        if isinstance(plant.get_joint(i), RevoluteJoint)
    }
    theirs = {
        ref_plant.get_joint(i).name(): ref_plant.get_joint(i)
        for i in ref_plant.GetJointIndices()
        if isinstance(ref_plant.get_joint(i), RevoluteJoint)
    }
    assert set(ours) == set(theirs)
    for name, a in ours.items():
        b = theirs[name]
        assert a.parent_body().name() == b.parent_body().name(), name
        assert a.child_body().name() == b.child_body().name(), name
        Xa = a.frame_on_parent().GetFixedPoseInBodyFrame()
        Xb = b.frame_on_parent().GetFixedPoseInBodyFrame()
        assert np.array_equal(Xa.GetAsMatrix4(), Xb.GetAsMatrix4()), name
        assert np.array_equal(
            a.frame_on_child().GetFixedPoseInBodyFrame().GetAsMatrix4(),
            b.frame_on_child().GetFixedPoseInBodyFrame().GetAsMatrix4(),
        )
        assert np.array_equal(a.revolute_axis(), b.revolute_axis()), name
        for f in (
            "position_lower_limits",
            "position_upper_limits",
            "velocity_lower_limits",
            "velocity_upper_limits",
        ):
            assert np.array_equal(getattr(a, f)(), getattr(b, f)()), (name, f)
        assert a.default_damping() == b.default_damping(), name
    effort = {}
    for i in range(ref_plant.num_actuators()):
        act = ref_plant.get_joint_actuator(JointActuatorIndex(i))
        effort[act.joint().name()] = act.effort_limit()
    for i in range(plant.num_actuators()):
        act = plant.get_joint_actuator(JointActuatorIndex(i))
        assert act.effort_limit() == effort[act.joint().name()]
    # Same actuator order as the reference.
    assert [
        ref_plant.get_joint_actuator(JointActuatorIndex(i)).joint().name()
        for i in range(ref_plant.num_actuators())
    ] == ACTUATOR_ORDER


@needs_reference()
def test_joint_dynamics_tags_match_reference(urdf_xml, reference):
    _, ref_xml = reference
    ref = {j.get("name"): j for j in ref_xml.findall("joint") if j.get("type") == "revolute"}
    for j in urdf_xml.findall("joint"):
        r = ref[j.get("name")]
        for tag in ("dynamics", "limit"):
            mine = {k: float(v) for k, v in j.find(tag).attrib.items()}
            theirs = {k: float(v) for k, v in r.find(tag).attrib.items()}
            assert mine == theirs, (j.get("name"), tag)


def _lumping_from_reference(ref_xml) -> dict[str, set[str]]:
    """Walk the reference's fixed joints: massive non-physical link -> host link."""
    fixed_parent = {
        j.find("child").get("link"): j.find("parent").get("link")
        for j in ref_xml.findall("joint")
        if j.get("type") == "fixed"
    }
    lumping: dict[str, set[str]] = {}
    for link in ref_xml.findall("link"):
        name = link.get("name")
        mass = link.find("inertial/mass")
        if name in PHYSICAL_LINKS or mass is None or float(mass.get("value")) == 0:
            continue
        host = name
        while host not in PHYSICAL_LINKS:
            host = fixed_parent[host]
        lumping.setdefault(host, set()).add(name)
    return lumping


@needs_reference()
def test_link_masses_match_reference_plus_lumped(world, reference):
    _, ref_xml = reference
    lumping = _lumping_from_reference(ref_xml)
    assert lumping == EXPECTED_LUMPING
    ref_mass = {
        link.get("name"): float(link.find("inertial/mass").get("value"))
        for link in ref_xml.findall("link")
        if link.find("inertial") is not None
    }
    for name in PHYSICAL_LINKS:
        expected = ref_mass[name] + sum(ref_mass[s] for s in lumping.get(name, ()))
        assert world.plant.GetBodyByName(name).default_mass() == pytest.approx(expected, rel=1e-12)


@needs_reference()
def test_composite_inertia_matches_reference(world, reference):
    ref_plant, _ = reference
    results = []
    for plant, bodies in (
        (world.plant, world.plant.GetBodyIndices(world.model)),
        (
            ref_plant,
            [b for b in ref_plant.GetBodyIndices(ref_plant.GetModelInstanceByName("atlas"))],
        ),
    ):
        ctx = plant.CreateDefaultContext()
        pelvis = plant.GetBodyByName("pelvis")
        results.append(plant.CalcSpatialInertia(ctx, pelvis.body_frame(), bodies))
    ours, theirs = results
    assert ours.get_mass() == pytest.approx(theirs.get_mass(), rel=1e-12)
    np.testing.assert_allclose(
        ours.CopyToFullMatrix6(), theirs.CopyToFullMatrix6(), rtol=1e-10, atol=1e-12
    )


@needs_reference()
def test_inertia_of_each_link_with_its_sensors(world, reference):
    """Each physical link's spatial inertia (about its origin) equals the reference
    link's plus that of the sensor links welded to it."""
    ref_plant, ref_xml = reference
    lumping = _lumping_from_reference(ref_xml)
    ref_ctx = ref_plant.CreateDefaultContext()
    ctx = world.plant.CreateDefaultContext()
    for name in PHYSICAL_LINKS:
        members = [ref_plant.GetBodyByName(n).index() for n in {name} | lumping.get(name, set())]
        frame = ref_plant.GetBodyByName(name).body_frame()
        theirs = ref_plant.CalcSpatialInertia(ref_ctx, frame, members)
        body = world.plant.GetBodyByName(name)
        ours = world.plant.CalcSpatialInertia(ctx, body.body_frame(), [body.index()])
        np.testing.assert_allclose(
            ours.CopyToFullMatrix6(),
            theirs.CopyToFullMatrix6(),
            rtol=1e-10,
            atol=1e-13,
            err_msg=name,
        )


@needs_reference()
def test_frames_match_reference(world, reference):
    ref_plant, _ = reference
    ref_ctx = ref_plant.CreateDefaultContext()
    ctx = world.plant.CreateDefaultContext()
    for name, body in KEPT_FRAMES.items():
        ours = world.plant.GetFrameByName(name).CalcPose(
            ctx, world.plant.GetBodyByName(body).body_frame()
        )
        theirs = ref_plant.GetFrameByName(name).CalcPose(
            ref_ctx, ref_plant.GetBodyByName(body).body_frame()
        )
        np.testing.assert_allclose(
            ours.GetAsMatrix4(), theirs.GetAsMatrix4(), atol=1e-12, err_msg=name
        )

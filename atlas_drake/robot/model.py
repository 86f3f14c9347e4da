"""Atlas in a MultibodyPlant: the model, its joint groups, soles and standing posture.

``add_atlas(plant, scenario)`` adds the robot and the ground to a plant (before
``Finalize``) and returns an :class:`AtlasModel` with everything callers need.
After ``plant.Finalize()``, call ``model.finalize(plant)`` to fill the actuator
order and the index maps, then ``nominal_posture(plant, model, scenario.stand)``
for the standing configuration.

Conventions used throughout the package:
- World frame W: z up, x forward (the walking direction), y to the robot's left.
- "Joint order" means *actuator order*: the order of the plant's joint actuators,
  which is the order of the URDF's transmissions (``model.joint_names``).
- The sole frame ``{l,r}_sole`` (S) is fixed to the foot at the centre of the sole's
  contact rectangle, on the sole plane, axes parallel to the foot frame.
"""

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from atlas_drake_models import ATLAS_PACKAGE_DIR
from pydrake.geometry import Box, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, ModelInstanceIndex, SpatialInertia

from atlas_drake.robot.contact import SIDE_PREFIX, SIDES, SOLE, SOLE_PRELOAD_DEPTH, SoleGeometry
from atlas_drake.robot.joints import (
    GAIN_GROUP_MEMBERS,
    JOINT_GROUPS,
    LEG_JOINT_SUFFIXES,
    LINK_GROUPS,
)


@dataclass
class AtlasModel:
    """Handles to Atlas in one plant; index arrays are filled by ``finalize``.

    Index arrays map the actuator order (size 30) into the plant's vectors:
    ``q_index[i]`` / ``v_index[i]`` is where joint ``joint_names[i]`` sits in the
    plant's positions q (37) / velocities v (36).
    """

    instance: ModelInstanceIndex
    pelvis_name: str = "pelvis"
    foot_names: dict = field(default_factory=lambda: {"left": "l_foot", "right": "r_foot"})
    sole_frame_names: dict = field(default_factory=lambda: {"left": "l_sole", "right": "r_sole"})
    sole: SoleGeometry = SOLE
    joint_names: tuple = ()
    q_index: np.ndarray = None
    v_index: np.ndarray = None
    groups: dict = field(default_factory=dict)  # group name -> indices in actuator order
    effort_limits: np.ndarray = None  # [N m], actuator order
    position_lower: np.ndarray = None  # [rad]
    position_upper: np.ndarray = None  # [rad]
    velocity_limits: np.ndarray = None  # [rad/s]

    def finalize(self, plant: MultibodyPlant) -> "AtlasModel":
        """Reads the actuator order and limits from a finalized plant."""
        names, qi, vi, effort, lo, hi, vel = [], [], [], [], [], [], []
        for a in plant.GetJointActuatorIndices(self.instance):
            act = plant.get_joint_actuator(a)
            joint = act.joint()
            names.append(joint.name())
            qi.append(joint.position_start())
            vi.append(joint.velocity_start())
            effort.append(act.effort_limit())
            lo.append(joint.position_lower_limits()[0])
            hi.append(joint.position_upper_limits()[0])
            vel.append(joint.velocity_upper_limits()[0])
        self.joint_names = tuple(names)
        self.q_index, self.v_index = np.array(qi), np.array(vi)
        self.effort_limits = np.array(effort)
        self.position_lower, self.position_upper = np.array(lo), np.array(hi)
        self.velocity_limits = np.array(vel)
        self.groups = {
            g: np.array([i for i, n in enumerate(names) if pred(n)], dtype=int)
            for g, pred in JOINT_GROUPS.items()
        }
        covered = np.concatenate(list(self.groups.values()))
        if len(names) != 30 or sorted(covered) != list(range(len(names))):
            raise ValueError(f"expected Atlas's 30 actuated joints in known groups, got {names}")
        return self

    def index(self, joint_name: str) -> int:
        """Position of a joint in actuator order."""
        return self.joint_names.index(joint_name)

    def leg(self, side: str) -> np.ndarray:
        """Actuator-order indices of a leg's joints, hip to ankle (LEG_JOINT_SUFFIXES)."""
        p = SIDE_PREFIX[side]
        return np.array([self.index(f"{p}_leg_{s}") for s in LEG_JOINT_SUFFIXES])

    def gain_vector(self, gains: dict, swing_side: str | None = None):
        """(kp, kd) per joint in actuator order from ``ControllerConfig.gains``.

        The leg of ``swing_side`` (if any) gets the ``swing_leg`` gains.
        """
        kp, kd = np.zeros(len(self.joint_names)), np.zeros(len(self.joint_names))
        for group, members in GAIN_GROUP_MEMBERS.items():
            for m in members:
                kp[self.groups[m]] = gains[group].kp
                kd[self.groups[m]] = gains[group].kd
        if swing_side is not None:
            kp[self.leg(swing_side)] = gains["swing_leg"].kp
            kd[self.leg(swing_side)] = gains["swing_leg"].kd
        return kp, kd

    def sole_frame(self, plant: MultibodyPlant, side: str):
        return plant.GetFrameByName(self.sole_frame_names[side], self.instance)

    def pelvis(self, plant: MultibodyPlant):
        return plant.GetBodyByName(self.pelvis_name, self.instance)

    def foot(self, plant: MultibodyPlant, side: str):
        return plant.GetBodyByName(self.foot_names[side], self.instance)


def add_atlas(
    plant: MultibodyPlant,
    model_url: str,
    static_friction: float = 1.0,
    dynamic_friction: float = 1.0,
    with_ground: bool = True,
    mass_scale: dict | None = None,
) -> AtlasModel:
    """Adds Atlas (floating at the pelvis) and, optionally, the ground to ``plant``.

    ``model_url`` is the project's ``package://atlas_drake_models/urdf/atlas.urdf`` or
    any URDF with the same joint and link names (for example Drake's
    ``package://drake_models/atlas/atlas_convex_hull.urdf`` when online). The ground
    is the box of ``GROUND_SIZE`` under z = 0 with the given Coulomb friction. Adds the sole frames.
    ``mass_scale`` (link group of ``LINK_GROUPS`` -> factor) scales the mass and the
    rotational inertia of those links (their centres of mass stay). Must be called before
    ``plant.Finalize()``.
    """
    parser = Parser(plant)
    parser.package_map().Add("atlas_drake_models", str(ATLAS_PACKAGE_DIR))
    try:
        if mass_scale and any(k != 1.0 for k in mass_scale.values()):
            text = Path(parser.package_map().ResolveUrl(model_url)).read_text()
            (instance,) = parser.AddModelsFromString(scaled_masses(text, mass_scale), "urdf")
        else:
            (instance,) = parser.AddModelsFromUrl(model_url)
    except Exception as e:
        raise ValueError(
            f"cannot load Atlas from {model_url}: {' '.join(str(e).split())}"
        ) from None
    model = AtlasModel(instance=instance)
    for side in SIDES:
        foot = plant.GetBodyByName(model.foot_names[side], instance)
        plant.AddFrame(
            FixedOffsetFrame(
                model.sole_frame_names[side],
                foot.body_frame(),
                RigidTransform(SOLE.p_FSo(side)),
                instance,
            )
        )
    if with_ground:
        add_ground(plant, static_friction, dynamic_friction)
    return model


def scaled_masses(urdf: str, mass_scale: dict) -> str:
    """URDF text with each link group's masses and inertias scaled (``add_atlas``).

    Edits the numbers in place in the text (an XML round trip would rename the drake:
    namespace's elements)."""
    factor = {link: k for group, k in mass_scale.items() for link in LINK_GROUPS[group]}

    def scale_link(match):
        k = factor.get(match.group(1), 1.0)
        if k == 1.0:
            return match.group(0)

        def scale(number):
            return f'{number.group(1)}="{k * float(number.group(2))!r}"'

        body = re.sub(
            r"<mass\s[^>]*>",
            lambda m: re.sub(r'(value)="([^"]+)"', scale, m.group(0)),
            match.group(0),
        )
        return re.sub(
            r"<inertia\s[^>]*>", lambda m: re.sub(r'(i[xyz]{2})="([^"]+)"', scale, m.group(0)), body
        )

    return re.sub(r'<link name="([^"]+)".*?</link>', scale_link, urdf, flags=re.DOTALL)


def add_payload(plant: MultibodyPlant, model: AtlasModel, mass: float, p_TL) -> None:
    """Welds a payload (a 0.1 m sphere of ``mass`` [kg]) to the upper torso T at p_TL [m].
    Before ``plant.Finalize()``."""
    torso = plant.GetBodyByName("utorso", model.instance)
    inertia = SpatialInertia.SolidSphereWithMass(mass, 0.1)
    payload = plant.AddRigidBody("payload", model.instance, inertia)
    plant.WeldFrames(torso.body_frame(), payload.body_frame(), RigidTransform(np.asarray(p_TL)))
    if plant.geometry_source_is_registered():
        plant.RegisterVisualGeometry(
            payload, RigidTransform(), Sphere(0.1), "payload", [0.8, 0.5, 0.1, 1.0]
        )


#: The ground is a box this large whose top face is z = 0 [m] (a box rather than a
#: HalfSpace: every shape pair then has distance queries, and Drake's deformable
#: contact does not warn about rigid half-spaces).
GROUND_SIZE = (40.0, 40.0, 1.0)


def add_ground(plant: MultibodyPlant, static_friction: float, dynamic_friction: float) -> None:
    """Registers the ground (collision: a box with its top at z = 0) and a thin slab (visual)."""
    friction = CoulombFriction(static_friction, dynamic_friction)
    world = plant.world_body()
    plant.RegisterCollisionGeometry(
        world, RigidTransform([0, 0, -0.5 * GROUND_SIZE[2]]), Box(*GROUND_SIZE), "ground", friction
    )
    plant.RegisterVisualGeometry(
        world, RigidTransform([0, 0, -0.005]), Box(20, 20, 0.01), "ground", [0.55, 0.6, 0.55, 1.0]
    )


def yaw_of(X_WF: RigidTransform) -> float:
    """The yaw [rad] of a frame's x axis about the world z (of its y axis when x is
    vertical, a sole on its toe or heel)."""
    return yaw_of_rotation(X_WF.rotation().matrix())


def yaw_of_rotation(R: np.ndarray) -> float:
    """``yaw_of`` of a rotation matrix R_WF (3, 3)."""
    if math.hypot(R[0, 0], R[1, 0]) > 1e-9:
        return math.atan2(R[1, 0], R[0, 0])
    return math.atan2(-R[0, 1], R[1, 1])


def level_pose(X_WS: RigidTransform) -> RigidTransform:
    """X_WS with its z axis turned vertical: the same origin and heading (``yaw_of``).
    A stance sole as the plan has it, flat on the ground: the controller's references and
    the safety system's prediction anchor at it, so a sole that rolls onto an edge does
    not tilt the commanded CoM with it (a 10 deg roll would move a CoM anchored there
    0.15 m)."""
    return RigidTransform(
        RotationMatrix(level_rotation(X_WS.rotation().matrix())), X_WS.translation()
    )


def level_rotation(R_WS: np.ndarray) -> np.ndarray:
    """The rotation (3, 3) of ``level_pose``: R_WS turned so its z axis is vertical, its
    heading (``yaw_of``) kept."""
    yaw = yaw_of_rotation(R_WS)
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def level_anchor(R_WS, p_WS, R_PS, p_PS) -> tuple:
    """(R_WP, p_WP): the pelvis pose that puts a sole, at X_PS in the pelvis frame, on
    ``level_pose(X_WS)``: X_WP = level(X_WS) X_PS^-1, as numpy arrays (3, 3), (3,)."""
    R_WP = level_rotation(R_WS) @ R_PS.T
    return R_WP, p_WS - R_WP @ p_PS


def sole_contact_points_F(side: str) -> np.ndarray:
    """The 8 sole contact points of the reference model in the foot frame F, (8, 3)."""
    xs = (SOLE.x_min, -0.0008, 0.086, SOLE.x_max)
    ys = (SOLE.y_outer, -SOLE.y_inner) if side == "left" else (SOLE.y_inner, -SOLE.y_outer)
    return np.array([[x, y, SOLE.z_sole] for x in xs for y in ys])


def set_joint_positions(plant, context, model: AtlasModel, q_joints: np.ndarray) -> None:
    """Writes actuator-order joint angles (30) into a plant context's positions."""
    q = plant.GetPositions(context)
    q[model.q_index] = q_joints
    plant.SetPositions(context, q)


def nominal_posture(plant: MultibodyPlant, model: AtlasModel, stand) -> np.ndarray:
    """The standing configuration: plant positions q (size ``plant.num_positions()``).

    Pelvis upright; hip yaw/roll and ankle roll zero; knees bent by
    ``stand.knee_bend``; each ankle pitch cancels hip + knee pitch so the soles lie
    flat on the ground (``SOLE_PRELOAD_DEPTH`` below z = 0); arms down beside the
    torso. The hip pitch is found (secant iteration) so that the CoM's ground
    projection is at the midpoint of the two sole centres, put at the world origin.
    """
    context = plant.CreateDefaultContext()
    qj = np.zeros(len(model.joint_names))
    for name, value in (
        ("l_arm_shx", -stand.arm_shoulder_roll),
        ("r_arm_shx", stand.arm_shoulder_roll),
        ("l_arm_elx", stand.arm_elbow_roll),
        ("r_arm_elx", -stand.arm_elbow_roll),
    ):
        qj[model.index(name)] = value

    def com_offset(hip_pitch: float) -> float:
        for side in SIDES:
            p = SIDE_PREFIX[side]
            qj[model.index(f"{p}_leg_hpy")] = hip_pitch
            qj[model.index(f"{p}_leg_kny")] = stand.knee_bend
            qj[model.index(f"{p}_leg_aky")] = -(hip_pitch + stand.knee_bend)
        set_joint_positions(plant, context, model, qj)
        mid = _sole_midpoint(plant, context, model)
        return plant.CalcCenterOfMassPositionInWorld(context, [model.instance])[0] - mid[0]

    a, b = -0.2, -0.4
    fa, fb = com_offset(a), com_offset(b)
    for _ in range(30):
        if abs(fb) < 1e-9:
            break
        a, b, fa = b, b - fb * (b - a) / (fb - fa), fb
        fb = com_offset(b)
    com_offset(b)
    # Place the pelvis so the sole midpoint is at the world origin, the soles touching
    # the ground: 0.1 mm into it, so the contact exists from the very first step (at
    # exactly z = 0 round-off may leave them a hair above it, and the robot would drop).
    pelvis = model.pelvis(plant)
    mid = _sole_midpoint(plant, context, model) + np.array([0.0, 0.0, SOLE_PRELOAD_DEPTH])
    X_WP = plant.EvalBodyPoseInWorld(context, pelvis)
    plant.SetFreeBodyPose(context, pelvis, RigidTransform(X_WP.translation() - mid))
    return plant.GetPositions(context).copy()


def _sole_midpoint(plant, context, model: AtlasModel) -> np.ndarray:
    """Midpoint of the two sole centres in world, (3,)."""
    p = [model.sole_frame(plant, s).CalcPoseInWorld(context).translation() for s in SIDES]
    return 0.5 * (p[0] + p[1])


def com_position(plant, context, model: AtlasModel) -> np.ndarray:
    """p_WCm: Atlas's centre of mass in world [m], (3,)."""
    return plant.CalcCenterOfMassPositionInWorld(context, [model.instance])


def foot_normal_forces(plant: MultibodyPlant, contact_results, model: AtlasModel) -> dict:
    """side -> total ground normal force on that foot [N], from the plant's ContactResults.

    ``contact_force()`` of a point pair acts on body B; the reaction on body A is
    its negative. Only pairs between a foot and the world count.
    """
    feet = {model.foot(plant, s).index(): s for s in SIDES}
    world = plant.world_body().index()
    out = {s: 0.0 for s in SIDES}
    for i in range(contact_results.num_point_pair_contacts()):
        info = contact_results.point_pair_contact_info(i)
        a, b = info.bodyA_index(), info.bodyB_index()
        if a in feet and b == world:
            out[feet[a]] -= info.contact_force()[2]
        elif b in feet and a == world:
            out[feet[b]] += info.contact_force()[2]
    return out

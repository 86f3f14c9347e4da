#!/usr/bin/env python3
"""Generate the project's Atlas v5 URDF for Drake.

Usage::

    python tools/make_atlas_urdf.py \\
        --reference /work/shared/reference/atlas_minimal_contact.urdf \\
        --out models/atlas/urdf/atlas.urdf

What comes from where
---------------------
* **Kinematics and inertia** are read from the reference model, Drake's
  ``atlas_minimal_contact.urdf`` (BSD-3-Clause, Robot Locomotion Group @ CSAIL;
  see ``models/atlas/LICENSE``). The reference file is *not* copied; this script
  takes numbers from it:

  - every revolute joint verbatim: name, parent, child, origin (xyz, rpy), axis,
    ``<limit lower upper effort velocity>`` and ``<dynamics damping friction>``
    (the ``<safety_controller>`` tags are dropped: Drake ignores them and warns);
  - the inertials of the 31 physical links (the links connected by revolute
    joints, rooted at the pelvis);
  - the sensor links hanging off the physical links through ``fixed`` joints
    (cameras, LEDs, hokuyo, hand force-torque sensors): the massive ones are
    lumped into the physical link they are welded to (exact composite: summed
    mass, combined centre of mass, inertia combined with the parallel-axis
    theorem through the fixed-joint chain transforms); every sensor link (massive
    or not) is kept as a Drake ``<frame>`` on its physical link, except the
    identity spindle-calibration placeholders ``{pre,post}_spindle_cal_*``;
  - the reference's own ``<frame>`` elements (hand mounts, foot sole/toe);
  - the foot contact points (8 zero-radius spheres per foot);
  - the transmission order (which fixes Drake's actuator order), without the
    transmission of the fixed ``hokuyo_joint``.

* **Geometry** (visuals and the body collision shapes) is the project's own and
  is defined in this script (``GEOMETRY`` below): boxes, cylinders, capsules and
  spheres. Right-side limbs are defined once and mirrored to the left through the
  kinematics at q = 0, so the two sides are exact mirror images.

The output contains no fixed joints; the pelvis has no joint to the world, so
Drake gives it a free (floating) joint.

Collision naming rule (repeated in the URDF header):
  * sole contact points: ``{l,r}_foot_sole_{heel,rear,front,toe}_{inner,outer}``;
  * every other collision shape: ``<link>_collision`` or ``<link>_<part>_collision``.
A contact whose robot geometry name does not start with ``l_foot_sole_`` or
``r_foot_sole_`` is a body (fall) contact. (SceneGraph reports the names scoped by
the model instance, ``atlas::l_foot_sole_heel_outer``; compare the part after
the last ``::``.)
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# The actuator order the project relies on (the reference's transmission order,
# hokuyo excluded). The script checks the reference agrees.
EXPECTED_ACTUATOR_ORDER = (
    "back_bkz back_bky back_bkx l_arm_elx l_arm_ely l_arm_mwx l_arm_shx l_arm_shz "
    "l_arm_uwy l_arm_lwy l_leg_kny l_leg_akx l_leg_hpy l_leg_hpx l_leg_aky l_leg_hpz "
    "neck_ay r_arm_elx r_arm_ely r_arm_mwx r_arm_shx r_arm_shz r_arm_uwy r_arm_lwy "
    "r_leg_kny r_leg_akx r_leg_hpy r_leg_hpx r_leg_aky r_leg_hpz"
).split()

# Order in which the physical links are written (kinematic, pelvis first).
LINK_ORDER = (
    "pelvis ltorso mtorso utorso head "
    "l_clav l_scap l_uarm l_larm l_ufarm l_lfarm l_hand "
    "r_clav r_scap r_uarm r_larm r_ufarm r_lfarm r_hand "
    "l_uglut l_lglut l_uleg l_lleg l_talus l_foot "
    "r_uglut r_lglut r_uleg r_lleg r_talus r_foot"
).split()

# Sensor links that are *not* kept as frames: identity-offset calibration
# placeholders of the hokuyo spindle (all coincide with pre_spindle).
DROP_FRAME_RE = re.compile(r"_spindle_cal_")

SOLE_PREFIX = {"l_foot": "l_foot_sole_", "r_foot": "r_foot_sole_"}

# --------------------------------------------------------------------------
# Small rigid-transform helpers (URDF conventions: R = Rz(yaw) Ry(pitch) Rx(roll)).
# --------------------------------------------------------------------------


def rpy_to_R(rpy) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def R_to_rpy(R: np.ndarray) -> tuple[float, float, float]:
    sp = -R[2, 0]
    if abs(sp) < 1 - 1e-12:
        pitch = math.asin(max(-1.0, min(1.0, sp)))
        roll = math.atan2(R[2, 1], R[2, 2])
        yaw = math.atan2(R[1, 0], R[0, 0])
    else:  # gimbal lock: put everything in yaw
        pitch = math.copysign(math.pi / 2, sp)
        roll = 0.0
        yaw = math.atan2(-R[0, 1], R[1, 1])
    return roll, pitch, yaw


def parse_vec(text: str | None, default=(0.0, 0.0, 0.0)) -> tuple[float, float, float]:
    if text is None:
        return tuple(default)
    vals = [float(v) for v in text.split()]
    if len(vals) != 3:
        raise ValueError(f"expected 3 numbers, got {text!r}")
    return tuple(vals)


def norm_text(text: str | None, default="0 0 0") -> str:
    """Whitespace-normalised copy of an attribute string (numbers kept verbatim)."""
    return " ".join(text.split()) if text is not None else default


def fmt(x: float) -> str:
    x = float(x)
    if abs(x) < 1e-14:
        return "0"
    return repr(x)


def fmt_vec(v) -> str:
    return " ".join(fmt(x) for x in v)


def fmt_geo(x: float) -> str:
    """Geometry numbers (our own design): rounded to 1e-9 m / rad, no float noise."""
    x = round(float(x), 9)
    return "0" if x == 0 else format(x, ".12g")


def fmt_geo_vec(v) -> str:
    return " ".join(fmt_geo(x) for x in v)


@dataclass
class Pose:
    """A rigid transform X_AB, remembering the reference's strings when unchanged."""

    R: np.ndarray = field(default_factory=lambda: np.eye(3))
    p: np.ndarray = field(default_factory=lambda: np.zeros(3))
    xyz_text: str | None = "0 0 0"
    rpy_text: str | None = "0 0 0"

    @staticmethod
    def from_origin(elem: ET.Element | None) -> Pose:
        if elem is None:
            return Pose()
        xyz = norm_text(elem.get("xyz"))
        rpy = norm_text(elem.get("rpy"))
        return Pose(rpy_to_R(parse_vec(rpy)), np.array(parse_vec(xyz)), xyz, rpy)

    def is_identity(self) -> bool:
        return bool(np.array_equal(self.R, np.eye(3)) and not self.p.any())

    def __matmul__(self, other: Pose) -> Pose:
        if other.is_identity():
            return self
        if self.is_identity():
            return other
        return Pose(self.R @ other.R, self.R @ other.p + self.p, None, None)

    def xyz(self) -> str:
        return self.xyz_text if self.xyz_text is not None else fmt_vec(self.p)

    def rpy(self) -> str:
        return self.rpy_text if self.rpy_text is not None else fmt_vec(R_to_rpy(self.R))


# --------------------------------------------------------------------------
# Reading the reference.
# --------------------------------------------------------------------------


@dataclass
class Inertial:
    mass: float
    com: np.ndarray  # in the link frame
    I_com: np.ndarray  # 3x3 about the COM, expressed in the link frame
    # verbatim strings, for links written unchanged
    mass_text: str = ""
    origin_xyz: str = "0 0 0"
    origin_rpy: str = "0 0 0"
    inertia_attrs: dict[str, str] = field(default_factory=dict)


def read_inertial(link: ET.Element) -> Inertial | None:
    elem = link.find("inertial")
    if elem is None:
        return None
    mass_text = elem.find("mass").get("value")
    origin = Pose.from_origin(elem.find("origin"))
    ia = elem.find("inertia").attrib
    g = {k: float(ia.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    I_o = np.array(
        [
            [g["ixx"], g["ixy"], g["ixz"]],
            [g["ixy"], g["iyy"], g["iyz"]],
            [g["ixz"], g["iyz"], g["izz"]],
        ]
    )
    return Inertial(
        mass=float(mass_text),
        com=origin.p.copy(),
        I_com=origin.R @ I_o @ origin.R.T,
        mass_text=mass_text,
        origin_xyz=origin.xyz(),
        origin_rpy=origin.rpy(),
        inertia_attrs={k: ia.get(k, "0") for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")},
    )


@dataclass
class Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: Pose
    elem: ET.Element


@dataclass
class Reference:
    links: dict[str, ET.Element]
    joints: list[Joint]
    frames: list[ET.Element]
    transmission_joints: list[str]


def read_reference(path: Path) -> Reference:
    root = ET.parse(path).getroot()
    links = {e.get("name"): e for e in root.findall("link")}
    joints = [
        Joint(
            e.get("name"),
            e.get("type"),
            e.find("parent").get("link"),
            e.find("child").get("link"),
            Pose.from_origin(e.find("origin")),
            e,
        )
        for e in root.findall("joint")
    ]
    frames = root.findall("frame")
    trans = [t.find("joint").get("name") for t in root.findall("transmission")]
    return Reference(links, joints, frames, trans)


def composite(parts: list[tuple[Inertial, Pose]]) -> Inertial:
    """Exact composite of inertials given with their poses X_HL in the host frame H."""
    m = sum(inert.mass for inert, _ in parts)
    coms = [X.R @ inert.com + X.p for inert, X in parts]
    c = sum(inert.mass * ci for (inert, _), ci in zip(parts, coms, strict=True)) / m
    inertia = np.zeros((3, 3))
    for (inert, X), ci in zip(parts, coms, strict=True):
        d = ci - c
        inertia += X.R @ inert.I_com @ X.R.T + inert.mass * (d @ d * np.eye(3) - np.outer(d, d))
    inertia = 0.5 * (inertia + inertia.T)
    return Inertial(mass=m, com=c, I_com=inertia)


# --------------------------------------------------------------------------
# Our geometry.
# --------------------------------------------------------------------------

MATERIALS = {
    "atlas_dark_grey": (0.20, 0.21, 0.23, 1.0),
    "atlas_black": (0.05, 0.05, 0.06, 1.0),
    "atlas_silver": (0.60, 0.62, 0.65, 1.0),
    "atlas_orange": (0.91, 0.44, 0.03, 1.0),
    "atlas_lens": (0.10, 0.18, 0.30, 1.0),
}


@dataclass
class Shape:
    """One geometry: kind in {box, cylinder, capsule, sphere}; axis of cylinders
    and capsules is the local z; pose (R, p) in the link frame."""

    name: str
    kind: str
    dims: tuple[float, ...]  # box: (sx, sy, sz); cylinder/capsule: (radius, length); sphere: (r,)
    p: np.ndarray
    R: np.ndarray
    material: str | None = None  # visuals only

    def mirrored(self, S: np.ndarray, name: str) -> Shape:
        """Image under the reflection S (det -1), composed with a flip of the
        shape's own x axis (which leaves every shape here unchanged)."""
        D = np.diag([-1.0, 1.0, 1.0])
        return Shape(name, self.kind, self.dims, S @ self.p, S @ self.R @ D, self.material)


_UNIT = {"x": np.array([1.0, 0, 0]), "y": np.array([0, 1.0, 0]), "z": np.array([0, 0, 1.0])}


def _R_z_to(d: np.ndarray) -> np.ndarray:
    """A rotation taking the local z axis to the unit vector d."""
    d = d / np.linalg.norm(d)
    pitch = math.acos(max(-1.0, min(1.0, d[2])))
    yaw = math.atan2(d[1], d[0]) if math.hypot(d[0], d[1]) > 1e-12 else 0.0
    return rpy_to_R((0.0, pitch, yaw))


def box(name, size, xyz=(0, 0, 0), material=None, rpy=(0, 0, 0)) -> Shape:
    return Shape(name, "box", tuple(size), np.array(xyz, float), rpy_to_R(rpy), material)


def box_span(name, lo, hi, material=None) -> Shape:
    """Axis-aligned box from corner lo to corner hi."""
    lo, hi = np.array(lo, float), np.array(hi, float)
    return box(name, tuple(hi - lo), tuple((lo + hi) / 2), material)


def sphere(name, radius, xyz=(0, 0, 0), material=None) -> Shape:
    return Shape(name, "sphere", (radius,), np.array(xyz, float), np.eye(3), material)


def cylinder(name, radius, length, xyz=(0, 0, 0), axis="z", material=None) -> Shape:
    return Shape(
        name, "cylinder", (radius, length), np.array(xyz, float), _R_z_to(_UNIT[axis]), material
    )


def _between(kind, name, p0, p1, radius, material):
    p0, p1 = np.array(p0, float), np.array(p1, float)
    d = p1 - p0
    return Shape(
        name, kind, (radius, float(np.linalg.norm(d))), (p0 + p1) / 2, _R_z_to(d), material
    )


def capsule(name, p0, p1, radius, material=None) -> Shape:
    """Capsule whose cap centres are p0 and p1 (so it reaches radius beyond them)."""
    return _between("capsule", name, p0, p1, radius, material)


def cylinder_between(name, p0, p1, radius, material=None) -> Shape:
    return _between("cylinder", name, p0, p1, radius, material)


DG, BK, SV, OR, LN = (
    "atlas_dark_grey",
    "atlas_black",
    "atlas_silver",
    "atlas_orange",
    "atlas_lens",
)

# Geometry per link: {"visual": [...], "collision": [...]}. Coordinates are in the
# link frame (the frame of the joint that moves the link). Look at the reference's
# child-joint origins to see where each link extends (arm links along -y in their
# own frames, legs along -z). Right-side limbs only; the left is mirrored.
GEOMETRY: dict[str, dict[str, list[Shape]]] = {
    # Pelvis frame: hips at y = +-0.089, z = 0; waist (back_bkz) at x = -0.0125.
    "pelvis": {
        "visual": [
            box_span("pelvis_block", (-0.11, -0.155, 0.005), (0.11, 0.155, 0.11), DG),
            box_span("pelvis_front_plate", (0.11, -0.09, 0.02), (0.122, 0.09, 0.09), BK),
            box_span("pelvis_rear_plate", (-0.122, -0.12, 0.01), (-0.11, 0.12, 0.10), BK),
        ],
        "collision": [
            box_span("pelvis_collision", (-0.12, -0.16, -0.01), (0.12, 0.16, 0.115)),
        ],
    },
    # Waist: ltorso (back_bkz, at pelvis z = 0) and mtorso (back_bky, 0.162 up).
    "ltorso": {
        "visual": [cylinder("ltorso_waist", 0.07, 0.09, (0.0, 0.0, 0.125), "z", SV)],
        "collision": [],
    },
    "mtorso": {
        "visual": [cylinder("mtorso_back_pitch", 0.055, 0.16, (0.0, 0.0, 0.0), "y", BK)],
        "collision": [],
    },
    # Upper torso frame (back_bkx) is 0.212 above the pelvis. Shoulder yaw joints at
    # (0.1406, +-0.2256, 0.4776); neck at (0.2546, 0, 0.6215); COM at x = -0.062
    # (the backpack).
    "utorso": {
        "visual": [
            box_span("utorso_chest", (-0.10, -0.165, 0.07), (0.17, 0.165, 0.50), DG),
            box_span("utorso_belly", (-0.08, -0.12, -0.02), (0.13, 0.12, 0.08), BK),
            box_span("utorso_chest_plate", (0.17, -0.11, 0.18), (0.182, 0.11, 0.42), BK),
            box_span("utorso_backpack", (-0.33, -0.17, 0.03), (-0.10, 0.17, 0.52), BK),
            box_span("utorso_backpack_panel", (-0.342, -0.12, 0.12), (-0.33, 0.12, 0.44), OR),
            cylinder_between(
                "utorso_shoulder_yoke", (0.1406, -0.2256, 0.47), (0.1406, 0.2256, 0.47), 0.035, SV
            ),
            box_span("utorso_neck_mount", (0.17, -0.05, 0.44), (0.23, 0.05, 0.57), BK),
            cylinder_between(
                "utorso_sa_post_left", (0.155, 0.121, 0.50), (0.155, 0.121, 0.77), 0.008, SV
            ),
            cylinder_between(
                "utorso_sa_post_right", (0.155, -0.121, 0.50), (0.155, -0.121, 0.77), 0.008, SV
            ),
            box(
                "utorso_sa_camera_left",
                (0.035, 0.035, 0.03),
                (0.155, 0.121, 0.785),
                BK,
                rpy=(0, 0, 1.309),
            ),
            box(
                "utorso_sa_camera_right",
                (0.035, 0.035, 0.03),
                (0.155, -0.121, 0.785),
                BK,
                rpy=(0, 0, -1.309),
            ),
        ],
        "collision": [
            box_span("utorso_chest_collision", (-0.10, -0.17, -0.02), (0.19, 0.17, 0.52)),
            box_span("utorso_backpack_collision", (-0.34, -0.17, 0.03), (-0.10, 0.17, 0.52)),
        ],
    },
    # Head (MultiSense SL) frame at the neck pitch joint; stereo cameras at
    # (0, +-0.035, -0.002) looking along +x; hokuyo spindle at (-0.0446, 0, 0.088).
    "head": {
        "visual": [
            box_span("head_body", (-0.14, -0.085, -0.06), (0.02, 0.085, 0.08), OR),
            box_span("head_face", (0.02, -0.075, -0.03), (0.03, 0.075, 0.025), BK),
            cylinder("head_lens_left", 0.012, 0.01, (0.032, 0.035, -0.002), "x", LN),
            cylinder("head_lens_right", 0.012, 0.01, (0.032, -0.035, -0.002), "x", LN),
            cylinder("head_hokuyo_spindle", 0.032, 0.03, (-0.0446, 0.0, 0.095), "z", BK),
            cylinder("head_hokuyo", 0.022, 0.035, (-0.0146, 0.0, 0.125), "z", BK),
        ],
        "collision": [
            box_span("head_collision", (-0.14, -0.085, -0.06), (0.035, 0.085, 0.14)),
        ],
    },
    # ---- right arm (mirrored to the left) ----
    # r_clav: shoulder yaw actuator at the origin, hangs down/out to shx at (0,-0.11,-0.245).
    "r_clav": {
        "visual": [
            cylinder("r_clav_shz_actuator", 0.05, 0.08, (0.0, 0.0, -0.01), "z", SV),
            capsule("r_clav_strut", (0.0, -0.02, -0.04), (0.0, -0.11, -0.20), 0.045, DG),
        ],
        "collision": [],
    },
    # r_scap: shoulder roll (x axis) at the origin, out to ely at (0,-0.187,-0.016).
    "r_scap": {
        "visual": [
            cylinder("r_scap_shx_actuator", 0.06, 0.14, (0.0, 0.0, 0.0), "x", SV),
            capsule("r_scap_strut", (0.0, -0.04, 0.0), (0.0, -0.14, -0.012), 0.05, DG),
        ],
        "collision": [sphere("r_scap_collision", 0.075, (0.0, -0.03, 0.0))],
    },
    # r_uarm: elbow yaw (y axis) at the origin, out to elx at (0,-0.119,0.0092).
    "r_uarm": {
        "visual": [
            capsule("r_uarm_body", (0.0, 0.0, 0.0), (0.0, -0.09, 0.007), 0.055, DG),
            cylinder("r_uarm_band", 0.057, 0.02, (0.0, -0.03, 0.0), "y", OR),
        ],
        "collision": [capsule("r_uarm_collision", (0.0, 0.0, 0.0), (0.0, -0.10, 0.007), 0.055)],
    },
    # r_larm: elbow roll (x axis) at the origin, forearm out to uwy at (0,-0.29955,-0.00921).
    "r_larm": {
        "visual": [
            cylinder("r_larm_elx_actuator", 0.05, 0.12, (0.0, 0.0, 0.0), "x", SV),
            capsule("r_larm_forearm", (0.0, -0.04, 0.0), (0.0, -0.24, -0.008), 0.045, DG),
        ],
        "collision": [
            capsule("r_larm_collision", (0.0, -0.02, 0.0), (0.0, -0.28, -0.009), 0.05),
        ],
    },
    # r_ufarm: wrist yaw housing, extends back (+y) along the forearm.
    "r_ufarm": {
        "visual": [
            cylinder("r_ufarm_housing", 0.048, 0.12, (0.0, 0.07, 0.0), "y", BK),
            cylinder("r_ufarm_band", 0.05, 0.015, (0.0, 0.11, 0.0), "y", OR),
        ],
        "collision": [],
    },
    # r_lfarm: wrist roll (x axis) at the origin.
    "r_lfarm": {
        "visual": [cylinder("r_lfarm_mwx_actuator", 0.036, 0.09, (0.0, 0.0, 0.0), "x", SV)],
        "collision": [],
    },
    # r_hand: wrist to the force-torque sensor (y = -0.1245) and the mount (y = -0.195).
    "r_hand": {
        "visual": [
            cylinder_between("r_hand_wrist", (0.0, 0.0, 0.0), (0.0, -0.115, 0.0), 0.038, BK),
            cylinder("r_hand_force_torque_disk", 0.045, 0.02, (0.0, -0.1245, 0.0), "y", SV),
            box_span("r_hand_palm", (-0.045, -0.195, -0.03), (0.045, -0.135, 0.03), DG),
        ],
        "collision": [box_span("r_hand_collision", (-0.048, -0.20, -0.045), (0.048, -0.02, 0.045))],
    },
    # ---- right leg (mirrored to the left) ----
    # r_uglut: hip yaw actuator at the origin (pelvis y = -0.089).
    "r_uglut": {
        "visual": [cylinder("r_uglut_hpz_actuator", 0.05, 0.06, (0.0, 0.0, -0.015), "z", SV)],
        "collision": [],
    },
    # r_lglut: hip roll (x axis) at the origin, bracket to hpy at (0.05,-0.0225,-0.066).
    "r_lglut": {
        "visual": [
            cylinder("r_lglut_hpx_actuator", 0.045, 0.13, (0.0, 0.0, -0.03), "x", BK),
            capsule("r_lglut_bracket", (0.01, -0.005, -0.03), (0.05, -0.0225, -0.066), 0.04, DG),
        ],
        "collision": [],
    },
    # r_uleg: hip pitch (y axis) at the origin, thigh down to the knee at (-0.05,0,-0.374).
    "r_uleg": {
        "visual": [
            cylinder("r_uleg_hpy_actuator", 0.06, 0.13, (0.0, 0.0, 0.0), "y", SV),
            capsule("r_uleg_thigh", (0.0, 0.0, -0.05), (-0.045, 0.0, -0.32), 0.072, DG),
            box(
                "r_uleg_shield",
                (0.10, 0.012, 0.16),
                (-0.02, -0.074, -0.19),
                OR,
                rpy=(0.0, 0.165, 0.0),
            ),
        ],
        "collision": [
            capsule("r_uleg_collision", (0.0, 0.0, -0.04), (-0.045, 0.0, -0.32), 0.075),
        ],
    },
    # r_lleg: knee (y axis) at the origin, shin down to the ankle at (0,0,-0.422).
    # The collision capsule stops 8+ cm above the ankle so it clears the ground.
    "r_lleg": {
        "visual": [
            cylinder("r_lleg_kny_actuator", 0.058, 0.12, (0.0, 0.0, 0.0), "y", SV),
            capsule("r_lleg_shin", (0.0, 0.0, -0.04), (0.0, 0.0, -0.28), 0.058, DG),
            cylinder_between(
                "r_lleg_ankle_rod_inner", (-0.03, 0.035, -0.24), (-0.03, 0.035, -0.40), 0.012, SV
            ),
            cylinder_between(
                "r_lleg_ankle_rod_outer", (-0.03, -0.035, -0.24), (-0.03, -0.035, -0.40), 0.012, SV
            ),
        ],
        "collision": [
            capsule("r_lleg_collision", (0.0, 0.0, -0.03), (0.0, 0.0, -0.28), 0.06),
        ],
    },
    # r_talus: ankle pitch cross (y axis) at the ankle.
    "r_talus": {
        "visual": [cylinder("r_talus_cross", 0.028, 0.085, (0.0, 0.0, 0.0), "y", SV)],
        "collision": [],
    },
    # r_foot: the sole box's bottom face is the contact plane z = -0.07645; its x/y
    # extent is that of the reference contact points (filled in by the script).
    "r_foot": {
        "visual": [box_span("r_foot_ankle_block", (-0.045, -0.04, -0.05), (0.045, 0.04, 0.0), BK)],
        "collision": [],
    },
}


# --------------------------------------------------------------------------
# Building the model.
# --------------------------------------------------------------------------


@dataclass
class FrameOut:
    name: str
    link: str
    pose: Pose
    note: str = ""


@dataclass
class SolePoint:
    name: str
    xyz_text: str
    radius_text: str


def sole_point_names(link: str, points: list[np.ndarray]) -> list[str]:
    """Name sole points by their x rank (heel, rear, front, toe) and by which side
    of the foot they are on (outer = away from the robot's midline)."""
    xs = sorted({round(p[0], 9) for p in points})
    if len(xs) != 4:
        raise ValueError(f"{link}: expected 4 distinct x positions of sole points, got {xs}")
    xname = dict(zip(xs, ("heel", "rear", "front", "toe"), strict=True))
    outer_sign = 1.0 if link.startswith("l_") else -1.0
    names = []
    for p in points:
        side = "outer" if p[1] * outer_sign > 0 else "inner"
        names.append(f"{SOLE_PREFIX[link]}{xname[round(p[0], 9)]}_{side}")
    if len(set(names)) != len(names):
        raise ValueError(f"{link}: sole point names not unique: {names}")
    return names


def build(ref: Reference):
    revolute = [j for j in ref.joints if j.type == "revolute"]
    others = [j for j in ref.joints if j.type not in ("revolute", "fixed")]
    if others:
        raise ValueError(f"unexpected joint types: {[(j.name, j.type) for j in others]}")
    fixed = {j.child: j for j in ref.joints if j.type == "fixed"}

    physical = {j.parent for j in revolute} | {j.child for j in revolute}
    children = {j.child for j in ref.joints}
    roots = [n for n in ref.links if n not in children]
    if roots != ["pelvis"]:
        raise ValueError(f"expected the pelvis as the only root, got {roots}")
    if physical != set(LINK_ORDER):
        raise ValueError(f"physical links differ from LINK_ORDER: {physical ^ set(LINK_ORDER)}")

    # Each sensor link -> (host physical link, X_host_sensor).
    def host_of(name: str) -> tuple[str, Pose]:
        X = Pose()
        while name not in physical:
            j = fixed[name]
            X = j.origin @ X
            name = j.parent
        return name, X

    lumped: dict[str, list[tuple[str, float]]] = {n: [] for n in LINK_ORDER}
    parts: dict[str, list[tuple[Inertial, Pose]]] = {n: [] for n in LINK_ORDER}
    frames: list[FrameOut] = []
    dropped: list[str] = []
    for n in LINK_ORDER:
        inert = read_inertial(ref.links[n])
        if inert is None:
            raise ValueError(f"physical link {n} has no inertial")
        parts[n].append((inert, Pose()))
    for name, elem in ref.links.items():
        if name in physical:
            continue
        host, X = host_of(name)
        inert = read_inertial(elem)
        if inert is not None and inert.mass > 0:
            parts[host].append((inert, X))
            lumped[host].append((name, inert.mass))
        if DROP_FRAME_RE.search(name):
            if inert is not None and inert.mass > 0:
                raise ValueError(f"{name} is massive but matches DROP_FRAME_RE")
            dropped.append(name)
            continue
        note = (
            f"lumped sensor link, {inert.mass:g} kg"
            if inert and inert.mass > 0
            else ("massless link")
        )
        frames.append(FrameOut(name, host, X, note))
    for f in ref.frames:
        frames.append(
            FrameOut(f.get("name"), f.get("link"), Pose.from_origin(f), "frame of the reference")
        )

    inertials = {}
    for n in LINK_ORDER:
        inertials[n] = parts[n][0][0] if len(parts[n]) == 1 else composite(parts[n])

    # Sole points: the reference's foot collision spheres.
    soles: dict[str, list[SolePoint]] = {}
    for foot in ("l_foot", "r_foot"):
        pts, texts, radii = [], [], []
        for c in ref.links[foot].findall("collision"):
            sph = c.find("geometry/sphere")
            if sph is None:
                raise ValueError(f"{foot}: non-sphere collision in the reference")
            o = c.find("origin")
            xyz = norm_text(o.get("xyz") if o is not None else None)
            pts.append(np.array(parse_vec(xyz)))
            texts.append(xyz)
            radii.append(sph.get("radius"))
        if len(pts) != 8:
            raise ValueError(f"{foot}: expected 8 contact spheres, got {len(pts)}")
        names = sole_point_names(foot, pts)
        soles[foot] = [SolePoint(nm, t, r) for nm, t, r in zip(names, texts, radii, strict=True)]

    # Transmissions in the reference order, only for revolute joints.
    rev_names = {j.name for j in revolute}
    order = [n for n in ref.transmission_joints if n in rev_names]
    if order != EXPECTED_ACTUATOR_ORDER:
        raise ValueError(f"reference transmission order differs from the expected: {order}")
    if set(order) != rev_names:
        raise ValueError("not every revolute joint has a transmission")

    geometry = make_geometry(revolute, soles)
    return dict(
        revolute=revolute,
        inertials=inertials,
        lumped=lumped,
        frames=frames,
        dropped=dropped,
        soles=soles,
        order=order,
        geometry=geometry,
    )


def link_rotations_at_zero(revolute: list[Joint]) -> dict[str, np.ndarray]:
    """Orientation of each physical link in the pelvis frame at q = 0."""
    R = {"pelvis": np.eye(3)}
    pending = list(revolute)
    while pending:
        rest = []
        for j in pending:
            if j.parent in R:
                R[j.child] = R[j.parent] @ j.origin.R
            else:
                rest.append(j)
        if len(rest) == len(pending):
            raise ValueError("joint tree is not connected to the pelvis")
        pending = rest
    return R


def make_geometry(revolute: list[Joint], soles) -> dict[str, dict[str, list[Shape]]]:
    geo = {
        n: {"visual": list(g["visual"]), "collision": list(g["collision"])}
        for n, g in GEOMETRY.items()
    }
    # Foot boxes from the contact-point extent: bottom face exactly on the sole plane.
    for foot in ("r_foot",):
        pts = np.array([parse_vec(s.xyz_text) for s in soles[foot]])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        z = lo[2]
        if not np.isclose(z, hi[2]):
            raise ValueError(f"{foot}: sole points are not coplanar in z")
        geo[foot]["visual"] += [
            box_span(f"{foot}_base", (lo[0], lo[1], z), (hi[0], hi[1], z + 0.02), BK),
            box_span(
                f"{foot}_upper",
                (lo[0] + 0.01, lo[1] + 0.008, z + 0.02),
                (hi[0] - 0.025, hi[1] - 0.008, z + 0.045),
                DG,
            ),
        ]
    # Mirror the right side to the left: S = R_L^T M R_R with M the y-reflection.
    R0 = link_rotations_at_zero(revolute)
    M = np.diag([1.0, -1.0, 1.0])
    for rname in [n for n in GEOMETRY if n.startswith("r_")]:
        lname = "l_" + rname[2:]
        S = R0[lname].T @ M @ R0[rname]
        S[np.abs(S) < 1e-12] = 0.0
        geo[lname] = {
            role: [s.mirrored(S, "l_" + s.name[2:]) for s in shapes]
            for role, shapes in geo[rname].items()
        }
        # The left foot box must span the left contact points (the reference's y
        # values are not exactly mirrored), so rebuild it from the left points.
        if lname == "l_foot":
            pts = np.array([parse_vec(s.xyz_text) for s in soles[lname]])
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            z = lo[2]
            keep = [
                s for s in geo[lname]["visual"] if s.name not in ("l_foot_base", "l_foot_upper")
            ]
            geo[lname]["visual"] = keep + [
                box_span("l_foot_base", (lo[0], lo[1], z), (hi[0], hi[1], z + 0.02), BK),
                box_span(
                    "l_foot_upper",
                    (lo[0] + 0.01, lo[1] + 0.008, z + 0.02),
                    (hi[0] - 0.025, hi[1] - 0.008, z + 0.045),
                    DG,
                ),
            ]
    missing = set(LINK_ORDER) - set(geo)
    if missing:
        raise ValueError(f"no geometry defined for {sorted(missing)}")
    return geo


# --------------------------------------------------------------------------
# Writing.
# --------------------------------------------------------------------------


def shape_xml(s: Shape) -> str:
    d = [fmt_geo(x) for x in s.dims]
    if s.kind == "box":
        return f'<box size="{" ".join(d)}"/>'
    if s.kind == "cylinder":
        return f'<cylinder radius="{d[0]}" length="{d[1]}"/>'
    if s.kind == "capsule":
        return f'<drake:capsule radius="{d[0]}" length="{d[1]}"/>'
    if s.kind == "sphere":
        return f'<sphere radius="{d[0]}"/>'
    raise ValueError(s.kind)


def clean_R(R: np.ndarray) -> np.ndarray:
    R = R.copy()
    R[np.abs(R) < 1e-12] = 0.0
    return R


def origin_xml(p, R) -> str:
    return f'<origin xyz="{fmt_geo_vec(p)}" rpy="{fmt_geo_vec(R_to_rpy(clean_R(R)))}"/>'


def write_urdf(model, reference_path: Path) -> str:
    out: list[str] = []
    w = out.append
    inertials, lumped, frames = model["inertials"], model["lumped"], model["frames"]
    total = sum(i.mass for i in inertials.values())

    w('<?xml version="1.0"?>')
    w("<!--")
    w("  Atlas v5 humanoid for Drake: the atlas_drake project's model.")
    w("")
    w("  GENERATED FILE - do not edit by hand. Regenerate it with the script")
    w(f"  tools/make_atlas_urdf.py from {reference_path.name} (the script's docstring")
    w("  gives the command line).")
    w("")
    w("  Kinematic and inertial data (joints, limits, damping, link inertials, frames,")
    w("  foot contact points, actuator order) are taken from Drake's")
    w("  atlas_minimal_contact.urdf, Copyright 2012-2022 Robot Locomotion Group @ CSAIL,")
    w("  BSD-3-Clause (see ../LICENSE). All geometry (visual and body collision shapes)")
    w("  is the atlas_drake project's own.")
    w("")
    w("  Floating base: the pelvis has no joint to the world (Drake makes it free).")
    w(f"  30 revolute joints, 31 links, total mass {total:.9g} kg; no fixed joints.")
    w("")
    w("  Sensor links of the reference that carry mass were lumped (exact composite:")
    w("  mass sum, combined COM, parallel-axis inertia through the fixed-joint chain)")
    w("  into the physical link they are welded to:")
    for n in LINK_ORDER:
        if lumped[n]:
            w(f"    {n} ({read_mass_text(model, n)} kg) <-")
            for s, m in lumped[n]:
                w(f"        {s} ({m:g} kg)")
            w(f"      = {inertials[n].mass:.9g} kg")
    w("  Every sensor link (massive or massless) is kept as a <frame> on its link,")
    w("  except the identity spindle-calibration placeholders, which were dropped:")
    w("    " + " ".join(model["dropped"][:6]))
    w("    " + " ".join(model["dropped"][6:]))
    w("")
    w("  Collision geometry and naming rule:")
    w("    * Sole contact points (the reference's, radius 0, on the sole plane")
    w("      z = -0.07645 of the foot frame), 8 per foot, named")
    w("      {l,r}_foot_sole_{heel,rear,front,toe}_{inner,outer}")
    w("      (x = -0.0876, -0.0008, 0.086, 0.1728; outer = away from the midline).")
    w("    * Body shapes, named <link>_collision or <link>_<part>_collision, on")
    w("      pelvis, utorso, head, {l,r}_scap, {l,r}_uarm, {l,r}_larm, {l,r}_hand,")
    w("      {l,r}_uleg (thighs), {l,r}_lleg (shins; they end 8+ cm above the ankle).")
    w("    A robot geometry whose name does not start with l_foot_sole_ / r_foot_sole_")
    w("    touching the ground is a body (fall) contact. (Drake's SceneGraph scopes the")
    w("    names by model instance, e.g. atlas::l_foot_sole_heel_outer: compare the part")
    w("    after the last '::'.)")
    w("    All links with collision geometry are in the collision filter group")
    w("    atlas_body, which ignores itself: the robot never collides with itself,")
    w("    only with the environment.")
    w("-->")
    w('<robot name="atlas" xmlns:drake="http://drake.mit.edu">')
    w("")
    for name, rgba in MATERIALS.items():
        w(f'  <material name="{name}"><color rgba="{fmt_vec(rgba)}"/></material>')
    w("")

    geo = model["geometry"]
    for n in LINK_ORDER:
        inert = inertials[n]
        w(f'  <link name="{n}">')
        w("    <inertial>")
        if not lumped[n]:
            w(f'      <origin xyz="{inert.origin_xyz}" rpy="{inert.origin_rpy}"/>')
            w(f'      <mass value="{inert.mass_text}"/>')
            a = inert.inertia_attrs
            w(
                "      <inertia "
                + " ".join(f'{k}="{a[k]}"' for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
                + "/>"
            )
        else:
            w(f"      <!-- composite of {n} and {len(lumped[n])} sensor links (see header) -->")
            w(f'      <origin xyz="{fmt_vec(inert.com)}" rpy="0 0 0"/>')
            w(f'      <mass value="{fmt(inert.mass)}"/>')
            J = inert.I_com
            w(
                f'      <inertia ixx="{fmt(J[0, 0])}" ixy="{fmt(J[0, 1])}" ixz="{fmt(J[0, 2])}"'
                f' iyy="{fmt(J[1, 1])}" iyz="{fmt(J[1, 2])}" izz="{fmt(J[2, 2])}"/>'
            )
        w("    </inertial>")
        for s in geo[n]["visual"]:
            w(f'    <visual name="{s.name}">')
            w(f"      {origin_xml(s.p, s.R)}")
            w(f"      <geometry>{shape_xml(s)}</geometry>")
            w(f'      <material name="{s.material}"/>')
            w("    </visual>")
        for s in geo[n]["collision"]:
            w(f'    <collision name="{s.name}">')
            w(f"      {origin_xml(s.p, s.R)}")
            w(f"      <geometry>{shape_xml(s)}</geometry>")
            w("    </collision>")
        if n in model["soles"]:
            for sp in model["soles"][n]:
                w(f'    <collision name="{sp.name}">')
                w(f'      <origin xyz="{sp.xyz_text}" rpy="0 0 0"/>')
                w(f'      <geometry><sphere radius="{sp.radius_text}"/></geometry>')
                w("    </collision>")
        w("  </link>")
    w("")

    for j in model["revolute"]:
        e = j.elem
        axis = norm_text(e.find("axis").get("xyz"), "1 0 0")
        lim = e.find("limit").attrib
        dyn = e.find("dynamics")
        w(f'  <joint name="{j.name}" type="revolute">')
        w(f'    <parent link="{j.parent}"/>')
        w(f'    <child link="{j.child}"/>')
        w(f'    <origin xyz="{j.origin.xyz()}" rpy="{j.origin.rpy()}"/>')
        w(f'    <axis xyz="{axis}"/>')
        w(
            f'    <limit lower="{lim["lower"]}" upper="{lim["upper"]}" effort="{lim["effort"]}"'
            f' velocity="{lim["velocity"]}"/>'
        )
        if dyn is not None:
            w(
                f'    <dynamics damping="{dyn.get("damping", "0")}"'
                f' friction="{dyn.get("friction", "0")}"/>'
            )
        w("  </joint>")
    w("")

    w("  <!-- Named frames: sensor links of the reference and its own frames. -->")
    for f in frames:
        w(f"  <!-- {f.note} -->")
        w(f'  <frame name="{f.name}" link="{f.link}" xyz="{f.pose.xyz()}" rpy="{f.pose.rpy()}"/>')
    w("")

    w("  <!-- One transmission per revolute joint; this order is Drake's actuator order. -->")
    for jn in model["order"]:
        w(f'  <transmission name="{jn}_trans" type="SimpleTransmission">')
        w(f'    <joint name="{jn}"/>')
        w(f'    <actuator name="{jn}_motor"/>')
        w("    <mechanicalReduction>1</mechanicalReduction>")
        w("  </transmission>")
    w("")

    members = [n for n in LINK_ORDER if geo[n]["collision"] or n in model["soles"]]
    w("  <!-- The robot does not collide with itself, only with its environment. -->")
    w('  <drake:collision_filter_group name="atlas_body">')
    for n in members:
        w(f'    <drake:member link="{n}"/>')
    w('    <drake:ignored_collision_filter_group name="atlas_body"/>')
    w("  </drake:collision_filter_group>")
    w("</robot>")
    return "\n".join(out) + "\n"


def read_mass_text(model, link: str) -> str:
    return model["reference_mass_text"][link]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--reference", type=Path, required=True, help="path to Drake's atlas_minimal_contact.urdf"
    )
    ap.add_argument("--out", type=Path, required=True, help="URDF to write")
    args = ap.parse_args(argv)

    ref = read_reference(args.reference)
    model = build(ref)
    model["reference_mass_text"] = {
        n: ref.links[n].find("inertial/mass").get("value") for n in LINK_ORDER
    }
    text = write_urdf(model, args.reference)
    ET.fromstring(text)  # well-formed XML (e.g. no "--" inside comments)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    total = sum(i.mass for i in model["inertials"].values())
    print(
        f"wrote {args.out}: {len(LINK_ORDER)} links, {len(model['revolute'])} joints, "
        f"{len(model['frames'])} frames, total mass {total:.9g} kg",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Falls: which contacts count as one, and the fall test (``system.fall_monitor`` ends a
simulation on a fall)."""

from pydrake.multibody.plant import MultibodyPlant

from atlas_drake.robot.contact import SIDES
from atlas_drake.robot.model import AtlasModel
from atlas_drake.safety.config import SafetyConfig
from atlas_drake.safety.status import FallReason

#: Prefixes (of the part of a geometry name after the last "::") of the sole contact
#: points: the only robot geometries allowed to touch the ground.
SOLE_GEOMETRY_PREFIXES = ("l_foot_sole_", "r_foot_sole_")


def non_sole_geometry_ids(plant: MultibodyPlant, scene_graph, model: AtlasModel) -> set:
    """GeometryIds of Atlas's collision geometries whose name (after the last "::")
    does not start with a ``SOLE_GEOMETRY_PREFIXES`` entry: the body shapes."""
    inspector = scene_graph.model_inspector()
    out = set()
    for body_index in plant.GetBodyIndices(model.instance):
        for gid in plant.GetCollisionGeometriesForBody(plant.get_body(body_index)):
            name = inspector.GetName(gid).split("::")[-1]
            if not name.startswith(SOLE_GEOMETRY_PREFIXES):
                out.add(gid)
    return out


def non_foot_geometry_ids(plant: MultibodyPlant, model: AtlasModel) -> set:
    """Collision geometries of every Atlas body except the two feet."""
    feet = {model.foot(plant, s).index() for s in SIDES}
    out = set()
    for body_index in plant.GetBodyIndices(model.instance):
        if body_index not in feet:
            out.update(plant.GetCollisionGeometriesForBody(plant.get_body(body_index)))
    return out


def body_touches(contact_results, body_id_values: set) -> bool:
    """True when a contact pair of ``contact_results`` involves one of the geometries
    whose ``GeometryId.get_value()`` is in ``body_id_values`` (ints hash in C, where a
    set of GeometryIds calls back into the bindings for each lookup)."""
    for i in range(contact_results.num_point_pair_contacts()):
        pair = contact_results.point_pair_contact_info(i).point_pair()
        if pair.id_A.get_value() in body_id_values or pair.id_B.get_value() in body_id_values:
            return True
    for i in range(contact_results.num_hydroelastic_contacts()):
        surface = contact_results.hydroelastic_contact_info(i).contact_surface()
        if (
            surface.id_M().get_value() in body_id_values
            or surface.id_N().get_value() in body_id_values
        ):
            return True
    return False


def fall_reason(pelvis_z: float, margin: float, body_contact, config: SafetyConfig) -> FallReason:
    """The first fall test that fails, in order: pelvis low, CoM outside, body contact.

    ``pelvis_z``: pelvis origin height [m]; ``margin``: signed distance of the CoM to
    the support polygon's edge [m]; ``body_contact``: a callable telling whether a
    body geometry touches the ground (called only when the other two pass).
    """
    if pelvis_z < config.fall_pelvis_height:
        return FallReason.PELVIS_LOW
    if margin < -config.fall_com_outside_distance:
        return FallReason.COM_OUTSIDE
    if config.check_body_contact and body_contact():
        return FallReason.BODY_CONTACT
    return FallReason.NONE


def fall_message(reason: int, config: SafetyConfig) -> str:
    """A one-line description of a FallReason with the threshold that was crossed."""
    return {
        FallReason.PELVIS_LOW: f"pelvis below {config.fall_pelvis_height:.2f} m",
        FallReason.COM_OUTSIDE: (
            f"CoM more than {config.fall_com_outside_distance:.3f} m outside the support polygon"
        ),
        FallReason.BODY_CONTACT: "a body part other than a sole touches the ground",
    }.get(int(reason), "unknown")

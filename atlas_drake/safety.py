"""Support-polygon safety: the geometry of static stability and ``SupportPolygonSafety``.

THESIS.md section 4: the robot is statically stable while the ground projection of its
centre of mass (CoM) lies inside the support polygon (one sole in single support, the
convex hull of both in double support). Before a command is sent, forward kinematics of
the *desired* joint angles predicts the future CoM; a command whose predicted CoM leaves
the allowed region is refused.

Geometry (pure numpy, no Drake types beyond ``RigidTransform`` inputs). Polygons are
``(k, 2)`` arrays of ground-plane (x, y) vertices in the world frame W [m],
counter-clockwise seen from above:

- :func:`sole_polygon` the 4 ground-projected corners of one sole's contact rectangle;
- :func:`support_polygon` the convex hull of several sole polygons;
- :func:`signed_distance` / :func:`nearest_edge_point` the distance of a point to the
  polygon's edge, positive inside, negative outside;
- the **penalty band**: the strip of width ``band_width`` along the *inside* of the
  polygon's edge, ``0 <= signed_distance < band_width``. :func:`in_penalty` is true in
  the band *or beyond the edge* (``signed_distance < band_width``): every CoM position
  the planner must not reach. Its inner boundary is the polygon shrunk by
  ``band_width``; :func:`nearest_band_point` is the point of that boundary nearest to a
  safe CoM and :func:`penalty_direction` the vector to it (zero in penalty);
- the **goal region**: the disc of radius ``goal_tolerance`` around a goal point
  (:func:`goal_point`: the centre of the goal sole, or the midpoint of the two sole
  centres), :func:`in_goal_region`.

The LeafSystem :class:`SupportPolygonSafety` vets the planner's proposed joint targets
at ``SafetyConfig.update_period`` and detects falls; :func:`fall_monitor` turns a fall
into a clean end of the simulation (``EventStatus.ReachedTermination``).

Notation (Drake's monogram): W world, P pelvis frame, S a sole frame (origin So at the
centre of the sole's contact rectangle, see ``robot.SoleGeometry``); ``X_WS`` the pose
of S in W, ``p_WCm`` the CoM's position in W.
"""

from enum import IntEnum

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.systems.framework import EventStatus, LeafSystem

from atlas_drake.control import STANCE_SIDES, SupportMode
from atlas_drake.robot import SIDES, SOLE, AtlasModel
from atlas_drake.scenario import SafetyConfig

#: Prefixes (of the part of a geometry name after the last "::") of the sole contact
#: points: the only robot geometries allowed to touch the ground.
SOLE_GEOMETRY_PREFIXES = ("l_foot_sole_", "r_foot_sole_")


# ---------------------------------------------------------------------------- geometry
# Polygons here have at most a handful of vertices: plain Python loops over the edges
# are several times faster than numpy's per-call overhead (this runs at 100 Hz).
_CORNERS_S_XY = SOLE.corners_S()[:, :2].copy()  # z = 0 in S


def polygon_area(polygon: np.ndarray) -> float:
    """Signed area of a polygon [m^2]: positive when counter-clockwise."""
    pts = np.asarray(polygon, dtype=float).tolist()
    s = 0.0
    for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1], strict=True):
        s += x0 * y1 - x1 * y0
    return 0.5 * s


def sole_polygon(X_WS: RigidTransform) -> np.ndarray:
    """(4, 2) ground projection of a sole's contact rectangle, counter-clockwise.

    ``X_WS`` is the pose of the sole frame S (origin at the rectangle's centre) in W;
    the corners are ``SOLE.corners_S()`` (heel-right, toe-right, toe-left, heel-left),
    mapped to W and dropped onto the ground (z discarded).
    """
    R = X_WS.rotation().matrix()[:2, :2]
    corners = _CORNERS_S_XY @ R.T + X_WS.translation()[:2]
    # A foot upside down (det < 0 seen from above) would list its corners clockwise.
    return corners if R[0, 0] * R[1, 1] - R[0, 1] * R[1, 0] >= 0.0 else corners[::-1].copy()


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def convex_hull(points: np.ndarray) -> np.ndarray:
    """(k, 2) convex hull of (n, 2) points, counter-clockwise (Andrew's monotone chain).

    Starts at the lowest-x (then lowest-y) point. Collinear points on the hull's edges
    are dropped; fewer than 3 distinct points give the distinct points themselves.
    """
    pts = sorted(set(map(tuple, np.asarray(points, dtype=float).tolist())))
    if len(pts) <= 2:
        return np.array(pts, dtype=float).reshape(-1, 2)
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0.0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0.0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def support_polygon(sole_polygons: list) -> np.ndarray:
    """(k, 2) support polygon: the convex hull of the stance soles' polygons, CCW."""
    return convex_hull(np.vstack(sole_polygons))


def _nearest(pts: list, px: float, py: float) -> tuple:
    """(signed distance, nearest edge point x, y) of (px, py) for a CCW convex polygon
    given as a list of [x, y]; a polygon of fewer than 3 vertices has no inside."""
    best, bx, by = np.inf, px, py
    inside = len(pts) >= 3
    for (ax, ay), (cx, cy) in zip(pts, pts[1:] + pts[:1], strict=True):
        ex, ey = cx - ax, cy - ay
        wx, wy = px - ax, py - ay
        if ex * wy - ey * wx < 0.0:
            inside = False
        ee = ex * ex + ey * ey
        t = 0.0 if ee == 0.0 else min(max((wx * ex + wy * ey) / ee, 0.0), 1.0)
        qx, qy = ax + t * ex, ay + t * ey
        d2 = (px - qx) ** 2 + (py - qy) ** 2
        if d2 < best:
            best, bx, by = d2, qx, qy
    d = float(np.sqrt(best))
    return (d if inside else -d), bx, by


def _point(p) -> tuple:
    return float(p[0]), float(p[1])


def contains(polygon: np.ndarray, p) -> bool:
    """True when p (xy) lies inside or on a counter-clockwise convex polygon (k >= 3)."""
    pts = np.asarray(polygon, dtype=float).tolist()
    if len(pts) < 3:
        return False
    px, py = _point(p)
    for (ax, ay), (cx, cy) in zip(pts, pts[1:] + pts[:1], strict=True):
        if (cx - ax) * (py - ay) - (cy - ay) * (px - ax) < 0.0:
            return False
    return True


def signed_distance(polygon: np.ndarray, p) -> float:
    """Signed distance [m] of the point p (xy) to a CCW convex polygon's edge.

    Positive inside (the distance to the nearest edge), zero on the edge, negative
    outside (minus the distance to the polygon).
    """
    return _nearest(np.asarray(polygon, dtype=float).tolist(), *_point(p))[0]


def nearest_edge_point(polygon: np.ndarray, p) -> np.ndarray:
    """(2,) the point of the polygon's edge nearest to p (xy)."""
    _, qx, qy = _nearest(np.asarray(polygon, dtype=float).tolist(), *_point(p))
    return np.array([qx, qy])


def in_penalty(polygon: np.ndarray, p, band_width: float) -> bool:
    """True when p is in the penalty band or beyond the edge: signed distance < band_width."""
    return signed_distance(polygon, p) < band_width


def _band_direction(sd: float, qx: float, qy: float, px: float, py: float, band: float):
    """(dx, dy) from p to the nearest band point, given p's signed distance sd and
    nearest edge point q; zero in penalty."""
    if sd < band or sd == 0.0:
        return 0.0, 0.0
    s = (sd - band) / sd
    return s * (qx - px), s * (qy - py)


def nearest_band_point(polygon: np.ndarray, p, band_width: float) -> np.ndarray:
    """(2,) the nearest point of the penalty band to p (xy); p itself when in penalty.

    For p safely inside (signed distance d >= band_width) this is the point of the
    band's inner boundary (the polygon shrunk by band_width) nearest to p: p moved by
    ``d - band_width`` toward its nearest edge point. (For a convex polygon the nearest
    point of the shrunk polygon's boundary lies on the offset line of the nearest edge.)
    """
    px, py = _point(p)
    sd, qx, qy = _nearest(np.asarray(polygon, dtype=float).tolist(), px, py)
    dx, dy = _band_direction(sd, qx, qy, px, py, band_width)
    return np.array([px + dx, py + dy])


def penalty_direction(polygon: np.ndarray, p, band_width: float) -> np.ndarray:
    """(2,) vector from p to the nearest point of the penalty band [m]; zero in penalty.

    The planner's compass state "direction to the nearest penalty".
    """
    px, py = _point(p)
    sd, qx, qy = _nearest(np.asarray(polygon, dtype=float).tolist(), px, py)
    return np.array(_band_direction(sd, qx, qy, px, py, band_width))


def goal_point(sole_centres: dict, goal: str) -> np.ndarray:
    """(2,) the CoM goal on the ground: a sole's centre, or the midpoint of both.

    ``sole_centres``: side -> position of So in W (xy or xyz); ``goal``: "left",
    "right" or "both".
    """
    if goal == "both":
        return 0.5 * (np.asarray(sole_centres["left"])[:2] + np.asarray(sole_centres["right"])[:2])
    return np.asarray(sole_centres[goal], dtype=float)[:2].copy()


def in_goal_region(goal: np.ndarray, p, goal_tolerance: float) -> bool:
    """True when p (xy) lies within ``goal_tolerance`` of the goal point (a disc)."""
    d = np.asarray(p, dtype=float)[:2] - np.asarray(goal, dtype=float)[:2]
    return bool(np.hypot(d[0], d[1]) <= goal_tolerance)


def stance_sides(mode) -> tuple:
    """The stance sides of a support mode; any mode but LEFT / RIGHT counts as DOUBLE."""
    mode = int(mode)
    if mode in (SupportMode.LEFT, SupportMode.RIGHT):
        return STANCE_SIDES[SupportMode(mode)]
    return STANCE_SIDES[SupportMode.DOUBLE]


def support_polygon_of(plant: MultibodyPlant, plant_context, model: AtlasModel, mode) -> np.ndarray:
    """(k, 2) the support polygon of a support mode in a plant context (feet as they are)."""
    return support_polygon(
        [
            sole_polygon(model.sole_frame(plant, s).CalcPoseInWorld(plant_context))
            for s in stance_sides(mode)
        ]
    )


# ------------------------------------------------------------------------ the system
class FallReason(IntEnum):
    """Why the robot counts as fallen; the value of ``safety_status[fall_reason]``."""

    NONE = 0
    PELVIS_LOW = 1  # the pelvis origin is below fall_pelvis_height
    COM_OUTSIDE = 2  # the CoM is outside the polygon by more than fall_com_outside_distance
    BODY_CONTACT = 3  # a robot geometry other than a sole point touches the ground


#: Entries of the ``safety_status`` output (see ``SupportPolygonSafety``).
SAFETY_STATUS_NAMES = (
    "com_x",  # measured CoM ground projection p_WCm x [m]
    "com_y",  # measured CoM ground projection p_WCm y [m]
    "predicted_com_x",  # CoM projection predicted by FK of the proposed targets, x [m]
    "predicted_com_y",  # same, y [m]
    "margin",  # signed distance of the measured CoM to the support polygon's edge [m]
    "predicted_margin",  # signed distance of the predicted CoM to that edge [m]
    "vetoed",  # 1 when this update refused the proposal (the last approval is held)
    "in_penalty",  # 1 when the measured CoM is in the penalty band or beyond the edge
    "fallen",  # 1 once a fall is detected (latched)
    "fall_reason",  # a FallReason value (the first one detected; 0 while standing)
    "pelvis_z",  # measured height of the pelvis origin [m]
    "polygon_vertices",  # number of vertices of the support polygon [-]
    "support_mode",  # the SupportMode value the update used [-]
    "penalty_dx",  # nearest point of the penalty band minus the measured CoM, x [m]
    "penalty_dy",  # same, y [m] (both zero in penalty)
    "veto_count",  # number of vetoes since the start [-]
)
_S = {name: i for i, name in enumerate(SAFETY_STATUS_NAMES)}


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


def _non_foot_geometry_ids(plant: MultibodyPlant, model: AtlasModel) -> set:
    """Collision geometries of every Atlas body except the two feet."""
    feet = {model.foot(plant, s).index() for s in SIDES}
    out = set()
    for body_index in plant.GetBodyIndices(model.instance):
        if body_index not in feet:
            out.update(plant.GetCollisionGeometriesForBody(plant.get_body(body_index)))
    return out


class SupportPolygonSafety(LeafSystem):
    """Vetoes joint targets whose predicted CoM leaves the support polygon; detects falls.

    Input ports:
    - ``estimated_state`` (nq + nv = 73): plant positions and velocities
      [m, rad, m/s, rad/s].
    - ``support_mode`` (1): a ``SupportMode`` value (0 both feet, 1 left, 2 right);
      which soles make the support polygon. Any other value counts as double support.
    - ``proposed_joint_targets`` (60): the planner's q_d then v_d of the 30 actuated
      joints in actuator order (``AtlasModel.joint_names``) [rad, rad/s].
    - ``contact_results`` (abstract ``ContactResults``): the plant's contacts, for the
      body-contact fall check; when unconnected that check is skipped.

    Output ports (both from the discrete state: no direct feedthrough, so the
    planner -> safety -> planner loop has no algebraic loop):
    - ``approved_joint_targets`` (60): q_d, v_d in actuator order [rad, rad/s], the last
      approved proposal. On a veto, q_d of the last approval is held with v_d = 0 (a
      held posture does not move).
    - ``safety_status`` (16): ``SAFETY_STATUS_NAMES``: measured and predicted CoM
      projections p_WCm (x, y) [m], their signed distances to the support polygon's
      edge (margin, predicted margin) [m], the flags vetoed, in_penalty, fallen (0/1),
      fall_reason (``FallReason``), pelvis height [m], polygon vertex count, support
      mode used, the vector from the CoM to the nearest penalty-band point [m] (zero
      in penalty) and the veto count.

    Each update (periodic at ``config.update_period``, once at initialization, and on
    demand through ``CalcForcedDiscreteVariableUpdate``, which tests use):

    1. Measured: FK of the estimated positions gives the stance soles' poses X_WS, the
       support polygon, the CoM projection, its margin and the pelvis height.
    2. Predicted: FK of the proposed joint positions gives, in the pelvis frame P, the
       CoM p_PCm and each sole's pose X_PS. The floating base is placed so the stance
       sole stays where it measures now: ``X_WP = X_WS_measured * X_PS^-1`` and
       ``p_WCm_pred = X_WP p_PCm``. In double support each sole gives a prediction and
       the two are blended by the feet's load shares (the controller's share rule: where
       the measured CoM lies on the segment from the right sole centre (0) to the left
       one (1)); for a proposal that keeps both soles where they are (a consistent closed
       chain) the two predictions coincide.
    3. Veto: the proposal is approved when its predicted margin is at least
       ``penalty_band_width``. Otherwise it is vetoed, *except* (to avoid a deadlock
       once the measured CoM is already in the band or outside) when the measured margin
       is below the band width and the predicted margin exceeds the measured margin: a
       proposal that moves the CoM inward is approved.
    4. Fall (latched): pelvis origin below ``fall_pelvis_height``; the measured CoM
       beyond the polygon by more than ``fall_com_outside_distance`` (margin below minus
       that distance); or a contact pair between a body geometry (see
       ``non_sole_geometry_ids``) and anything. A fall vetoes nothing by itself; a
       Simulator monitor (:func:`fall_monitor`) ends the run.

    Before the first update (a context not yet initialized by a Simulator) the outputs
    are zeros. The initialization update starts from the measured joint posture (zero
    velocity) as the "last approved" targets, so an unsafe first proposal holds the
    posture the robot is in.

    ``body_geometry_ids``: the GeometryIds whose ground contact is a fall; by default
    every collision geometry of an Atlas body other than the feet. Pass
    ``non_sole_geometry_ids(plant, scene_graph, model)`` to decide by geometry name.
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        model: AtlasModel,
        config: SafetyConfig | None = None,
        body_geometry_ids: set | None = None,
    ):
        super().__init__()
        self._config = config = (config or SafetyConfig()).validate()
        self._plant = plant
        self._model = model
        self._context = plant.CreateDefaultContext()
        self._soles = {s: model.sole_frame(plant, s) for s in SIDES}
        self._pelvis = model.pelvis(plant)
        self._instances = [model.instance]
        self._nq = plant.num_positions()
        self._qi = model.q_index
        self._n = n = len(model.joint_names)
        self._band = config.penalty_band_width
        self._body_ids = (
            _non_foot_geometry_ids(plant, model)
            if body_geometry_ids is None
            else set(body_geometry_ids)
        )
        # Positions with the pelvis at the world origin (P = W): FK of the proposal.
        plant.SetFreeBodyPose(self._context, self._pelvis, RigidTransform())
        self._q_base = plant.GetPositions(self._context).copy()

        nx = plant.num_positions() + plant.num_velocities()
        self._state_port = self.DeclareVectorInputPort(name="estimated_state", size=nx)
        self._mode_port = self.DeclareVectorInputPort(name="support_mode", size=1)
        self._proposal_port = self.DeclareVectorInputPort(name="proposed_joint_targets", size=2 * n)
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults())
        )
        self._approved_index = self.DeclareDiscreteState(2 * n)
        self._status_index = self.DeclareDiscreteState(len(SAFETY_STATUS_NAMES))
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=config.update_period, offset_sec=0.0, update=self._update
        )
        self.DeclareInitializationDiscreteUpdateEvent(update=self._initialize)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        self.DeclareStateOutputPort("approved_joint_targets", self._approved_index)
        self.DeclareStateOutputPort("safety_status", self._status_index)

    @property
    def config(self) -> SafetyConfig:
        return self._config

    @property
    def status_index(self):
        """The discrete-state group index of the status vector."""
        return self._status_index

    # -------------------------------------------------------------- public helpers
    def support_polygon_now(self, context) -> np.ndarray:
        """(k, 2) the support polygon of this system's inputs in ``context``."""
        x = self._state_port.Eval(context)
        self._plant.SetPositions(self._context, x[: self._nq])
        mode = self._mode_port.Eval(context)[0]
        return support_polygon_of(self._plant, self._context, self._model, mode)

    def status(self, context) -> dict:
        """name -> value of the status vector in this system's ``context``."""
        v = context.get_discrete_state(self._status_index).get_value()
        return dict(zip(SAFETY_STATUS_NAMES, v.tolist(), strict=True))

    def fall_message(self, reason: int) -> str:
        """A one-line description of a FallReason with the threshold that was crossed."""
        c = self._config
        return {
            FallReason.PELVIS_LOW: f"pelvis below {c.fall_pelvis_height:.2f} m",
            FallReason.COM_OUTSIDE: (
                f"CoM more than {c.fall_com_outside_distance:.3f} m outside the support polygon"
            ),
            FallReason.BODY_CONTACT: "a body part other than a sole touches the ground",
        }.get(int(reason), "unknown")

    # -------------------------------------------------------------------- updates
    def _initialize(self, context, discrete_state):
        x = self._state_port.Eval(context)
        held = np.zeros(2 * self._n)
        held[: self._n] = x[self._qi]
        return self._compute(context, held, discrete_state)

    def _update(self, context, discrete_state):
        last = context.get_discrete_state(self._approved_index).get_value()
        return self._compute(context, last, discrete_state)

    def _compute(self, context, last_approved, discrete_state):
        plant, ctx, band, c = self._plant, self._context, self._band, self._config
        x = self._state_port.Eval(context)
        mode = int(self._mode_port.Eval(context)[0])
        if mode not in (SupportMode.LEFT, SupportMode.RIGHT):
            mode = int(SupportMode.DOUBLE)
        stance = STANCE_SIDES[SupportMode(mode)]
        proposal = self._proposal_port.Eval(context)
        old = context.get_discrete_state(self._status_index).get_value()

        # 1. Measured.
        plant.SetPositions(ctx, x[: self._nq])
        X_WS = {s: self._soles[s].CalcPoseInWorld(ctx) for s in stance}
        polygon = support_polygon([sole_polygon(X_WS[s]) for s in stance])
        pts = polygon.tolist()
        com = plant.CalcCenterOfMassPositionInWorld(ctx, self._instances)
        pelvis_z = plant.EvalBodyPoseInWorld(ctx, self._pelvis).translation()[2]
        margin, qx, qy = _nearest(pts, com[0], com[1])
        weights = self._anchor_weights(X_WS, com)

        # 2. Predicted: FK of the proposal with P = W, then each stance sole anchored:
        # p_WCm = X_WS * X_PS^-1 * p_PCm.
        q = self._q_base
        q[self._qi] = proposal[: self._n]
        plant.SetPositions(ctx, q)
        p_PCm = plant.CalcCenterOfMassPositionInWorld(ctx, self._instances)
        predicted = np.zeros(3)
        for s, w in weights.items():
            if w > 0.0:
                X_PS = self._soles[s].CalcPoseInWorld(ctx)
                p_SCm = X_PS.rotation().matrix().T @ (p_PCm - X_PS.translation())
                predicted += w * (X_WS[s].rotation().matrix() @ p_SCm + X_WS[s].translation())
        predicted_margin = _nearest(pts, predicted[0], predicted[1])[0]

        # 3. Veto.
        approve = predicted_margin >= band or (margin < band and predicted_margin > margin + 1e-9)
        approved = discrete_state.get_mutable_vector(self._approved_index)
        if approve:
            approved.SetFromVector(proposal)
        else:
            held = np.zeros(2 * self._n)
            held[: self._n] = last_approved[: self._n]
            approved.SetFromVector(held)

        # 4. Fall (latched).
        reason = int(old[_S["fall_reason"]])
        if reason == FallReason.NONE:
            if pelvis_z < c.fall_pelvis_height:
                reason = FallReason.PELVIS_LOW
            elif margin < -c.fall_com_outside_distance:
                reason = FallReason.COM_OUTSIDE
            elif c.check_body_contact and self._body_touches(context):
                reason = FallReason.BODY_CONTACT

        vetoed = 0.0 if approve else 1.0
        # In the order of SAFETY_STATUS_NAMES.
        status = (
            com[0],
            com[1],
            predicted[0],
            predicted[1],
            margin,
            predicted_margin,
            vetoed,
            1.0 if margin < band else 0.0,
            0.0 if reason == FallReason.NONE else 1.0,
            float(reason),
            pelvis_z,
            float(len(pts)),
            float(mode),
            *_band_direction(margin, qx, qy, com[0], com[1], band),
            old[_S["veto_count"]] + vetoed,
        )
        discrete_state.get_mutable_vector(self._status_index).SetFromVector(np.array(status))
        return EventStatus.Succeeded()

    @staticmethod
    def _anchor_weights(X_WS: dict, com: np.ndarray) -> dict:
        """side -> weight of the prediction anchored at that sole (they sum to 1)."""
        if len(X_WS) == 1:
            return {s: 1.0 for s in X_WS}
        pl, pr = X_WS["left"].translation(), X_WS["right"].translation()
        dx, dy = pl[0] - pr[0], pl[1] - pr[1]
        t = ((com[0] - pr[0]) * dx + (com[1] - pr[1]) * dy) / (dx * dx + dy * dy)
        t = min(max(t, 0.0), 1.0)
        return {"left": t, "right": 1.0 - t}

    def _body_touches(self, context) -> bool:
        """True when a contact pair involves one of the body (non-sole) geometries."""
        if not self._contact_port.HasValue(context):
            return False
        results = self._contact_port.Eval(context)
        ids = self._body_ids
        for i in range(results.num_point_pair_contacts()):
            pair = results.point_pair_contact_info(i).point_pair()
            if pair.id_A in ids or pair.id_B in ids:
                return True
        for i in range(results.num_hydroelastic_contacts()):
            surface = results.hydroelastic_contact_info(i).contact_surface()
            if surface.id_M() in ids or surface.id_N() in ids:
                return True
        return False


def fall_monitor(diagram, safety: SupportPolygonSafety):
    """A Simulator monitor: ``simulator.set_monitor(fall_monitor(diagram, safety))``.

    Returns a callable ``(root_context) -> EventStatus`` that reports
    ``EventStatus.ReachedTermination(diagram, "fell: <reason>")`` once the safety
    system's status says fallen, and ``EventStatus.DidNothing()`` otherwise.
    ``Simulator.AdvanceTo`` then returns early (status ``kReachedTerminationCondition``)
    and the loggers keep the traces up to that instant.
    """
    fallen, reason = _S["fallen"], _S["fall_reason"]
    index = safety.status_index

    def monitor(root_context):
        context = safety.GetMyContextFromRoot(root_context)
        status = context.get_discrete_state(index).get_value()
        if status[fallen] > 0.5:
            return EventStatus.ReachedTermination(
                diagram, f"fell: {safety.fall_message(int(status[reason]))}"
            )
        return EventStatus.DidNothing()

    return monitor

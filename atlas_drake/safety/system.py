"""SupportPolygonSafety: the LeafSystem that vets the planner's proposals and detects falls.

Before a command is sent, forward kinematics of the *desired* joint angles predicts the
future CoM; a command whose predicted CoM would enter the penalty band is refused (the
thesis' safety layer). The geometry is ``safety.polygon``, the fall tests
``safety.falls``; :func:`fall_monitor` turns a fall into a clean end of the simulation.

Notation (Drake's monogram): W world, P pelvis frame, S a sole frame (origin So at the
centre of the sole's contact rectangle); ``X_WS`` the pose of S in W, ``p_WCm`` the
CoM's position in W.
"""

import numpy as np
from pydrake.common.containers import namedview
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.systems.framework import EventStatus

from atlas_drake.robot.contact import SIDES, left_load_share, normalize_mode, stance_sides
from atlas_drake.robot.cycle import PLANNING, event_offset
from atlas_drake.robot.model import AtlasModel, level_anchor
from atlas_drake.robot.systems import NoWitnessLeafSystem
from atlas_drake.safety.config import SafetyConfig
from atlas_drake.safety.falls import body_touches, fall_message, fall_reason, non_foot_geometry_ids
from atlas_drake.safety.polygon import (
    approves,
    band_direction,
    nearest,
    sole_polygon,
    support_polygon,
)
from atlas_drake.safety.status import SAFETY_STATUS_NAMES, FallReason

#: The ``safety_status`` vector by name: ``SafetyStatus(vector).margin``.
SafetyStatus = namedview("SafetyStatus", SAFETY_STATUS_NAMES)


def support_polygon_of(plant: MultibodyPlant, plant_context, model: AtlasModel, mode) -> np.ndarray:
    """(k, 2) the support polygon of a support mode in a plant context (feet as they are)."""
    return support_polygon(
        [
            sole_polygon(model.sole_frame(plant, s).CalcPoseInWorld(plant_context))
            for s in stance_sides(mode)
        ]
    )


class SupportPolygonSafety(NoWitnessLeafSystem):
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
    - ``safety_status`` (16): ``SAFETY_STATUS_NAMES`` (read by name with ``SafetyStatus``):
      measured and predicted CoM projections p_WCm (x, y) [m], their signed distances
      to the support polygon's edge (margin, predicted margin) [m], the flags vetoed,
      in_penalty, fallen (0/1), fall_reason (``FallReason``), pelvis height [m],
      polygon vertex count, support mode used, the vector from the CoM to the nearest
      penalty-band point [m] (zero in penalty) and the veto count.

    Each update (periodic at ``config.update_period``, once at initialization, and on
    demand through ``CalcForcedDiscreteVariableUpdate``, which tests use):

    1. Measured: FK of the estimated positions gives the stance soles' poses X_WS, the
       support polygon, the CoM projection, its margin and the pelvis height.
    2. Predicted: FK of the proposed joint positions gives, in the pelvis frame P, the
       CoM p_PCm and each sole's pose X_PS. The floating base is placed so the stance
       sole stays where it measures now, made level (flat, its heading kept):
       ``X_WP = level(X_WS_measured) * X_PS^-1`` and
       ``p_WCm_pred = X_WP p_PCm``. In double support each sole gives a prediction and
       the two are blended by the feet's load shares (the controller's share rule: where
       the measured CoM lies on the segment from the right sole centre (0) to the left
       one (1)); for a proposal that keeps both soles where they are (a consistent closed
       chain) with both soles level, the two predictions coincide.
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
    ``safety.falls.non_sole_geometry_ids(plant, scene_graph, model)`` to decide by geometry name.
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
        self._context = plant.CreateDefaultContext()  # scratch: set from the input each use
        self._soles = {s: model.sole_frame(plant, s) for s in SIDES}
        self._pelvis = model.pelvis(plant)
        self._instances = [model.instance]
        self._nq = plant.num_positions()
        self._qi = model.q_index
        self._n = n = len(model.joint_names)
        self._band = config.penalty_band_width
        ids = (
            non_foot_geometry_ids(plant, model) if body_geometry_ids is None else body_geometry_ids
        )
        self._body_ids = {i.get_value() for i in ids}  # as body_touches takes them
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
        self.DeclarePeriodicDiscreteUpdateEvent(  # the PLANNING phase (robot.cycle)
            period_sec=config.update_period,
            offset_sec=event_offset(config.update_period, plant.time_step(), PLANNING),
            update=self._update,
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
        return fall_message(reason, self._config)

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
        x = self._state_port.Eval(context)
        mode = normalize_mode(self._mode_port.Eval(context)[0])
        stance = stance_sides(mode)
        proposal = self._proposal_port.Eval(context)
        old = SafetyStatus(context.get_discrete_state(self._status_index).get_value())
        band = self._band

        X_WS, pts, com, pelvis_z = self._measure(x, stance)
        margin, qx, qy = nearest(pts, com[0], com[1])
        predicted = self._predict(proposal, X_WS, com)
        predicted_margin = nearest(pts, predicted[0], predicted[1])[0]

        approve = approves(margin, predicted_margin, band)
        approved = discrete_state.get_mutable_vector(self._approved_index)
        if approve:
            approved.SetFromVector(proposal)
        else:  # hold q_d of the last approval, at rest
            held = np.zeros(2 * self._n)
            held[: self._n] = last_approved[: self._n]
            approved.SetFromVector(held)

        reason = int(old.fall_reason)  # latched: the first reason found stays
        if reason == FallReason.NONE:
            reason = fall_reason(
                pelvis_z, margin, lambda: self._body_touches(context), self._config
            )

        vetoed = 0.0 if approve else 1.0
        status = [  # in SAFETY_STATUS_NAMES order (a list: cheaper than namedview writes)
            com[0],
            com[1],
            predicted[0],
            predicted[1],
            margin,
            predicted_margin,
            vetoed,
            1.0 if margin < band else 0.0,  # in_penalty
            0.0 if reason == FallReason.NONE else 1.0,  # fallen
            float(reason),
            pelvis_z,
            float(len(pts)),  # polygon_vertices
            float(mode),
            *band_direction(margin, qx, qy, com[0], com[1], band),  # penalty_dx, _dy
            old.veto_count + vetoed,
        ]
        discrete_state.get_mutable_vector(self._status_index).SetFromVector(status)
        return EventStatus.Succeeded()

    def _measure(self, x: np.ndarray, stance) -> tuple:
        """FK of the estimated positions: (X_WS of the stance soles, the support
        polygon's vertices as a list, p_WCm (3), the pelvis origin's height [m])."""
        plant, ctx = self._plant, self._context
        plant.SetPositions(ctx, x[: self._nq])
        X_WS = {s: self._soles[s].CalcPoseInWorld(ctx) for s in stance}
        polygon = support_polygon([sole_polygon(X_WS[s]) for s in stance])
        com = plant.CalcCenterOfMassPositionInWorld(ctx, self._instances)
        pelvis_z = plant.EvalBodyPoseInWorld(ctx, self._pelvis).translation()[2]
        return X_WS, polygon.tolist(), com, pelvis_z

    def _predict(self, proposal: np.ndarray, X_WS: dict, com: np.ndarray) -> np.ndarray:
        """p_WCm (3) predicted for the proposal: FK with P = W, then each stance sole
        anchored where it measures, made level (``level_pose``, as the controller's
        references), ``p_WCm = level(X_WS) * X_PS^-1 * p_PCm``, the anchors blended by
        load share (double support)."""
        plant, ctx = self._plant, self._context
        weights = _anchor_weights(X_WS, com)
        q = self._q_base
        q[self._qi] = proposal[: self._n]
        plant.SetPositions(ctx, q)
        p_PCm = plant.CalcCenterOfMassPositionInWorld(ctx, self._instances)
        predicted = np.zeros(3)
        for s, w in weights.items():
            if w > 0.0:
                X_PS, X = self._soles[s].CalcPoseInWorld(ctx), X_WS[s]
                R_PS, p_PS = X_PS.rotation().matrix(), X_PS.translation()
                R_WP, p_WP = level_anchor(X.rotation().matrix(), X.translation(), R_PS, p_PS)
                predicted += w * (R_WP @ p_PCm + p_WP)
        return predicted

    def _body_touches(self, context) -> bool:
        """True when a contact pair involves one of the body (non-sole) geometries."""
        if not self._contact_port.HasValue(context):
            return False
        return body_touches(self._contact_port.Eval(context), self._body_ids)


def _anchor_weights(X_WS: dict, com: np.ndarray) -> dict:
    """side -> weight of the prediction anchored at that sole (they sum to 1)."""
    if len(X_WS) == 1:
        return {s: 1.0 for s in X_WS}
    t = left_load_share(X_WS["left"].translation(), X_WS["right"].translation(), com)
    return {"left": t, "right": 1.0 - t}


def fall_monitor(diagram, safety):
    """A Simulator monitor: ``simulator.set_monitor(fall_monitor(diagram, safety))``.

    ``safety`` is the diagram's ``SupportPolygonSafety``. Returns a callable
    ``(root_context) -> EventStatus`` that reports
    ``EventStatus.ReachedTermination(diagram, "fell: <reason>")`` once the safety
    system's status says fallen, and ``EventStatus.DidNothing()`` otherwise.
    ``Simulator.AdvanceTo`` then returns early (status ``kReachedTerminationCondition``)
    and the loggers keep the traces up to that instant.
    """
    index = safety.status_index
    # The Simulator calls a monitor at every step: read the one entry, no named view.
    fallen = SAFETY_STATUS_NAMES.index("fallen")

    def monitor(root_context):
        status = safety.GetMyContextFromRoot(root_context).get_discrete_state(index).get_value()
        if status[fallen] > 0.5:
            reason = int(SafetyStatus(status).fall_reason)
            return EventStatus.ReachedTermination(
                diagram, f"fell: {fall_message(reason, safety.config)}"
            )
        return EventStatus.DidNothing()

    return monitor

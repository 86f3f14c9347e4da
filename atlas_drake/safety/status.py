"""The safety system's status vector and fall reasons, by name (free of Drake)."""

from enum import IntEnum


class FallReason(IntEnum):
    """Why the robot counts as fallen; the value of ``safety_status.fall_reason``."""

    NONE = 0
    PELVIS_LOW = 1  # the pelvis origin is below fall_pelvis_height
    COM_OUTSIDE = 2  # the CoM is outside the polygon by more than fall_com_outside_distance
    BODY_CONTACT = 3  # a robot geometry other than a sole point touches the ground


#: Entries of the ``safety_status`` output (see ``safety.system.SupportPolygonSafety``).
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

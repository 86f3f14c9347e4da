"""The acceleration layer of computed torque: joint PD made consistent with the stance soles.

1. Desired joint accelerations ``a* = q''_d + Kd (v_d - v) + Kp (q_d - q)``, with the
   gains of ``ControllerConfig.gains`` per joint group (the swing leg has its own).
2. The full acceleration v' (base included) closest to a* (least squares over the
   joints) that keeps every stance sole still: ``J_S v' + J'_S v = 0``. In single
   support the base acceleration follows from the 6x6 sole Jacobian; in double
   support the closed chain through the pelvis also corrects the leg joints.

``reproject`` moves an acceleration the contacts cannot give to the nearest one they
can (used when the force distribution leaves a residual).

The linear algebra follows the BLAS calling convention of ``control.wrench``.
"""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from scipy.linalg.blas import dgemm, dgemv
from scipy.linalg.lapack import dgesv, dposv

from atlas_drake.control.config import ControllerConfig
from atlas_drake.control.wrench import ContactSolution
from atlas_drake.robot.contact import SupportMode
from atlas_drake.robot.model import AtlasModel

_kV = JacobianWrtVariable.kV
_ZERO3 = np.zeros(3)


def joint_gains_by_mode(model: AtlasModel, config: ControllerConfig) -> dict:
    """support mode value (-1 for none) -> [Kp Kd] (30, 60), actuator order; in single
    support the swing leg gets the ``swing_leg`` gains."""
    swing = {SupportMode.DOUBLE: None, SupportMode.LEFT: "right", SupportMode.RIGHT: "left"}
    gains = {}
    for mode, side in swing.items():
        kp, kd = model.gain_vector(config.gains, side)
        gains[int(mode)] = np.hstack([np.diag(kp), np.diag(kd)])
    gains[-1] = gains[int(SupportMode.DOUBLE)]
    return gains


class ConsistentAcceleration:
    """v' from joint PD and the stance constraints (see the module docstring)."""

    def __init__(self, plant: MultibodyPlant, model: AtlasModel, config: ControllerConfig):
        self._plant = plant
        self._world = plant.world_frame()
        nv, nq, n = plant.num_velocities(), plant.num_positions(), len(model.joint_names)
        vi = model.v_index
        self._vdot = np.zeros(nv)
        self._vdot_base, self._vdot_joints = self._vdot[:6], self._vdot[6:]  # views
        # P (nv - 6, n) maps actuator order to v's joint order.
        P = np.zeros((nv - 6, n), order="F")
        P[vi - 6, np.arange(n)] = 1.0
        self._P = P
        # Per support mode, for the tick, in v's joint order: P a* = Gd [q_d; v_d] - Gx x,
        # with Gd = P [Kp Kd] and Gx the same columns placed at the joints' q and v in x.
        qv_in_x = np.concatenate([model.q_index, nq + vi])
        self._gd_by_mode, self._gx_by_mode = {}, {}
        for mode, gains in joint_gains_by_mode(model, config).items():
            self._gd_by_mode[mode] = np.asfortranarray(P @ gains)
            self._gx_by_mode[mode] = gx = np.zeros((nv - 6, nq + nv), order="F")
            gx[:, qv_in_x] = self._gd_by_mode[mode]

    def accelerations(self, ctx, x, desired, accel, mode, Js, frames) -> np.ndarray:
        """v' (nv): joints as close to a* as the stance constraints allow.

        ``ctx``: the plant context at x; ``desired``: [q_d; v_d] (60); ``accel``: q''_d
        (30) or None; ``Js``: the stance soles' Jacobians J_V_WS_S (6, nv) and ``frames``
        their frames, in SIDES order.

        Double support: the left sole must not accelerate relative to the right
        sole, ``J_rel v' + J'_rel v = 0``; J_rel has no base columns, so this is a
        constraint ``A v'_j = b`` on the joints alone, met by the least-squares
        (minimum-norm) correction of a_star. Then the base acceleration keeps the
        (last) stance sole still in the world: a 6x6 solve.
        """
        plant = self._plant
        # The Drake calls first, those of a kind back to back (cheaper than interleaved).
        bias = plant.CalcBiasSpatialAcceleration
        if len(frames) == 2:
            left, right = frames
            A = plant.CalcJacobianSpatialVelocity(ctx, _kV, left, _ZERO3, right, left)[:, 6:]
            r = bias(ctx, _kV, left, _ZERO3, right, left).get_coeffs()  # J'_rel v
        if frames:
            last = frames[-1]
            rhs = bias(ctx, _kV, last, _ZERO3, self._world, last).get_coeffs()  # J'_S v

        # a* = P [Kp Kd] ([q_d; v_d] - [q; v]) (+ P q''_d), in the joint rows of v'.
        vj = self._vdot_joints
        dgemv(1.0, self._gd_by_mode[mode], desired, 0.0, vj, 0, 1, 0, 1, 0, 1)
        dgemv(-1.0, self._gx_by_mode[mode], x, 1.0, vj, 0, 1, 0, 1, 0, 1)
        if accel is not None:
            dgemv(1.0, self._P, accel, 1.0, vj, 0, 1, 0, 1, 0, 1)
        if not frames:
            self._vdot_base[:] = 0.0
            return self._vdot
        if len(frames) == 2:
            r = dgemv(1.0, A, vj, 1.0, r, 0, 1, 0, 1, 0, 1)  # A a* + J'_rel v
            y = dposv(dgemm(1.0, A, A, 0.0, None, 0, 1, 0), r, 0, 1, 1)[1]  # (A A^T)^-1 r
            dgemv(-1.0, A, y, 1.0, vj, 0, 1, 0, 1, 1, 1)  # vj -= A^T y
        J1 = Js[-1]
        rhs = dgemv(-1.0, J1[:, 6:], vj, -1.0, rhs, 0, 1, 0, 1, 0, 1)  # -(J'_S v + J_S,j vj)
        self._vdot_base[:] = dgesv(J1[:, :6], rhs, 0, 1)[2]
        return self._vdot

    def reproject(self, ctx, tau, Js, sol: ContactSolution) -> np.ndarray:
        """tau_id for the accelerations closest to the planned ones that the feasible
        contact wrench can give: ``dv = argmin |dv|`` with ``J_S dv = 0`` (soles stay
        still) and ``M_b dv = G beta - tau_b`` (base rows met by the contacts); the
        inverse dynamics is linear in v', so ``tau' = tau + M dv``."""
        M = self._plant.CalcMassMatrix(ctx)
        C = np.vstack([*Js, M[:6]])
        r = np.zeros(C.shape[0])
        r[-6:] = sol.fit_error
        dv = C.T @ dposv(C @ C.T, r)[1]
        sol.solver = 2
        return tau + M @ dv

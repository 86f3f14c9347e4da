"""The whole-body QP's formulation: its cost and constraints from one tick's terms.

Plain numpy (no Drake): the dynamics and the tasks come in as arrays (``QpTerms``), so
a hand-made system can test it. Over x = [beta (k per stance sole); v' (nv)] the QP is

    min  1/2 (sum_tasks w_i |J_i v' + J'_i v - a_i|^2 + w_c |F_W beta / m + g - a_com|^2
              + sum_edges r_e beta_e^2 + w_a |v'|^2)
    s.t. J_S v' + J'_S v = 0                        each stance sole S (6 rows)
         M_b v' + h_b = G_b beta                     floating-base rows (6)
         -tau_max <= M_j v' + h_j - G_j beta <= tau_max   joint rows
         beta >= beta_0

with h = C v - tau_g + D v, G = [J_S^T E ...] the generalized force of unit edge forces
(E: ``control.wrench.friction_pyramid_wrenches``, at So in S) and F_W = [R_WS E_f ...]
their force in W (E_f: E's force rows): the CoM task is Newton's law
``m a_com = F_W beta + m g``, which needs neither the CoM Jacobian's bias nor v'. The
edge weights r_e of a foot are ``force_weight / (share + share_floor)`` with the foot's
load share: the far foot unloads before it lifts. The torques are the joint rows,
``M_j v' + h_j - G_j beta``.

Reduced form (``QpFormulation.reduced``, the controller's). v' enters only the
acceleration tasks (``1/2 v'^T H_v v' - g^T v'``) and the equalities ``C v' = d0 + D beta``
(D beta: the base wrench of the edge forces), so the best v' for a given beta is affine
in it, by the Schur complement ``S = C H_v^-1 C^T``: ``v' = v0 + V beta``. Substituted,
the QP is over beta alone, with the bounds beta >= beta_0 and the torque rows. (Exact,
except that the torque limits then bound beta with v' following it rather than v' and
beta jointly: a smaller feasible set, never an infeasible torque.) ``full`` gives the
QP over [beta; v'] as written above.

Spatial vectors are ``[rotational; translational]``; v starts with the floating base's
6 velocities.
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg.lapack import dposv, dpotrf, dtrtrs

from atlas_drake.control.qp_solver import INF, Qp

_EYE6 = np.eye(6)


def rotation_error(R: np.ndarray) -> np.ndarray:
    """The rotation vector (axis times angle, (3,)) of a rotation matrix R: log(R)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    c = min(max(0.5 * (r00 + r11 + r22 - 1.0), -1.0), 1.0)
    vx, vy, vz = r21 - r12, r02 - r20, r10 - r01
    angle = math.acos(c)
    s = math.sin(angle)
    if s < 1e-6:
        if c > 0.0:  # near identity: log(R) = vee(R - R^T) / 2
            return np.array([0.5 * vx, 0.5 * vy, 0.5 * vz])
        # Near pi: the axis from the diagonal (a rare, large error).
        axis = np.sqrt(np.maximum((np.array([r00, r11, r22]) + 1.0) / 2.0, 0.0))
        axis = axis * np.where(np.array([vx, vy, vz]) >= 0.0, 1.0, -1.0)
        return angle * axis / max(float(np.linalg.norm(axis)), 1e-12)
    k = 0.5 * angle / s
    return np.array([k * vx, k * vy, k * vz])


@dataclass(slots=True)
class AccelerationTask:
    """The cost ``1/2 w |J v' + J' v - a|^2`` of a commanded acceleration a.

    Either ``J`` (m, nv) is given, or ``rows`` (a slice or index array of v): then J
    selects those entries of v' (a diagonal task: the pelvis' angular acceleration, the
    joint posture). ``bias`` is J' v (None: zero).
    """

    weight: float
    acceleration: np.ndarray  # a (m,)
    J: np.ndarray | None = None
    bias: np.ndarray | None = None
    rows: slice | np.ndarray | None = None

    def target(self) -> np.ndarray:
        """r = a - J' v: what J v' should be."""
        return self.acceleration if self.bias is None else self.acceleration - self.bias


@dataclass(slots=True)
class QpTerms:
    """The numbers one tick's QP is built from; per stance sole in ``SIDES`` order."""

    M: np.ndarray  # mass matrix (nv, nv)
    h: np.ndarray  # C v - tau_g + D v (nv) [N, N m]
    J_S: tuple  # J_V_WS_S (6, nv): each stance sole's spatial velocity Jacobian, in S
    Jdot_v_S: tuple  # J'_S v (6): each one's bias spatial acceleration, in S
    R_WS: tuple  # each one's orientation R_WS (3, 3)
    shares: tuple  # each one's load share [0, 1] (the edge-force weights)
    a_com: np.ndarray  # commanded CoM acceleration (3) [m/s^2]
    tasks: tuple  # AccelerationTask, accumulated in this order


@dataclass(slots=True)
class ReducedQp:
    """The reduced QP (over beta) of some terms, and the maps from its solution."""

    qp: Qp  # H, f; beta >= beta_0, then the joint torque rows A beta in bounds
    terms: QpTerms
    v0: np.ndarray  # v' = v0 + V beta
    V: np.ndarray
    tau0: np.ndarray  # joint torques (v order) tau0 + qp.A beta [N m]
    G: np.ndarray  # (nv, nb): generalized force of unit edge forces
    F_W: np.ndarray  # (3, nb): their force in W


class QpFormulation:
    """Builds the whole-body QP (module docstring) from ``QpTerms``.

    Constants: ``E`` (6, k) the edge wrenches of a sole at So in S; the robot's
    ``mass`` [kg] and ``gravity`` (3) [m/s^2]; ``limits_v`` (nv - 6) the joint torque
    limits in v's joint order [N m]; ``beta_floor`` the least edge force [N]; the
    weights of the CoM task, of the edge forces and of v' (``control.config.
    WholeBodyQpConfig``'s com_weight, force_weight, share_floor, acceleration_weight).
    """

    def __init__(
        self,
        E: np.ndarray,
        mass: float,
        gravity: np.ndarray,
        limits_v: np.ndarray,
        beta_floor: float,
        com_weight: float,
        force_weight: float,
        share_floor: float,
        acceleration_weight: float,
    ):
        self.E = E
        self.k = E.shape[1]
        self.mass, self.gravity = mass, gravity
        self.limits_v, self.beta_floor = limits_v, beta_floor
        self.com_weight, self.force_weight = com_weight, force_weight
        self.share_floor, self.acceleration_weight = share_floor, acceleration_weight
        self._arrays = {}  # n -> _constants(n)

    # ------------------------------------------------------------------ forms
    def reduced(self, terms: QpTerms) -> ReducedQp:
        """The QP over beta alone (v' eliminated): what the controller solves."""
        M, h = terms.M, terms.h
        Hv, g = self._acceleration_cost(terms)
        C, d0, G = self._equalities(terms)
        mc, G_b = C.shape[0], G[:6]
        # Best v' given beta (min 1/2 v'^T H_v v' - g^T v' s.t. C v' = d0 + D beta), by
        # the Schur complement S = C H_v^-1 C^T: with lam0 = S^-1 (C H_v^-1 g - d0),
        # v' = v0 + V beta, v0 = H_v^-1 (g - C^T lam0), V = H_v^-1 C^T S^-1[:, base] G_b;
        # substituted, the cost is 1/2 beta^T G_b^T S^-1[base, base] G_b beta
        # - lam0[base]^T G_b beta + const.
        U, info = dpotrf(Hv, 0, 1)  # H_v = U^T U (upper; the lower triangle zeroed)
        if info != 0:
            raise ValueError(f"the acceleration tasks' Hessian is not positive definite ({info})")
        Y = dtrtrs(U, C.T, 0, 1)[0]  # U^-T C^T
        y_g = dtrtrs(U, g, 0, 1)[0]  # U^-T g
        S = Y.T @ Y
        rhs = np.zeros((mc, 7), order="F")  # [C H_v^-1 g - d0, E_base]
        rhs[mc - 6 :, 1:] = _EYE6
        rhs[:, 0] = Y.T @ y_g - d0
        T = dposv(S, rhs, 0, 0, 0)[1]
        lam0, Sb = T[:, 0], T[:, 1:]
        v0 = dtrtrs(U, y_g - Y @ lam0, 0, 0)[0]
        V = dtrtrs(U, Y, 0, 0)[0] @ (Sb @ G_b)  # H_v^-1 C^T S^-1[:, base] G_b
        H = G_b.T @ (Sb[mc - 6 :] @ G_b)
        f = -(G_b.T @ lam0[mc - 6 :])
        F_W = self._force_cost(terms, H, f)
        # Torque rows: tau_j = M_j v' + h_j - G_j beta = tau0 + A beta.
        tau0 = M[6:] @ v0 + h[6:]
        A = M[6:] @ V - G[6:]
        upper_b, lower_b = self._constants(H.shape[0])[:2]
        upper = np.concatenate([upper_b, self.limits_v - tau0])
        lower = np.concatenate([lower_b, -self.limits_v - tau0])
        return ReducedQp(Qp(H, f, A, lower, upper), terms, v0, V, tau0, G, F_W)

    def full(self, terms: QpTerms) -> Qp:
        """The QP over x = [beta; v'] with its equalities (module docstring)."""
        M, h = terms.M, terms.h
        Hv, g = self._acceleration_cost(terms)
        C, d0, G = self._equalities(terms)
        nb, nv, mc = G.shape[1], M.shape[0], C.shape[0]
        Hb, fb = np.zeros((nb, nb)), np.zeros(nb)
        self._force_cost(terms, Hb, fb)
        H = np.zeros((nb + nv, nb + nv))
        H[:nb, :nb], H[nb:, nb:] = Hb, Hv
        A = np.zeros((mc + nv - 6, nb + nv))
        A[:mc, nb:] = C
        A[mc - 6 : mc, :nb] = -G[:6]  # M_b v' - G_b beta = -h_b
        A[mc:, :nb], A[mc:, nb:] = -G[6:], M[6:]
        upper_b, lower_b = self._constants(nb)[:2]
        upper = np.concatenate([upper_b, d0, self.limits_v - h[6:]])
        lower = np.concatenate([lower_b, d0, -self.limits_v - h[6:]])
        equality = np.zeros(len(upper), dtype=bool)
        equality[nb : nb + mc] = True
        return Qp(H, np.concatenate([fb, -g]), A, lower, upper, equality)

    def outcome(self, rqp: ReducedQp, beta: np.ndarray) -> tuple:
        """(v', joint torques in v order, base residual ``M_b v' + h_b - G_b beta`` (6),
        CoM residual ``F_W beta / m + g - a_com`` (3)) of a solution beta."""
        terms = rqp.terms
        vdot = rqp.v0 + rqp.V @ beta
        tau = rqp.tau0 + rqp.qp.A @ beta
        base = terms.M[:6] @ vdot + terms.h[:6] - rqp.G[:6] @ beta
        com = rqp.F_W @ beta / self.mass + self.gravity - terms.a_com
        return vdot, tau, base, com

    # ------------------------------------------------------------------ parts
    def _constants(self, n: int) -> tuple:
        """(INF, beta_floor, acceleration_weight), each as an array of size n, made once
        per n and only read: the bounds of n edge forces, the regularisation of n v'."""
        arrays = self._arrays.get(n)
        if arrays is None:
            values = (INF, self.beta_floor, self.acceleration_weight)
            arrays = self._arrays[n] = tuple(np.full(n, value) for value in values)
        return arrays

    def _acceleration_cost(self, terms: QpTerms) -> tuple:
        """(H_v, g): the acceleration tasks and the regularisation of v' as
        ``1/2 v'^T H_v v' - g^T v'``."""
        nv = terms.M.shape[0]
        Hv, g = None, np.zeros(nv)
        diagonal = self._constants(nv)[2].copy()  # w_a, then the diagonal tasks' weights
        for task in terms.tasks:
            w, r = task.weight, task.target()
            if task.J is None:
                diagonal[task.rows] += w
                g[task.rows] += w * r
            else:
                JtJ = w * (task.J.T @ task.J)
                if Hv is None:
                    Hv = JtJ
                else:
                    Hv += JtJ
                g += w * (task.J.T @ r)
        if Hv is None:
            Hv = np.zeros((nv, nv))
        Hv.reshape(-1)[:: nv + 1] += diagonal
        return Hv, g

    def _equalities(self, terms: QpTerms) -> tuple:
        """(C, d0, G): ``C v' = d0 + D beta``, the stance soles' rows ``J_S v' = -J'_S v``
        then the base rows ``M_b v' = -h_b + G_b beta``; G (nv, nb) = [J_S^T E ...]."""
        C = np.concatenate([*terms.J_S, terms.M[:6]])
        d0 = -np.concatenate([*terms.Jdot_v_S, terms.h[:6]])
        JE = [J.T @ self.E for J in terms.J_S]
        G = JE[0] if len(JE) == 1 else np.concatenate(JE, axis=1)
        return C, d0, G

    def _force_cost(self, terms: QpTerms, H: np.ndarray, f: np.ndarray) -> np.ndarray:
        """Adds the CoM task (Newton's law) and the edge-force regularisation to the
        cost ``1/2 beta^T H beta + f^T beta`` in place; returns F_W (3, nb)."""
        F_W = np.concatenate([R @ self.E[3:] for R in terms.R_WS], axis=1)
        w_m = self.com_weight / self.mass
        H += (w_m / self.mass) * (F_W.T @ F_W)
        f += w_m * (F_W.T @ (self.gravity - terms.a_com))
        diagonal, k = H.reshape(-1)[:: H.shape[0] + 1], self.k
        for i, share in enumerate(terms.shares):
            diagonal[i * k : (i + 1) * k] += self.force_weight / (share + self.share_floor)
        return F_W

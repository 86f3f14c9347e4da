"""Contact wrenches of the stance feet: friction pyramids, the force distribution, checks.

Each stance sole's contact force is a non-negative combination of the edges of a
friction pyramid (coefficient mu) at the 4 corners of its contact rectangle, so every
such force has positive normal force, lies in the friction cone and has its centre of
pressure (CoP) inside the sole. ``WrenchDistributor`` finds the edge weights beta that
give a demanded floating-base wrench; ``foot_feasibility`` and ``diagnostics_vector``
check the wrench the output torques imply.

Frames: W world; S the sole frame of a foot (``robot.contact.SoleGeometry``), origin So
at the centre of the sole's contact rectangle. Spatial vectors are Drake's
``[rotational; translational]``.
"""

import math

import numpy as np
from pydrake.common.containers import namedview
from scipy.linalg.blas import dgemm, dgemv
from scipy.linalg.lapack import dposv
from scipy.optimize import nnls

from atlas_drake.control.config import ControllerConfig
from atlas_drake.robot.contact import SIDES, SOLE

# BLAS/LAPACK calling convention of the controller's tick. Its linear algebra goes
# through scipy's f2py wrappers with positional arguments only (parsing keywords costs
# about 1 us a call on the development machine, as much as a 6x30 product):
#   dgemv(alpha, a, x, beta, y, offx, incx, offy, incy, trans, overwrite_y)
#       = alpha op(a) x + beta y, op(a) = a^T if trans; written into y if overwrite_y
#   dgemm(alpha, a, b, beta, c, trans_a, trans_b, overwrite_c)
#       = alpha op(a) op(b) + beta c (c None: zero); written into c if overwrite_c
#   dposv(a, b, lower, overwrite_a, overwrite_b)[1] = a^-1 b, a SPD (its upper triangle)
#   dgesv(a, b, overwrite_a, overwrite_b)[2] = a^-1 b
# Matrix operands are F-ordered (as Drake returns its Jacobians) so that the wrappers
# copy nothing, and results are written in place only into contiguous buffers.


#: Entries of one foot's block of the ``diagnostics`` output.
FOOT_DIAGNOSTICS = (
    "tau_x",
    "tau_y",
    "tau_z",  # implied contact torque about So, in S [N m]
    "f_x",
    "f_y",
    "f_z",  # implied contact force, in S [N]; f_z is the normal force
    "cop_x",
    "cop_y",  # centre of pressure in S [m] (0 when f_z = 0)
    "cop_margin",  # distance of the CoP inside the sole rectangle's edge [m]
    "friction_ratio",  # |f_xy| / f_z [-]
    "in_stance",  # 1 when this foot is a stance foot this tick
    "feasible",  # 1 when f_z > 0, friction ratio <= mu, CoP margin >= 0 (or not in stance)
)
#: Entries that follow the two foot blocks (left, then right).
GLOBAL_DIAGNOSTICS = (
    "residual",  # |G beta - tau_b|: base wrench the planned motion asks and no contact gives
    "feasible",  # 1 when the wrench the output torques imply is feasible on every stance foot
    "solver",  # 0 closed form, 1 NNLS, 2 NNLS + accelerations re-projected, -1 no stance
    "clamped_joints",  # number of joints whose torque hit the effort limit
)
DIAGNOSTIC_NAMES = tuple(
    [f"{side}_{n}" for side in SIDES for n in FOOT_DIAGNOSTICS] + list(GLOBAL_DIAGNOSTICS)
)
#: The ``diagnostics`` vector by name: ``ControllerDiagnostics(vector).feasible``.
ControllerDiagnostics = namedview("ControllerDiagnostics", DIAGNOSTIC_NAMES)
_NF = len(FOOT_DIAGNOSTICS)


def friction_pyramid_wrenches(mu: float, inset: float = 0.0) -> np.ndarray:
    """E_S (6, 16): spatial forces at So, in S, of unit edge forces at the sole corners.

    Column 4 k + j is the unit vector ``normalize(t_j * mu + n)`` (n = +z, t_j in
    +x, -x, +y, -y) applied at corner k of ``SoleGeometry.corners_S(inset)``: with an
    inset [m] every non-negative combination has its CoP at least that far inside the
    sole's edges.
    """
    tangents = np.array([[1, 0], [-1, 0], [0, 1], [0, -1]], dtype=float)
    columns = []
    for corner in SOLE.corners_S(inset):
        for t in tangents:
            d = np.array([mu * t[0], mu * t[1], 1.0])
            d /= np.linalg.norm(d)
            columns.append(np.concatenate([np.cross(corner, d), d]))
    return np.array(columns).T


def edge_force_floor(min_normal_force: float, mu: float, k: int) -> float:
    """The weight of each of a sole's k pyramid edges (``friction_pyramid_wrenches``)
    that together press it down with ``min_normal_force`` [N]: each edge's normal
    component is 1 / sqrt(1 + mu^2)."""
    return min_normal_force * math.sqrt(1.0 + mu**2) / k


class ContactSolution:
    """What one tick of the controller computed (the controller's cache entry).

    Every array stored here belongs to this solution (none is a controller buffer), so
    the solutions of several contexts stay apart.
    """

    def __init__(self, num_joints: int):
        self.u = np.zeros(num_joints)  # actuation after clamping, actuator order [N m]
        self.u_raw = np.zeros(num_joints)  # before clamping [N m]
        self.stance = ()  # stance sides, in SIDES order
        self.beta = np.zeros(0)  # edge-force weights, stance feet in order [N]
        self.fit_error = np.zeros(6)  # G beta - tau_b when the NNLS was used
        self.solver = -1  # 0 closed form, 1 NNLS, 2 NNLS + re-projection, -1 no stance
        # The closed form's dual solution y; its fit residual is -y. The tick does not
        # need |y|, so ``residual`` computes it only when asked (for the diagnostics).
        self.dual = None
        self._residual = 0.0

    @property
    def residual(self) -> float:
        """|G beta - tau_b| of the planned accelerations [N, N m]."""
        if self.dual is not None:
            return float(np.sqrt(self.dual @ self.dual))
        return self._residual

    @residual.setter
    def residual(self, value: float) -> None:
        self._residual, self.dual = float(value), None

    def wrenches(self, E: np.ndarray) -> dict:
        """F_S per side (6): implied contact wrench at So, in S; zero off stance."""
        k = E.shape[1]
        out = {s: np.zeros(6) for s in SIDES}
        for i, side in enumerate(self.stance):
            out[side] = E @ self.beta[i * k : (i + 1) * k]
        return out


class WrenchDistributor:
    """Edge-force weights beta that give the base rows tau_b of the inverse dynamics.

    Solves ``min |G beta - tau_b|^2 + sum_i r_i beta_i^2, beta >= beta0`` with
    ``r_i = force_regularization / (share_foot + share_floor)``: this is how the 6
    free directions of double support (the internal force between the feet) are
    resolved: every stance foot gets at least ``min_normal_force`` (beta0), and
    beyond that the smallest edge forces, shifted toward the foot that carries the
    CoM (its load share, ``robot.contact.left_load_share``), so a foot unloads
    smoothly before it lifts. The unconstrained minimiser (closed form, a 6x6 solve)
    is used when all its weights are feasible (then it *is* the constrained one);
    otherwise ``scipy.optimize.nnls``.
    """

    def __init__(self, config: ControllerConfig, nv: int):
        self._E = friction_pyramid_wrenches(config.friction_pyramid_mu)
        self._k = k = self._E.shape[1]
        self._E_F = E = np.asfortranarray(self._E)
        # Double support: JET = E2^T [J_l; J_r] = [E^T J_l; E^T J_r] (2 k, nv) is the
        # transposed generalized force of unit edge forces; its first 6 columns are G^T
        # (the edge forces' base wrench). E2 = [E2_l, E2_r] = diag(E, E) (its two row
        # blocks), so JET = E2_l^T J_l + E2_r^T J_r with no stacked copy of J_l and J_r.
        # The result lands in a buffer with fixed views (F order: contiguous columns).
        self._E2_l = np.asfortranarray(np.hstack([E, np.zeros_like(E)]))
        self._E2_r = np.asfortranarray(np.hstack([np.zeros_like(E), E]))
        self._JET2 = np.zeros((2 * k, nv), order="F")
        self._GT2, self._JEjT2 = self._JET2[:, :6], self._JET2[:, 6:]
        self._GR2 = np.zeros((6, 2 * k), order="F")  # G R = [r_l G_l, r_r G_r]
        self._GR2_l, self._GR2_r = self._GR2[:, :k], self._GR2[:, k:]
        self._r_lr = (0.0, 0.0)  # r_i^-1 of the left and of the right foot's edges
        self._zero_JEjT = np.zeros((2 * k, nv - 6), order="F")  # no stance foot
        self._share_floor = config.share_floor
        self._inv_reg = 1.0 / config.force_regularization
        self._r_inv1 = np.full(k, (1.0 + config.share_floor) * self._inv_reg)
        self._f0 = f0 = edge_force_floor(config.min_normal_force, config.friction_pyramid_mu, k)
        self._beta0 = np.full(2 * k, f0)
        self._beta0_1 = self._beta0[:k]
        self._eye6 = np.eye(6)

    @property
    def edge_wrenches(self) -> np.ndarray:
        """E_S (6, 16): ``friction_pyramid_wrenches`` of the configured mu."""
        return self._E

    def distribute(self, tau_b, Js, stance, left_share, sol: ContactSolution) -> np.ndarray:
        """Contact wrenches that give the base rows tau_b (see the module docstring);
        Js: the stance soles' Jacobians J_V_WS_S (6, nv); left_share: the left foot's
        load share (used in double support).

        Fills ``sol`` (stance, beta, residual, solver) and returns the joint columns
        (v order, F-ordered) of ``[E^T J_1; E^T J_2]``: the joint rows of
        sum_feet J_S^T F_S are its transpose times beta.
        """
        sol.stance = stance
        n_feet = len(stance)
        if not n_feet:
            sol.beta = np.zeros(2 * self._k)
            sol.residual, sol.solver = float(np.sqrt(tau_b @ tau_b)), -1
            return self._zero_JEjT
        E = self._E_F
        if n_feet == 2:
            J_l, J_r = Js
            dgemm(1.0, self._E2_l, J_l, 0.0, self._JET2, 1, 0, 1)
            dgemm(1.0, self._E2_r, J_r, 1.0, self._JET2, 1, 0, 1)
            GT, JEjT, GR, beta0 = self._GT2, self._JEjT2, self._GR2, self._beta0
            share = left_share
            r_l = (share + self._share_floor) * self._inv_reg
            r_r = (1.0 - share + self._share_floor) * self._inv_reg
            self._r_lr = r_l, r_r
            # G R = [r_l J_l,b^T E, r_r J_r,b^T E], straight into its column blocks.
            dgemm(r_l, J_l[:, :6], E, 0.0, self._GR2_l, 1, 0, 1)
            dgemm(r_r, J_r[:, :6], E, 0.0, self._GR2_r, 1, 0, 1)
        else:
            (J_s,) = Js
            JET = dgemm(1.0, E, J_s, 0.0, None, 1, 0, 0)
            GT, JEjT, beta0 = JET[:, :6], JET[:, 6:], self._beta0_1
            GR = dgemm(self._r_inv1[0], J_s[:, :6], E, 0.0, None, 1, 0, 0)
        # beta = beta0 + beta', beta' >= 0: beta0 gives each stance foot the minimum
        # normal force, so a foot that stands is always pressed onto the ground.
        tau_fit = dgemv(-1.0, GT, beta0, 1.0, tau_b, 0, 1, 0, 1, 1, 0)  # tau_b - G beta0
        K = dgemm(1.0, GR, GT, 1.0, self._eye6, 0, 0, 0)  # G R G^T + I
        y = dposv(K, tau_fit, 0, 1, 0)[1]  # (tau_fit is kept for the NNLS)
        beta = dgemv(1.0, GR, y, 1.0, beta0, 0, 1, 0, 1, 1, 0)  # beta0 + R G^T y
        # beta' >= 0 is beta >= beta0 = f0 (where a beta' in (-1e-16, 0) N rounds to f0,
        # the NNLS would give beta' = 0 as well). On a list: cheaper than beta.min().
        if min(beta.tolist()) >= self._f0:
            # The unconstrained minimiser is feasible, so it is the solution; its
            # fit residual G beta' - tau_fit equals -y.
            sol.solver, sol.dual = 0, y
        else:
            G, r_inv = GT.T, self._edge_weights(n_feet)
            A = np.vstack([G, np.diag(1.0 / np.sqrt(r_inv))])
            beta = nnls(A, np.concatenate([tau_fit, np.zeros(len(beta))]), maxiter=500)[0]
            sol.fit_error = G @ beta - tau_fit
            sol.solver, sol.residual = 1, float(np.sqrt(sol.fit_error @ sol.fit_error))
            beta += beta0
        sol.beta = beta
        return JEjT

    def _edge_weights(self, n_feet: int) -> np.ndarray:
        """r_i^-1 of each edge of this tick's stance feet (after ``_distribute`` set them)."""
        if n_feet == 1:
            return self._r_inv1
        return np.repeat(self._r_lr, self._k)


def foot_feasibility(F_S: np.ndarray, mu: float) -> tuple[float, float, float, float, bool]:
    """(cop_x, cop_y, cop_margin, friction_ratio, feasible) of a wrench at So in S."""
    fz = F_S[5]
    if fz <= 0.0:
        return 0.0, 0.0, -SOLE.length, np.inf, False
    cop_x, cop_y = -F_S[1] / fz, F_S[0] / fz
    margin = min(0.5 * SOLE.length - abs(cop_x), 0.5 * SOLE.width - abs(cop_y))
    ratio = float(np.hypot(F_S[3], F_S[4]) / fz)
    feasible = margin >= -1e-9 and ratio <= mu + 1e-9
    return cop_x, cop_y, margin, ratio, feasible


def diagnostics_vector(
    sol: ContactSolution, E: np.ndarray, mu: float, tolerance: float, limits: np.ndarray
) -> np.ndarray:
    """The ``diagnostics`` output (DIAGNOSTIC_NAMES) of one solution."""
    out = np.zeros(len(DIAGNOSTIC_NAMES))
    all_ok = bool(sol.stance)
    wrenches = sol.wrenches(E)
    for i, side in enumerate(SIDES):
        block = out[i * _NF : (i + 1) * _NF]
        F = wrenches[side]
        block[:6] = F
        in_stance = side in sol.stance
        cop_x, cop_y, margin, ratio, ok = foot_feasibility(F, mu)
        if in_stance:
            block[6:10] = cop_x, cop_y, margin, ratio
        block[10] = float(in_stance)
        block[11] = float(ok or not in_stance)
        all_ok &= bool(block[11])
    consistent = sol.residual <= tolerance or sol.solver == 2
    out[2 * _NF :] = (
        sol.residual,
        float(all_ok and consistent),
        sol.solver,
        np.count_nonzero(np.abs(sol.u_raw) > limits),
    )
    return out

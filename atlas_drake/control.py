"""ComputedTorqueController: contact-consistent computed torque for floating-base Atlas.

The thesis' law ``tau = M (q''_d + Kd e' + Kp e) + C q' + g - J^T F`` made exact for a
robot that stands on its feet instead of being bolted to the world. Each tick:

1. Desired joint accelerations ``a* = q''_d + Kd (v_d - v) + Kp (q_d - q)``.
2. The full acceleration v' (base included) closest to a* (least squares over the
   joints) that keeps every stance sole still: ``J_S v' + J'_S v = 0``. In single
   support the base acceleration follows from the 6x6 sole Jacobian; in double
   support the closed chain through the pelvis also corrects the leg joints.
3. ``tau_id = M v' + C v - tau_g`` by Drake's recursive inverse dynamics.
4. Contact forces: the 6 unactuated (base) rows of ``tau_id`` must come from the
   ground. Each stance sole's force is a non-negative combination of the edges of a
   friction pyramid (``friction_pyramid_mu``) at the 4 corners of its contact
   rectangle, so every solution has positive normal force, lies in the friction cone
   and has its centre of pressure (CoP) inside the sole. The weights beta solve
   ``min |G beta - tau_b|^2 + sum_i r_i beta_i^2, beta >= 0`` with
   ``r_i = force_regularization / (share_foot + share_floor)``: this is how the 6
   free directions of double support (the internal force between the feet) are
   resolved: every stance foot gets at least ``min_normal_force``, and beyond that
   the smallest edge forces, shifted toward the foot that carries the CoM
   (a foot's share is where the CoM's ground projection lies on the segment between
   the two sole centres), so a foot unloads smoothly before it lifts. The
   unconstrained minimiser (closed form, a 6x6 solve) is used when all its weights are
   non-negative (then it *is* the constrained one); otherwise ``scipy.optimize.nnls``.
5. ``u = (tau_id - sum_feet J_S^T F_S)`` on the actuated rows, clamped to the effort
   limits.

Mode ``pd_gravity`` (the baseline the thesis argues against) applies
``u = diag(M_nominal) (Kp e + Kd e') + gravity compensation``, the gravity torques
being computed with the same contact-force distribution (v' = 0, v = 0); it has no
mass-matrix coupling, no Coriolis terms and no acceleration feedforward.

Frames: W world; S the sole frame of a foot (``robot.SoleGeometry``), origin So at
the centre of the sole's contact rectangle. Spatial vectors are Drake's
``[rotational; translational]``.
"""

from collections import deque
from enum import IntEnum
from time import perf_counter

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer
from scipy.linalg.blas import dgemm, dgemv
from scipy.linalg.lapack import dgesv, dposv
from scipy.optimize import nnls

from atlas_drake.robot import SIDES, SOLE, AtlasModel
from atlas_drake.scenario import ControllerConfig

#: How many tick times ``ComputedTorqueController.tick_times_us`` keeps.
TICK_HISTORY = 200_000


class SupportMode(IntEnum):
    """Which soles are on the ground and constrained; the value of ``support_mode``."""

    DOUBLE = 0
    LEFT = 1  # standing on the left foot only
    RIGHT = 2  # standing on the right foot only


STANCE_SIDES = {
    SupportMode.DOUBLE: ("left", "right"),
    SupportMode.LEFT: ("left",),
    SupportMode.RIGHT: ("right",),
    -1: (),  # no stance foot (a flight phase; only for completeness)
}
_kV = JacobianWrtVariable.kV
_ZERO3 = np.zeros(3)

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
_NF = len(FOOT_DIAGNOSTICS)


def friction_pyramid_wrenches(mu: float) -> np.ndarray:
    """E_S (6, 16): spatial forces at So, in S, of unit edge forces at the sole corners.

    Column 4 k + j is the unit vector ``normalize(t_j * mu + n)`` (n = +z, t_j in
    +x, -x, +y, -y) applied at corner k of ``SoleGeometry.corners_S``.
    """
    tangents = np.array([[1, 0], [-1, 0], [0, 1], [0, -1]], dtype=float)
    columns = []
    for corner in SOLE.corners_S():
        for t in tangents:
            d = np.array([mu * t[0], mu * t[1], 1.0])
            d /= np.linalg.norm(d)
            columns.append(np.concatenate([np.cross(corner, d), d]))
    return np.array(columns).T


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


class ComputedTorqueController(LeafSystem):
    """Computed-torque control of Atlas over its stance feet (see the module docstring).

    Input ports:
    - ``estimated_state`` (nq + nv = 73): plant positions and velocities [m, rad, m/s, rad/s].
    - ``desired_state`` (60): q_d then v_d of the 30 actuated joints, actuator order
      (``AtlasModel.joint_names``) [rad, rad/s].
    - ``desired_acceleration`` (30): q''_d, actuator order [rad/s^2]; zero when
      unconnected.
    - ``support_mode`` (1): a ``SupportMode`` value (0 both feet, 1 left, 2 right).

    Output ports:
    - ``actuation`` (30): joint torques in actuator order [N m], for the plant's
      actuation input.
    - ``diagnostics`` (28): ``DIAGNOSTIC_NAMES``: per foot the implied contact wrench
      at the sole centre in the sole frame, its CoP, margins and feasibility; then the
      fit residual, overall feasibility, solver used and clamp count.
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        model: AtlasModel,
        config: ControllerConfig,
        q_nominal: np.ndarray,
    ):
        super().__init__()
        #: Wall time of each tick (one solve of the cache entry) [us], most recent last.
        self.tick_times_us: deque = deque(maxlen=TICK_HISTORY)
        self._plant = plant
        self._model = model
        self._config = config
        self._context = plant.CreateDefaultContext()
        self._forces = MultibodyForces(plant)
        self._world = plant.world_frame()
        self._sole_frames = {s: model.sole_frame(plant, s) for s in SIDES}
        # The stance sole frames of each support mode, in SIDES order.
        self._stance_frames = {
            int(mode): tuple(self._sole_frames[s] for s in sides)
            for mode, sides in STANCE_SIDES.items()
        }
        self._qi, self._vi = model.q_index, model.v_index
        nv = plant.num_velocities()
        n, nq = len(model.joint_names), plant.num_positions()
        self._n, self._nq = n, nq
        self._qv_in_x = np.concatenate([self._qi, nq + self._vi])
        self._vj_from_actuator = self._vi - 6  # actuator order -> joint rows of v
        self._instances = [model.instance]
        self._vdot = np.zeros(nv)
        self._vdot_base, self._vdot_joints = self._vdot[:6], self._vdot[6:]  # views
        self._base = np.setdiff1d(np.arange(nv), self._vi)
        if len(self._base) != 6 or not np.array_equal(self._base, np.arange(6)):
            raise ValueError("expected the floating base's 6 velocities first in v")
        # P (nv - 6, n) maps actuator order to v's joint order.
        P = np.zeros((nv - 6, n), order="F")
        P[self._vj_from_actuator, np.arange(n)] = 1.0
        self._P = P
        # Per support mode, a* = [Kp Kd] [e; e'] (the swing leg has its own gains), and
        # for the tick, in v's joint order: P a* = Gd [q_d; v_d] - Gx x, with
        # Gd = P [Kp Kd] and Gx the same columns placed at the joints' q and v in x.
        swing = {SupportMode.DOUBLE: None, SupportMode.LEFT: "right", SupportMode.RIGHT: "left"}
        self._gains_by_mode, self._gd_by_mode, self._gx_by_mode = {}, {}, {}
        for mode, side in swing.items():
            kp, kd = model.gain_vector(config.gains, side)
            self._gains_by_mode[int(mode)] = np.hstack([np.diag(kp), np.diag(kd)])
        self._gains_by_mode[-1] = self._gains_by_mode[int(SupportMode.DOUBLE)]
        for mode, gains in self._gains_by_mode.items():
            self._gd_by_mode[mode] = np.asfortranarray(P @ gains)
            self._gx_by_mode[mode] = gx = np.zeros((nv - 6, nq + nv), order="F")
            gx[:, self._qv_in_x] = self._gd_by_mode[mode]
        self._limits = model.effort_limits * config.effort_limit_scale
        self._neg_limits = -self._limits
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
        # Edge weights that put min_normal_force on a foot: the edges' z components
        # are 1 / sqrt(1 + mu^2) each.
        self._f0 = f0 = config.min_normal_force * np.sqrt(1.0 + config.friction_pyramid_mu**2) / k
        self._beta0 = np.full(2 * k, f0)
        self._beta0_1 = self._beta0[:k]
        self._eye6 = np.eye(6)
        self._mu = config.friction_pyramid_mu
        self._tolerance = config.feasibility_tolerance
        self._pd_gravity = config.mode == "pd_gravity"
        # Diagonal of M at the nominal posture, for the pd_gravity baseline.
        plant.SetPositions(self._context, q_nominal)
        self._m_diag = np.diag(plant.CalcMassMatrix(self._context))[self._vi].copy()

        self._state_port = self.DeclareVectorInputPort(name="estimated_state", size=nq + nv)
        self._desired_port = self.DeclareVectorInputPort(name="desired_state", size=2 * n)
        self._accel_port = self.DeclareVectorInputPort(name="desired_acceleration", size=n)
        self._mode_port = self.DeclareVectorInputPort(name="support_mode", size=1)
        self._solution = self.DeclareCacheEntry(
            description="contact-consistent torques",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(ContactSolution(n)), calc=self._calc_solution
            ),
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )
        ticket = {self._solution.ticket()}
        self.DeclareVectorOutputPort(
            "actuation", n, self._calc_actuation, prerequisites_of_calc=ticket
        )
        self.DeclareVectorOutputPort(
            "diagnostics",
            BasicVector(len(DIAGNOSTIC_NAMES)),
            self._calc_diagnostics,
            prerequisites_of_calc=ticket,
        )

    # ------------------------------------------------------------------ solve
    # Cost of a tick: with operands of 6 to 36 entries, the per-call overhead of each
    # numpy operation (2-9 us here, most for ufuncs and reductions) outweighs its
    # arithmetic, so the hot path keeps calls few and cheap: BLAS/LAPACK through scipy's
    # f2py wrappers with positional arguments (the calling convention at the top of
    # the module), fused ``y = alpha op(A) x + beta y`` updates, F-ordered operands and
    # preallocated buffers with fixed views (no hidden copies), ``tolist()`` and Python
    # floats for scalars, and Drake calls made directly rather than through the
    # ``_jacobian``/``_bias`` wrappers.
    def _calc_solution(self, context, value) -> None:
        start = perf_counter()
        self._solve(context, value.get_mutable_value())
        self.tick_times_us.append(1e6 * (perf_counter() - start))

    def _solve(self, context, sol) -> None:
        plant, ctx = self._plant, self._context
        x = self._state_port.Eval(context)
        plant.SetPositionsAndVelocities(ctx, x)
        desired = self._desired_port.Eval(context)
        mode = int(self._mode_port.EvalBasicVector(context).GetAtIndex(0))
        stance, frames = STANCE_SIDES[mode], self._stance_frames[mode]
        # Js: J_V_WS_S (6, nv) of each stance sole.
        jacobian, world = plant.CalcJacobianSpatialVelocity, self._world
        if len(frames) == 2:
            left, right = frames
            Js = (
                jacobian(ctx, _kV, left, _ZERO3, world, left),
                jacobian(ctx, _kV, right, _ZERO3, world, right),
            )
        else:
            Js = tuple(jacobian(ctx, _kV, f, _ZERO3, world, f) for f in frames)

        if self._pd_gravity:
            tau = -plant.CalcGravityGeneralizedForces(ctx)
        else:
            vdot = self._consistent_acceleration(context, x, desired, mode, Js, frames)
            plant.CalcForceElementsContribution(ctx, self._forces)
            tau = plant.CalcInverseDynamics(ctx, vdot, self._forces)

        JEjT = self._distribute(tau[:6], Js, stance, sol)  # joint columns of [E^T J_S]
        if sol.solver == 1 and sol.residual > self._tolerance:
            tau = self._reproject(tau, Js, sol)
        # u = tau_j - sum_feet J_S,j^T F_S (overwriting our tau), in actuator order.
        u = dgemv(-1.0, JEjT, sol.beta, 1.0, tau[6:], 0, 1, 0, 1, 1, 1)[self._vj_from_actuator]
        if self._pd_gravity:
            err = desired - x[self._qv_in_x]  # [e; e'] actuator order
            u += self._m_diag * (self._gains_by_mode[mode] @ err)
        sol.u_raw = u
        np.minimum(np.maximum(u, self._neg_limits), self._limits, out=sol.u)

    def _jacobian(self, frame, frame_A=None) -> np.ndarray:
        """J_V_AS_S (6, nv): spatial velocity Jacobian of So in frame_A (default W), in S.

        (Not on the tick's path, which calls Drake directly.)"""
        return self._plant.CalcJacobianSpatialVelocity(
            self._context, _kV, frame, _ZERO3, frame_A or self._world, frame
        )

    def _bias(self, frame, frame_A=None) -> np.ndarray:
        """J'_S v (6): spatial acceleration bias of So in frame_A (default W), in S.

        (Not on the tick's path, which calls Drake directly.)"""
        return self._plant.CalcBiasSpatialAcceleration(
            self._context, _kV, frame, _ZERO3, frame_A or self._world, frame
        ).get_coeffs()

    def _consistent_acceleration(self, context, x, desired, mode, Js, frames) -> np.ndarray:
        """v' (nv): joints as close to a* as the stance constraints allow; Js: the
        stance soles' Jacobians, frames: their frames.

        Double support: the left sole must not accelerate relative to the right
        sole, ``J_rel v' + J'_rel v = 0``; J_rel has no base columns, so this is a
        constraint ``A v'_j = b`` on the joints alone, met by the least-squares
        (minimum-norm) correction of a_star. Then the base acceleration keeps the
        (last) stance sole still in the world: a 6x6 solve.
        """
        plant, ctx = self._plant, self._context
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
        if self._accel_port.HasValue(context):
            dgemv(1.0, self._P, self._accel_port.Eval(context), 1.0, vj, 0, 1, 0, 1, 0, 1)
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

    def _reproject(self, tau, Js, sol: ContactSolution) -> np.ndarray:
        """tau_id for the accelerations closest to the planned ones that the feasible
        contact wrench can give: ``dv = argmin |dv|`` with ``J_S dv = 0`` (soles stay
        still) and ``M_b dv = G beta - tau_b`` (base rows met by the contacts); the
        inverse dynamics is linear in v', so ``tau' = tau + M dv``."""
        M = self._plant.CalcMassMatrix(self._context)
        C = np.vstack([*Js, M[:6]])
        r = np.zeros(C.shape[0])
        r[-6:] = sol.fit_error
        dv = C.T @ dposv(C @ C.T, r)[1]
        sol.solver = 2
        return tau + M @ dv

    def _distribute(self, tau_b, Js, stance, sol: ContactSolution) -> np.ndarray:
        """Contact wrenches that give the base rows tau_b (see the module docstring);
        Js: the stance soles' Jacobians.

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
            share = self._left_share()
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

    def _left_share(self) -> float:
        """The left foot's load share: where the CoM lies from the right sole centre (0)
        to the left one (1), clipped to [0, 1]."""
        ctx, world = self._context, self._world
        points = self._plant.CalcPointsPositions  # p_WSo (3, 1): cheaper than the pose
        (xl,), (yl,), _ = points(ctx, self._sole_frames["left"], _ZERO3, world).tolist()
        (xr,), (yr,), _ = points(ctx, self._sole_frames["right"], _ZERO3, world).tolist()
        cx, cy, _ = self._plant.CalcCenterOfMassPositionInWorld(ctx, self._instances).tolist()
        dx, dy = xl - xr, yl - yr
        t = ((cx - xr) * dx + (cy - yr) * dy) / (dx * dx + dy * dy)
        return min(max(t, 0.0), 1.0)

    # ---------------------------------------------------------------- outputs
    def _calc_actuation(self, context, output) -> None:
        output.SetFromVector(self._solution.Eval(context).u)

    def _calc_diagnostics(self, context, output) -> None:
        sol = self._solution.Eval(context)
        output.SetFromVector(
            diagnostics_vector(sol, self._E, self._mu, self._tolerance, self._limits)
        )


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

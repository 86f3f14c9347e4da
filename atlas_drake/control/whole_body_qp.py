"""WholeBodyQpController: the LeafSystem of the whole-body QP.

Once a control cycle it reads its ports, asks Drake for the terms of the QP at the
estimated state (mass matrix, bias, the soles' and the torso's Jacobians, poses, CoM),
builds the tasks below, and hands them to ``control.qp_formulation`` (the QP over the
stance soles' edge forces and v') and to a ``control.qp_solver.QpSolver`` (DAQP).

Tasks (desired accelerations are PD laws, gains in ``WholeBodyQpConfig``):
- CoM: ``a_c = kp (p_WCm_d - p_WCm) + kd (v_WCm_d - v_WCm)``;
- pelvis and torso (utorso) orientation: ``alpha = kp log(R_WB_d R_WB^T) + kd (w_d - w)``;
- swing sole (single support): its spatial acceleration in W, PD on the pose X_WS_d;
- joint posture: ``a* = q''_d + kp (q_d - q) + kd (v_d - v)``, weak on purpose: with the
  stance feet fixed a stiff joint PD would make a stiff position controller of the
  whole body that no sole can push for;
- regularisation of the edge forces (by the feet's load shares) and of v'.

The commanded CoM, pelvis and torso orientations and the swing sole's pose come from
the desired joint positions, so this controller needs no port beyond those of
``ComputedTorqueController``: forward kinematics of q_d with the pelvis at the origin,
then the floating base placed so each stance sole is where it measures now, made level
(``robot.model.level_anchor``: its origin and heading, flat on the ground as the plan
has it), ``X_WP_d = level(X_WS) * X_PS_d^-1``, the two anchors blended by the desired
posture's load shares in double support. A sole rolling onto its edge therefore does
not tilt the references with it. Their desired velocities are the task Jacobians times
v_d with the base velocity that keeps the anchor sole still, at the measured
configuration.

The controller solves once per ``WholeBodyQpConfig.solve_period`` in its
``robot.cycle.CONTROL`` phase (after the cycle's estimate and the planner's decision),
and at initialization. The torques are its discrete state, held between solves (a
zero-order hold), so no Python runs for the plant steps in between. A failed solve
holds the previous torques and is counted.

Frames (Drake's monogram notation): W world, P pelvis, T utorso, S a sole frame (origin
So at the centre of the sole's contact rectangle), Cm the CoM. Spatial vectors are
``[rotational; translational]``.
"""

import math
from collections import deque
from dataclasses import dataclass
from functools import cache
from time import perf_counter

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import BasicVector, EventStatus, ValueProducer
from scipy.linalg.lapack import dgesv
from threadpoolctl import threadpool_limits

from atlas_drake.control.computed_torque import TICK_HISTORY
from atlas_drake.control.config import ControllerConfig
from atlas_drake.control.ports import declare_controller_inputs
from atlas_drake.control.qp_formulation import (
    AccelerationTask,
    QpFormulation,
    QpTerms,
    ReducedQp,
    rotation_error,
)
from atlas_drake.control.qp_solver import OPTIMAL, DaqpSolver, QpSolver
from atlas_drake.control.wrench import DIAGNOSTIC_NAMES as _BASE_NAMES
from atlas_drake.control.wrench import (
    FOOT_DIAGNOSTICS,
    edge_force_floor,
    foot_feasibility,
    friction_pyramid_wrenches,
)
from atlas_drake.robot.contact import SIDES, SOLE, STANCE_SIDES, SupportMode, left_load_share
from atlas_drake.robot.cycle import CONTROL, event_offset
from atlas_drake.robot.model import AtlasModel, level_anchor
from atlas_drake.robot.systems import NoWitnessLeafSystem

_kV = JacobianWrtVariable.kV
_ZERO3 = np.zeros(3)
#: ``solver`` diagnostic values of this controller (0-2 are ComputedTorqueController's).
SOLVER_QP, SOLVER_QP_FAILED = 3, 4

#: (moment [N m], force [N]) by which an implied sole wrench may miss the sole's limits
#: and still count as feasible (``stance_wrench_feasible``).
WRENCH_TOLERANCE = (1e-3, 1e-3)

#: The stages of a solve timed in ``WholeBodyQpController.stage_times_us``.
STAGES = (
    "drake_calls",  # M, h, Jacobians, biases, poses, CoM of the estimated state
    "references",  # FK of q_d anchored at the soles; desired velocities
    "tasks",  # the tasks' PD laws
    "formulation",  # the reduced QP (QpFormulation.reduced)
    "solve",  # the QpSolver
    "outputs",  # torques, task errors
)

#: Entries appended after ``control.DIAGNOSTIC_NAMES`` (which keep their indices).
QP_DIAGNOSTICS = (
    "qp_status",  # solver status of the last solve: 1 optimal, < 1 failed (qp_solver) [-]
    "qp_iterations",  # active-set iterations of the last solve [-]
    "qp_solve_failures",  # failed solves since the start (each held the last torques) [-]
    "qp_solve_us",  # wall time of the last solve's solver call [us]
    "com_error",  # |p_WCm_d - p_WCm| [m]
    "com_error_x",  # (p_WCm_d - p_WCm) x [m]
    "com_error_y",  # (p_WCm_d - p_WCm) y [m]
    "com_desired_x",  # commanded CoM p_WCm_d x (FK of q_d, anchored at the stance soles) [m]
    "com_desired_y",  # same, y [m]
    "com_accel_task_error",  # |F_W beta / m + g - a_c|: CoM acceleration not given [m/s^2]
    "pelvis_orientation_error",  # |log(R_WP_d R_WP^T)| [rad]
    "torso_orientation_error",  # |log(R_WT_d R_WT^T)| [rad]
    "swing_sole_error",  # |p_WSo_d - p_WSo| of the swing sole (0 in double support) [m]
    "swing_sole_rotation_error",  # |log(R_WS_d R_WS^T)| of the swing sole [rad]
    "base_residual",  # |M_b v' + h_b - G_b beta| of the QP's solution [N, N m]
    "qp_held",  # 1 when judged at a later estimate than the torques were solved from [-]
)
DIAGNOSTIC_NAMES = tuple(_BASE_NAMES) + QP_DIAGNOSTICS
_NF = len(FOOT_DIAGNOSTICS)
_I = {name: i for i, name in enumerate(DIAGNOSTIC_NAMES)}

#: The task errors of a solve, kept in the solve record.
TASK_NAMES = QP_DIAGNOSTICS[4:-1]
_TASK_SLICE = slice(_I[TASK_NAMES[0]], _I[TASK_NAMES[-1]] + 1)  # contiguous in diagnostics
_TASK_RESIDUAL = TASK_NAMES.index("base_residual")
#: Stance sides by support-mode value.
_STANCE = {int(mode): STANCE_SIDES[mode] for mode in SupportMode}
#: The solve record (discrete state): these figures of the last solve, then its
#: TASK_NAMES values, then the estimated state it solved from (nq + nv). solve_time is
#: NaN before the first solve.
_RECORD_SCALARS = ("solve_time", "mode", "failures", "status", "iterations", "solve_us")
_R = {name: i for i, name in enumerate(_RECORD_SCALARS)}


@cache
def _single_threaded_blas() -> threadpool_limits:
    """Limits the process's BLAS (numpy's and scipy's OpenBLAS) to one thread, once.

    The tick's matrices have 6 to 66 rows: on them a multi-threaded BLAS call costs more
    in thread hand-offs than it saves. The limit is process-wide (threadpoolctl's, as
    OpenBLAS's global setting), kept for the life of the process."""
    return threadpool_limits(limits=1, user_api="blas")


def stance_wrench_feasible(F_S: np.ndarray, mu: float) -> bool:
    """True when a stance sole's wrench F_S = [tau; f] (at So, in S) is one the ground can
    give: f_z >= 0, |f_xy| <= mu f_z, CoP inside the sole, written as
    ``|tau_y| <= (length / 2) f_z`` and ``|tau_x| <= (width / 2) f_z``, each up to
    ``WRENCH_TOLERANCE`` (the implied wrench differs from the QP's by the solver's
    tolerance). In this form a foot unloading onto its edge, and an unloaded foot (the
    zero wrench, the cone's apex) are feasible (the whole-body QP keeps each stance foot
    at ``min_normal_force`` or more; the baselines unload a foot to zero before it lifts).
    """
    tol_m, tol_f = WRENCH_TOLERANCE
    tau_x, tau_y, _, f_x, f_y, f_z = F_S.tolist()
    return (
        f_z >= -tol_f
        and math.hypot(f_x, f_y) <= mu * f_z + tol_f
        and abs(tau_y) <= 0.5 * SOLE.length * f_z + tol_m
        and abs(tau_x) <= 0.5 * SOLE.width * f_z + tol_m
    )


def _norm(v: np.ndarray) -> float:
    return math.sqrt(float(v @ v))


class ContactDynamics:
    """Drake's terms of the constrained dynamics at an estimated state (the value of the
    controller's ``contact_dynamics`` cache entry): ``M`` (nv, nv), ``h = C v - tau_g +
    D v`` (nv) [N, N m], and per side (both soles) ``J_S[side]`` = J_V_WS_S (6, nv) and
    ``Jdot_v_S[side]`` = J'_S v (6), expressed in S."""

    def __init__(self):
        self.M, self.h = None, None
        self.J_S, self.Jdot_v_S = {}, {}


def implied_wrenches(dynamics: ContactDynamics, stance: tuple, tau: np.ndarray) -> dict:
    """side -> F_S (6): the contact wrench at So, in S, that the generalized actuation
    ``tau`` (nv) implies with the stance soles held still (constrained forward dynamics:
    ``M v' + h = tau + sum J_S^T F_S``, ``J_S v' + J'_S v = 0``); zero off stance."""
    out = {s: np.zeros(6) for s in SIDES}
    if not stance:
        return out
    nv, m = len(tau), 6 * len(stance)
    Jc = np.vstack([dynamics.J_S[s] for s in stance])
    K = np.zeros((nv + m, nv + m))
    K[:nv, :nv], K[:nv, nv:], K[nv:, :nv] = dynamics.M, -Jc.T, Jc
    rhs = np.zeros(nv + m)
    rhs[:nv] = tau - dynamics.h
    rhs[nv:] = -np.concatenate([dynamics.Jdot_v_S[s] for s in stance])
    F = np.linalg.solve(K, rhs)[nv:]
    for i, s in enumerate(stance):
        out[s] = F[6 * i : 6 * i + 6]
    return out


@dataclass
class _References:
    """The commanded task values of a tick: FK of q_d anchored at the stance soles."""

    p_WCm: np.ndarray  # commanded CoM (3) [m]
    R_WP: tuple  # ((share, R_WP_d), ...): the pelvis orientation of each anchor
    R_PT: np.ndarray  # the desired posture's utorso orientation in P
    anchors: dict  # side -> the desired posture's load share on that anchor
    X_WSw: tuple | None  # (R_WSw_d, p_WSw_d): the swing sole's pose; None: no swing

    def pelvis_error(self, R_WP: np.ndarray) -> np.ndarray:
        """log(R_WP_d R_WP^T) (3), blended over the anchors [rad]."""
        return sum(w * rotation_error(R @ R_WP.T) for w, R in self.R_WP)

    def torso_error(self, R_WT: np.ndarray) -> np.ndarray:
        """log(R_WT_d R_WT^T) (3), blended over the anchors [rad]."""
        return sum(w * rotation_error(R @ self.R_PT @ R_WT.T) for w, R in self.R_WP)


class WholeBodyQpController(NoWitnessLeafSystem):
    """Whole-body QP control of Atlas over its stance feet (see the module docstring).

    Input ports (the same as ``ComputedTorqueController``):
    - ``estimated_state`` (nq + nv = 73): plant positions and velocities [m, rad, m/s, rad/s].
    - ``desired_state`` (60): q_d then v_d of the 30 actuated joints, actuator order
      [rad, rad/s]; also the source of the commanded CoM, pelvis and torso orientation
      and swing-sole pose (forward kinematics, module docstring).
    - ``desired_acceleration`` (30): q''_d, actuator order [rad/s^2]; zero when unconnected.
    - ``support_mode`` (1): a ``SupportMode`` value (0 both feet, 1 left, 2 right).

    Output ports:
    - ``actuation`` (30): joint torques in actuator order [N m], the discrete state the
      last solve set (no direct feedthrough).
    - ``diagnostics`` (``len(DIAGNOSTIC_NAMES)`` = 44): ``control.DIAGNOSTIC_NAMES`` at
      the same indices, then ``QP_DIAGNOSTICS``. The physics of the torques sent is
      judged at the estimate read now: per stance foot the contact wrench they imply
      at So in S with the stance soles held (the stance of the solve that set them),
      its CoP, margins and feasibility, the clamp count. The QP's figures (status,
      iterations, failure count, solve time, task errors, the base residual as
      ``residual``; solver 3 = QP or 4 = QP failed, the last torques held) are those of
      the solve that set them; ``qp_held`` is 1 when the estimate is a later one than
      that solve's.

    Discrete state: the torques (30) [N m], and the solve record (``last_solve``: 6
    figures, the 11 TASK_NAMES values and the estimated state solved from, nq + nv: 90),
    which a later reading of the diagnostics cannot compute again without solving again.
    Cache entry ``contact_dynamics``: ``ContactDynamics`` of the estimated state (a solve
    and the diagnostics at its estimate share one computation). Events: a periodic
    discrete update (the solve, ``solve_period``, ``robot.cycle.CONTROL`` phase), the
    same at initialization, and as a forced discrete update (``ExecuteForcedEvents``
    solves at a context's inputs). In a context never initialized nothing is solved:
    zero torques, ``qp_held`` 1, ``feasible`` 0.

    ``solver``: the ``QpSolver`` (``DaqpSolver`` of the config unless given);
    ``qp(context)``: the reduced QP a solve would solve at a context's inputs.
    ``tick_times_us`` and ``stage_times_us``: wall times of the solves (timing records
    of the machine, kept in this object; all else a solve leaves is in the Context).
    Building one limits the process's BLAS to one thread (``_single_threaded_blas``).
    """

    #: Names of the ``diagnostics`` entries (callers label the trace with them).
    diagnostic_names = DIAGNOSTIC_NAMES

    def __init__(
        self,
        plant: MultibodyPlant,
        model: AtlasModel,
        config: ControllerConfig,
        q_nominal: np.ndarray,
        solver: QpSolver | None = None,
    ):
        super().__init__()
        _single_threaded_blas()
        self.tick_times_us: deque = deque(maxlen=TICK_HISTORY)
        # Per solve, the perf_counter at each stage boundary (``stage_times_us``).
        self._stage_stamps: deque = deque(maxlen=TICK_HISTORY)
        self._plant, self._model = plant, model
        self._cfg = cfg = config.whole_body_qp
        self._context = plant.CreateDefaultContext()  # scratch: the tasks' kinematics
        self._dynamics_context = plant.CreateDefaultContext()  # scratch: contact_dynamics
        self._context_d = plant.CreateDefaultContext()  # FK of the desired posture
        self._world = plant.world_frame()
        self._soles = {s: model.sole_frame(plant, s) for s in SIDES}
        self._pelvis = model.pelvis(plant)
        self._torso = plant.GetBodyByName(cfg.torso_body, model.instance)
        self._torso_frame = self._torso.body_frame()
        self._instances = [model.instance]
        nv, nq, n = plant.num_velocities(), plant.num_positions(), len(model.joint_names)
        self._nv, self._nq, self._n = nv, nq, n
        self._qi, self._vi = model.q_index, model.v_index
        if not np.array_equal(np.setdiff1d(np.arange(nv), self._vi), np.arange(6)):
            raise ValueError("expected the floating base's 6 velocities first in v")
        if not (
            self._pelvis.is_floating_base_body()
            and self._pelvis.floating_velocities_start_in_v() == 0
        ):
            raise ValueError("expected the pelvis to be the floating base")
        self._vj = self._vi - 6  # actuator order -> joint rows of v'
        # Joint damping D v (the plant applies it; the torques compensate it).
        self._damping = np.zeros(nv)
        for name in model.joint_names:
            joint = plant.GetJointByName(name, model.instance)
            self._damping[joint.velocity_start()] = joint.default_damping()
        self._limits = model.effort_limits * config.effort_limit_scale
        self._clamped = self._limits - 1e-9  # a torque at its limit (clamped_joints)
        limits_v = np.zeros(nv - 6)  # in v's joint order
        limits_v[self._vj] = self._limits
        self._mu = cfg.friction_pyramid_mu
        E = friction_pyramid_wrenches(cfg.friction_pyramid_mu, cfg.cop_margin)
        self._formulation = QpFormulation(
            E,
            mass=plant.CalcTotalMass(self._context, self._instances),
            gravity=plant.gravity_field().gravity_vector().copy(),
            limits_v=limits_v,
            beta_floor=edge_force_floor(cfg.min_normal_force, cfg.friction_pyramid_mu, E.shape[1]),
            com_weight=cfg.com_weight,
            force_weight=cfg.force_weight,
            share_floor=cfg.share_floor,
            acceleration_weight=cfg.acceleration_weight,
        )
        self.solver: QpSolver = solver or DaqpSolver(
            cfg.solver_iteration_limit, cfg.solver_primal_tolerance
        )
        # The solve record and the torques (discrete state).
        self._task_slice = slice(len(_RECORD_SCALARS), len(_RECORD_SCALARS) + len(TASK_NAMES))
        self._x_slice = slice(self._task_slice.stop, self._task_slice.stop + nq + nv)
        record = np.zeros(self._x_slice.stop)
        record[_R["solve_time"]] = np.nan
        self._record = self.DeclareDiscreteState(record)
        self._torques = self.DeclareDiscreteState(n)
        offset = event_offset(cfg.solve_period, plant.time_step(), CONTROL)
        self.DeclarePeriodicDiscreteUpdateEvent(cfg.solve_period, offset, self._solve_update)
        self.DeclareInitializationDiscreteUpdateEvent(self._solve_update)
        self.DeclareForcedDiscreteUpdateEvent(self._solve_update)
        # FK of q_d: the positions with the pelvis at the world origin (P = W).
        plant.SetPositions(self._context_d, q_nominal)
        plant.SetFreeBodyPose(self._context_d, self._pelvis, RigidTransform())
        self._q_d_full = plant.GetPositions(self._context_d).copy()

        declare_controller_inputs(self, nq, nv, n)
        estimate = {self.input_port_ticket(self._state_port.get_index())}
        self._dynamics = self.DeclareCacheEntry(
            description="contact_dynamics",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(ContactDynamics()),
                calc=self._calc_contact_dynamics,
            ),
            prerequisites_of_calc=estimate,
        )
        self.DeclareStateOutputPort("actuation", self._torques)
        self.DeclareVectorOutputPort(  # from the solve's state and the estimate alone
            "diagnostics",
            BasicVector(len(DIAGNOSTIC_NAMES)),
            self._calc_diagnostics,
            prerequisites_of_calc={self.xd_ticket(), *estimate},
        )

    @property
    def formulation(self) -> QpFormulation:
        """The QP's formulation (``QpFormulation.full`` gives a tick's unreduced QP)."""
        return self._formulation

    @property
    def stage_times_us(self) -> list:
        """Per solve (most recent last, up to TICK_HISTORY), the wall time of each of
        ``STAGES`` [us] (arrays of len(STAGES))."""
        return [np.diff(stamps) * 1e6 for stamps in self._stage_stamps]

    def qp(self, context) -> ReducedQp:
        """The reduced QP that a solve would solve at this (controller) context's
        inputs; nothing is solved and the context is not changed."""
        return self._formulation.reduced(self._terms(context, *self._inputs(context), [])[0])

    def last_solve(self, context) -> dict:
        """The solve record of a (controller) context: ``solve_time`` [s] (NaN before the
        first solve), ``mode``, ``failures``, ``status``, ``iterations``, ``solve_us``,
        then ``task`` (TASK_NAMES order) and ``x``, the estimated state it solved from
        (nq + nv)."""
        record = context.get_discrete_state(self._record).get_value()
        out = {name: float(record[i]) for i, name in enumerate(_RECORD_SCALARS)}
        out["task"], out["x"] = record[self._task_slice].copy(), record[self._x_slice].copy()
        return out

    def solve_failures(self, context) -> int:
        """Failed QP solves since the start of the simulation of ``context`` (a context of
        this system; each failure held the previous torques)."""
        return int(context.get_discrete_state(self._record).get_value()[_R["failures"]])

    # ------------------------------------------------------------------ solve
    def _inputs(self, context) -> tuple:
        """(x, desired, accel or None, support mode) of a context."""
        mode = int(self._mode_port.Eval(context)[0])
        accel = self._accel_port.Eval(context) if self._accel_port.HasValue(context) else None
        return (
            self._state_port.Eval(context),
            self._desired_port.Eval(context),
            accel,
            mode if mode in _STANCE else int(SupportMode.DOUBLE),
        )

    def _solve_update(self, context, discrete_state):
        """The solve: the torques and the record from this instant's inputs."""
        start = perf_counter()
        x, desired, accel, mode = self._inputs(context)
        u, status, iterations, solve_us, task = self._solve(context, x, desired, accel, mode)
        record = context.get_discrete_state(self._record).get_value()
        if status < OPTIMAL:  # hold the torques sent
            u = context.get_discrete_state(self._torques).get_value()
        values = np.empty(record.size)
        values[_R["solve_time"]], values[_R["mode"]] = context.get_time(), mode
        values[_R["failures"]] = record[_R["failures"]] + (status < OPTIMAL)
        values[_R["status"]], values[_R["iterations"]] = status, iterations
        values[_R["solve_us"]] = solve_us
        values[self._task_slice] = task
        values[self._x_slice] = x
        discrete_state.get_mutable_vector(self._record).SetFromVector(values)
        discrete_state.get_mutable_vector(self._torques).SetFromVector(u)
        self.tick_times_us.append(1e6 * (perf_counter() - start))
        return EventStatus.Succeeded()

    def _solve(self, context, x, desired, accel, mode: int) -> tuple:
        """(torques in actuator order, or None when the solve failed; status,
        iterations, solver wall time [us], TASK_NAMES values) of the QP at these inputs."""
        stamps = [perf_counter()]
        terms, errors = self._terms(context, x, desired, accel, mode, stamps)
        rqp = self._formulation.reduced(terms)
        stamps.append(perf_counter())
        beta, status, iterations = self.solver.solve(rqp.qp)
        stamps.append(perf_counter())
        if status >= OPTIMAL:
            _, tau, base, com = self._formulation.outcome(rqp, beta)
            u = tau[self._vj]
            np.minimum(np.maximum(u, -self._limits), self._limits, out=u)
            residuals = [_norm(com), _norm(base)]
        else:
            u, residuals = None, [math.nan, math.nan]
        stamps.append(perf_counter())
        self._stage_stamps.append(stamps)
        e_com, p_WCm_d, e_P, e_T, e_sw = errors
        task = np.array(
            [
                _norm(e_com),  # com_error
                e_com[0],  # com_error_x
                e_com[1],  # com_error_y
                p_WCm_d[0],  # com_desired_x
                p_WCm_d[1],  # com_desired_y
                residuals[0],  # com_accel_task_error
                _norm(e_P),  # pelvis_orientation_error
                _norm(e_T),  # torso_orientation_error
                _norm(e_sw[3:]),  # swing_sole_error
                _norm(e_sw[:3]),  # swing_sole_rotation_error
                residuals[1],  # base_residual
            ]
        )
        return u, status, iterations, 1e6 * (stamps[-2] - stamps[-3]), task

    def _calc_contact_dynamics(self, context, value) -> None:
        """The ``contact_dynamics`` cache entry: ``ContactDynamics`` of the estimate."""
        x = self._state_port.Eval(context)
        plant, ctx, world = self._plant, self._dynamics_context, self._world
        plant.SetPositionsAndVelocities(ctx, x)
        dyn = value.get_mutable_value()
        dyn.M = plant.CalcMassMatrix(ctx)
        dyn.h = (
            plant.CalcBiasTerm(ctx)
            - plant.CalcGravityGeneralizedForces(ctx)
            + self._damping * x[self._nq :]
        )
        for s, S in self._soles.items():
            dyn.J_S[s] = plant.CalcJacobianSpatialVelocity(ctx, _kV, S, _ZERO3, world, S)
            dyn.Jdot_v_S[s] = plant.CalcBiasSpatialAcceleration(
                ctx, _kV, S, _ZERO3, world, S
            ).get_coeffs()

    def _terms(self, context, x, desired, accel, mode: int, stamps: list) -> tuple:
        """(QpTerms, (e_com, p_WCm_d, e_P, e_T, e_sw)) of the QP of support ``mode`` at the
        estimated state ``x``, the desired state and acceleration (None: zero); appends
        the stage boundaries to ``stamps``."""
        plant, ctx, cfg, world = self._plant, self._context, self._cfg, self._world
        n = self._n
        stance = _STANCE[mode]
        swing = None if len(stance) == 2 else ("left" if stance == ("right",) else "right")
        v = x[self._nq :]

        # ---- Drake calls.
        dyn = self._dynamics.Eval(context)
        Jc = [dyn.J_S[s] for s in stance]
        plant.SetPositionsAndVelocities(ctx, x)
        bias, soles = plant.CalcBiasSpatialAcceleration, self._soles
        J_T = plant.CalcJacobianAngularVelocity(ctx, _kV, self._torso_frame, world, world)
        b_T = bias(ctx, _kV, self._torso_frame, _ZERO3, world, world).get_coeffs()[:3]
        if swing is not None:
            J_sw = plant.CalcJacobianSpatialVelocity(ctx, _kV, soles[swing], _ZERO3, world, world)
            b_sw = bias(ctx, _kV, soles[swing], _ZERO3, world, world).get_coeffs()
        X_WS = [soles[s].CalcPoseInWorld(ctx) for s in SIDES]
        R_WS = {s: X.rotation().matrix() for s, X in zip(SIDES, X_WS, strict=True)}
        p_WS = {s: X.translation() for s, X in zip(SIDES, X_WS, strict=True)}
        p_com = plant.CalcCenterOfMassPositionInWorld(ctx, self._instances)
        v_com = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx, self._instances)
        R_WP = plant.EvalBodyPoseInWorld(ctx, self._pelvis).rotation().matrix()
        R_WT = plant.EvalBodyPoseInWorld(ctx, self._torso).rotation().matrix()

        stamps.append(perf_counter())
        # ---- Commanded task values: FK of q_d, anchored at the stance soles.
        ref = self._references(desired, R_WS, p_WS, stance, swing)
        # Desired velocities: v_d with the base velocity that keeps each anchor sole
        # still (blended like the anchors); the CoM's from the plant at those velocities.
        vd = np.zeros(self._nv)
        vd[6 + self._vj] = desired[n:]
        vb = np.zeros(6)
        for J, s in zip(Jc, stance, strict=True):
            w = ref.anchors[s]
            if w > 0.0:
                vb += w * dgesv(J[:, :6], -(J[:, 6:] @ vd[6:]), 0, 0)[2]
        vd[:6] = vb
        plant.SetVelocities(ctx, vd)
        v_com_d = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx, self._instances)

        stamps.append(perf_counter())
        # ---- Tasks (in this order: the formulation accumulates them so).
        e_com = ref.p_WCm - p_com
        e_P = ref.pelvis_error(R_WP)
        e_T = ref.torso_error(R_WT)
        tasks = [
            AccelerationTask(
                cfg.torso_weight,
                cfg.torso_kp * e_T + cfg.torso_kd * (J_T @ (vd - v)),
                J=J_T,
                bias=b_T,
            ),
            # The pelvis' angular velocity is v[0:3] (in W): its Jacobian is [I 0].
            AccelerationTask(
                cfg.pelvis_weight,
                cfg.pelvis_kp * e_P + cfg.pelvis_kd * (vb[:3] - v[:3]),
                rows=slice(0, 3),
            ),
        ]
        e_sw = np.zeros(6)
        if swing is not None:
            R_WSw_d, p_WSw_d = ref.X_WSw
            e_sw[:3] = rotation_error(R_WSw_d @ R_WS[swing].T)
            e_sw[3:] = p_WSw_d - p_WS[swing]
            V_err = J_sw @ (vd - v)
            a_sw = np.concatenate(
                [
                    cfg.swing_kp_rotation * e_sw[:3] + cfg.swing_kd_rotation * V_err[:3],
                    cfg.swing_kp * e_sw[3:] + cfg.swing_kd * V_err[3:],
                ]
            )
            tasks.append(AccelerationTask(cfg.swing_weight, a_sw, J=J_sw, bias=b_sw))
        # Posture: a* = q''_d + kp (q_d - q) + kd (v_d - v), actuator order.
        a_star = cfg.posture_kp * (desired[:n] - x[self._qi]) + cfg.posture_kd * (
            desired[n:] - v[self._vi]
        )
        if accel is not None:
            a_star += accel
        tasks.append(AccelerationTask(cfg.posture_weight, a_star, rows=6 + self._vj))
        if len(stance) == 2:
            share = left_load_share(p_WS["left"], p_WS["right"], p_com)
            shares = (share, 1.0 - share)
        else:
            shares = (1.0,)
        terms = QpTerms(
            M=dyn.M,
            h=dyn.h,
            J_S=tuple(Jc),
            Jdot_v_S=tuple(dyn.Jdot_v_S[s] for s in stance),
            R_WS=tuple(R_WS[s] for s in stance),
            shares=shares,
            a_com=cfg.com_kp * e_com + cfg.com_kd * (v_com_d - v_com),
            tasks=tuple(tasks),
        )
        stamps.append(perf_counter())
        return terms, (e_com, ref.p_WCm, e_P, e_T, e_sw)

    def _references(self, desired, R_WS, p_WS, stance, swing) -> _References:
        """The commanded p_WCm, pelvis and torso orientations and swing sole pose, by FK of
        q_d with the base anchored at the stance soles, each made level
        (``robot.model.level_anchor``: the measured origin and heading, flat).

        In double support the two anchors are blended by the desired posture's own load
        shares (where its CoM lies between its sole centres), not the measured CoM's: a
        blend by the measured CoM closes a loop (the CoM moves toward a foot, the
        reference anchored at that foot weighs more and, where the posture does not fit
        both feet exactly, lies further out) that can walk the CoM off the polygon."""
        plant, ctx = self._plant, self._context_d
        q = self._q_d_full.copy()
        q[self._qi] = desired[: self._n]
        plant.SetPositions(ctx, q)
        p_PCm = plant.CalcCenterOfMassPositionInWorld(ctx, self._instances)
        X_PS = [self._soles[s].CalcPoseInWorld(ctx) for s in SIDES]
        R_PS = {s: X.rotation().matrix() for s, X in zip(SIDES, X_PS, strict=True)}
        p_PS = {s: X.translation() for s, X in zip(SIDES, X_PS, strict=True)}
        R_PT = plant.EvalBodyPoseInWorld(ctx, self._torso).rotation().matrix()
        if len(stance) == 2:
            share = left_load_share(p_PS["left"], p_PS["right"], p_PCm)
            anchors = {"left": share, "right": 1.0 - share}
        else:
            anchors = {stance[0]: 1.0}
        p_WCm = np.zeros(3)
        R_WP_d = []  # (share, R_WP_d) per anchor
        X_WP_main = None  # (R_WP, p_WP) of the main anchor
        for s, w in anchors.items():
            if w <= 0.0:
                continue
            R_WP, p_WP = level_anchor(R_WS[s], p_WS[s], R_PS[s], p_PS[s])
            p_WCm += w * (R_WP @ p_PCm + p_WP)
            R_WP_d.append((w, R_WP))
            if X_WP_main is None or w > 0.5:
                X_WP_main = (R_WP, p_WP)
        X_WSw = None
        if swing is not None:
            R_WP, p_WP = X_WP_main
            X_WSw = (R_WP @ R_PS[swing], R_WP @ p_PS[swing] + p_WP)
        return _References(p_WCm, tuple(R_WP_d), R_PT, anchors, X_WSw)

    # ---------------------------------------------------------------- outputs
    def _calc_diagnostics(self, context, output) -> None:
        """The last solve's torques judged at this context's estimated state."""
        x = self._state_port.Eval(context)
        record = context.get_discrete_state(self._record).get_value()
        u = context.get_discrete_state(self._torques).get_value()
        solved = not math.isnan(record[_R["solve_time"]])
        stance = _STANCE[int(record[_R["mode"]])] if solved else ()
        tau = np.zeros(self._nv)
        tau[6 + self._vj] = u
        wrenches = implied_wrenches(self._dynamics.Eval(context), stance, tau) if stance else {}
        out = np.zeros(len(DIAGNOSTIC_NAMES))
        all_ok = bool(stance)
        for i, side in enumerate(SIDES):
            block = out[i * _NF : (i + 1) * _NF]
            in_stance = side in stance
            ok = True  # a foot off stance carries nothing and is feasible
            if in_stance:
                F = wrenches[side]
                block[:6] = F
                block[6:10] = foot_feasibility(F, self._mu)[:4]
                ok = stance_wrench_feasible(F, self._mu)
            block[10] = float(in_stance)
            block[11] = float(ok)
            all_ok &= ok
        status = record[_R["status"]]
        out[_I["feasible"]] = float(all_ok)
        out[_I["solver"]] = (SOLVER_QP if status >= OPTIMAL else SOLVER_QP_FAILED) if solved else 0
        out[_I["clamped_joints"]] = float(np.count_nonzero(np.abs(u) >= self._clamped))
        out[_I["qp_status"]] = status
        out[_I["qp_iterations"]] = record[_R["iterations"]]
        out[_I["qp_solve_failures"]] = record[_R["failures"]]
        out[_I["qp_solve_us"]] = record[_R["solve_us"]]
        out[_I["qp_held"]] = float(not (solved and np.array_equal(x, record[self._x_slice])))
        if solved:
            out[_TASK_SLICE] = record[self._task_slice]
            out[_I["residual"]] = record[self._task_slice][_TASK_RESIDUAL]
        else:
            out[_I["residual"]] = np.nan
        output.SetFromVector(out)

"""WholeBodyQpController: one QP a tick over joint accelerations and contact forces.

The controller of the MIT Atlas team in Drake, IHMC's and TSID's, for this model. Each
tick solves, over x = [beta (16 per stance sole); v' (nv = 36)],

    min  sum_tasks w_i |J_i v' + J'_i v - a_i|^2 + w_q |v'_j - a*_j|^2
         + sum_edges r_e beta_e^2 + w_a |v'|^2
    s.t. J_S v' + J'_S v = 0                        each stance sole S (6 rows)
         M_b v' + h_b = G_b beta                     floating-base rows (6)
         -tau_max <= M_j v' + h_j - G_j beta <= tau_max   joint rows (30)
         beta >= beta_0

with h = C v - tau_g + D v (Drake's ``M v' + C v = tau_g + B u + J^T f`` plus the joint
damping D), G = sum_S J_S^T E the generalized force of unit edge forces (E:
``control.friction_pyramid_wrenches``, 4 pyramid edges at each of the sole's 4
corners inset by ``cop_margin``, so every feasible force has positive normal force, lies
in the friction cone and has its centre of pressure at least ``cop_margin`` inside the
sole: a CoP on the very edge leaves no margin before the foot rolls; beta_0 presses
every stance sole with ``min_normal_force``, so friction holds a foot the CoM has left
where the model keeps it still, instead of leaving it free to drift). The torques are
the joint rows, ``u = M_j v' + h_j - G_j beta``. Every task is a cost, so the QP is
feasible whenever the torque limits allow the robot to be held at all: under a push the
CoM task gives way before the contacts do.

Tasks (desired accelerations are PD laws, gains in ``WholeBodyQpConfig``):
- CoM: ``a_c = kp (p_WCm_d - p_WCm) + kd (v_WCm_d - v_WCm)``;
- pelvis and torso (utorso) orientation: ``alpha = kp log(R_WB_d R_WB^T) + kd (w_d - w)``;
- swing sole (single support): its spatial acceleration in W, PD on the pose X_WS_d;
- joint posture: ``a* = q''_d + kp (q_d - q) + kd (v_d - v)``, weak on purpose: with
  the stance feet fixed a stiff joint PD would be a stiff position controller of the
  whole body that no sole can push for (DESIGN.md, load transfer);
- regularisation of the edge forces, each foot's weight ``force_weight / (share +
  share_floor)`` with the foot's load share (where the CoM's ground projection lies
  between the sole centres), so the far foot unloads before it lifts, and of v'.

The commanded CoM, pelvis and torso orientations and the swing sole's pose come from
the desired joint positions, so this controller needs no port beyond those of
``ComputedTorqueController``: forward kinematics of q_d with the pelvis at the origin,
then the floating base placed so each stance sole is where it measures now, made level
(``robot.model.level_pose``: its origin and heading, flat on the ground as the plan has
it), ``X_WP_d = level(X_WS) * X_PS_d^-1`` (as ``safety.SupportPolygonSafety`` predicts
its CoM), the two anchors blended by the feet's load shares in double support. A sole
rolling onto its edge therefore does not tilt the references with it. Their desired
velocities are the task Jacobians times the desired joint velocities v_d with the base
velocity that keeps the anchor sole still, at the measured configuration (for a tilted
sole, the level reference's velocity turned by the tilt: an error of about tilt x speed,
nothing while the soles are flat). The gait planner still places its postures on the
measured soles (``kinematics.posture.place_on_sole``); with the soles flat, as in every
walk measured, the two agree.

Reduced form. v' enters only the acceleration tasks (a quadratic 1/2 v'^T H_v v' - g^T v')
and the equalities ``C v' = d0 + D beta`` (C: the stance soles' Jacobians and the base
rows of M; D beta: the base wrench of the edge forces), so the best v' for given beta is
affine in beta, by the Schur complement ``S = C H_v^-1 C^T`` (one 36x36 Cholesky):
``v' = v0 + V beta``. Substituted, the QP is over beta alone (32 variables in double
support, 16 in single) with the simple bounds beta >= beta_0 and the 30 torque rows; the CoM
task enters through Newton's law, ``m a_com = F_W beta + m g``, so it needs neither the
CoM Jacobian's bias nor v'. (Exact, except that the torque limits then bound beta with
v' following it rather than v' and beta jointly: a smaller feasible set, never an
infeasible torque.)

Solver: DAQP (a dual active-set solver for dense QPs), solved cold each time
(``daqp.solve`` on the persistent buffers of its support mode): a solution is a function
of the QP's data alone, so two simulators of one diagram never see each other's active
set, and a solve asked again is the same solve (``benchmarks/bench_qp.py`` compares it
with a warm-started ``daqp.Model``, OSQP, quadprog and Drake's OsqpSolver on the same
QPs, reduced and full: cold measured faster than the warm model's Python update). A
failed solve holds the previous torques and is counted.
``WholeBodyQpConfig.solve_period`` (default 10 ms, a multiple of the plant step): the
controller solves once per cycle, in its ``robot.cycle.CONTROL`` phase (a quarter plant
step before each multiple of the period, after the sensing cycle's estimate and the
planner's decision for it), and at initialization. The torques are its discrete state,
held between solves (a zero-order hold): the ``actuation`` output is that state, so no
Python runs for the plant steps in between.

Frames (Drake's monogram notation): W world, P pelvis, T utorso, S a sole frame (origin
So at the centre of the sole's contact rectangle), Cm the CoM. Spatial vectors are
``[rotational; translational]``.
"""

import ctypes
import math
import threading
from collections import deque
from time import perf_counter

import daqp
import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem
from scipy.linalg.lapack import dgesv, dposv, dpotrf, dtrtrs

from atlas_drake.control.computed_torque import TICK_HISTORY
from atlas_drake.control.config import ControllerConfig
from atlas_drake.control.ports import declare_controller_inputs
from atlas_drake.control.wrench import DIAGNOSTIC_NAMES as _BASE_NAMES
from atlas_drake.control.wrench import (
    FOOT_DIAGNOSTICS,
    edge_force_floor,
    foot_feasibility,
    friction_pyramid_wrenches,
)
from atlas_drake.robot.contact import SIDES, SOLE, STANCE_SIDES, SupportMode
from atlas_drake.robot.cycle import CONTROL, event_offset
from atlas_drake.robot.model import AtlasModel, level_anchor

_kV = JacobianWrtVariable.kV
_ZERO3 = np.zeros(3)
#: DAQP's infinity (bounds at or beyond it are absent).
_INF = 1e30
#: DAQP's constraint sense flags.
_EQUALITY, _INEQUALITY = 5, 0
#: ``solver`` diagnostic values of this controller (0-2 are ComputedTorqueController's).
SOLVER_QP, SOLVER_QP_FAILED = 3, 4

#: (moment [N m], force [N]) by which an implied sole wrench may miss the sole's limits
#: and still count as feasible (``stance_wrench_feasible``).
WRENCH_TOLERANCE = (1e-3, 1e-3)

#: The stages of a solve timed in ``WholeBodyQpController.stage_times_us``.
STAGES = (
    "drake_calls",  # M, h, Jacobians, biases, poses, CoM of the measured state
    "references",  # FK of q_d anchored at the soles; desired velocities
    "tasks",  # the acceleration tasks' Hessian and gradient, the posture task
    "reduction",  # eliminating v' (Cholesky, Schur complement)
    "assembly",  # the reduced QP's H, f, torque rows and bounds
    "solve",  # DAQP update + solve
    "outputs",  # torques, task errors
)

#: Entries appended after ``control.DIAGNOSTIC_NAMES`` (which keep their indices).
QP_DIAGNOSTICS = (
    "qp_status",  # DAQP exit flag of the last solve: 1 optimal, < 0 failed (DAQP's docs) [-]
    "qp_iterations",  # active-set iterations of the last solve [-]
    "qp_solve_failures",  # failed solves since the start (each held the last torques) [-]
    "qp_solve_us",  # wall time of the last solve's update + solve [us]
    "com_error",  # |p_WCm_d - p_WCm| [m]
    "com_error_x",  # (p_WCm_d - p_WCm) x [m]
    "com_error_y",  # (p_WCm_d - p_WCm) y [m]
    "com_desired_x",  # commanded CoM p_WCm_d x (FK of q_d, anchored at the stance soles) [m]
    "com_desired_y",  # same, y [m]
    "com_accel_task_error",  # |J_com v' + J'_com v - a_c|: CoM acceleration not given [m/s^2]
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

#: The task errors of a solve (``QpSolution.task``), kept in the solve record.
TASK_NAMES = QP_DIAGNOSTICS[4:-1]
_TASK_SLICE = slice(_I[TASK_NAMES[0]], _I[TASK_NAMES[-1]] + 1)  # contiguous in diagnostics
_TASK_RESIDUAL = TASK_NAMES.index("base_residual")
#: Stance sides by support-mode value.
_STANCE = {int(mode): STANCE_SIDES[mode] for mode in SupportMode}
#: The solve record (discrete state): the last solve's figures, then its TASK_NAMES
#: values, then the estimated state it solved from (nq + nv). solve_time is NaN before
#: the first solve.
_RECORD_SCALARS = ("solve_time", "mode", "failures", "status", "iterations", "solver", "solve_us")
_R = {name: i for i, name in enumerate(_RECORD_SCALARS)}


def _openblas_local_thread_setters() -> list:
    """``openblas_set_num_threads_local`` of every OpenBLAS loaded in this process (numpy
    and scipy each bundle one); empty where that cannot be found (not Linux, not OpenBLAS).

    The tick's matrices are tiny (6 to 66 rows): a multi-threaded BLAS call on them costs
    thread hand-offs, and on a loaded 2-core machine it measured 20-30x slower per tick
    (23 ms against 0.8 ms) than single-threaded. The *local* setter affects only the
    calling thread, so the rest of the process keeps its threads."""
    setters = []
    try:
        with open("/proc/self/maps") as maps:
            paths = sorted({line.split()[-1] for line in maps if "openblas" in line.lower()})
    except OSError:
        return setters
    for path in paths:
        try:
            fn = ctypes.CDLL(path).openblas_set_num_threads_local
        except (OSError, AttributeError):
            continue
        fn.argtypes, fn.restype = [ctypes.c_int], ctypes.c_int
        setters.append(fn)
    return setters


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


class _ModeQp:
    """The reduced QP of one support mode: persistent buffers, refilled each solve.

    Variables beta (nb = 16 per stance sole) with the simple bounds beta >= beta_0, then
    the 30 joint rows (two-sided torque limits).
    """

    def __init__(self, n_feet: int, nv: int, k: int, n_joints: int):
        self.n_feet = n_feet
        self.nb = nb = n_feet * k
        self.mc = mc = 6 * n_feet + 6  # equality rows: stance soles, then the base rows
        self.Hv = np.zeros((nv, nv))  # Hessian of the acceleration tasks
        self.Hv_diag = self.Hv.reshape(-1)[:: nv + 1]  # a view of its diagonal
        self.g = np.zeros(nv)  # their linear term, negated
        self.C = np.zeros((mc, nv))
        self.d0 = np.zeros(mc)
        self.rhs = np.zeros((mc, 7), order="F")
        self.rhs[mc - 6 :, 1:] = np.eye(6)
        self.H = np.zeros((nb, nb))
        self.H_diag = self.H.reshape(-1)[:: nb + 1]  # a view of its diagonal
        self.f = np.zeros(nb)
        self.A = np.zeros((n_joints, nb))
        self.bu = np.zeros(nb + n_joints)
        self.bl = np.zeros(nb + n_joints)
        self.bu[:nb] = _INF
        # All rows inequalities, none marked active (daqp.solve reads it, never writes).
        self.sense = np.zeros(nb + n_joints, dtype=np.int32)


class QpSolution:
    """What one solve computed, or (``held``) a solve's record judged at a later state;
    arrays belong to this solution."""

    def __init__(self, num_joints: int):
        self.u = np.zeros(num_joints)  # actuation, actuator order [N m]
        self.stance = ()  # stance sides, in SIDES order
        self.beta = np.zeros(0)  # edge-force weights of the QP [N]
        self.status = 0  # DAQP exit flag
        self.iterations = 0
        self.failures = 0  # failed solves so far
        self.solve_us = 0.0
        self.solver = SOLVER_QP
        self.M = None  # mass matrix (nv, nv) of this tick
        self.h = None  # C v - tau_g + D v (nv)
        self.Jc = ()  # J_V_WS_S (6, nv) of each stance sole
        self.bias = ()  # J'_S v (6) of each stance sole
        self.task = np.zeros(0)  # task errors, TASK_NAMES order (empty before a solve)
        self.held = False  # True when judged at a later estimate than solved from
        self.mode = int(SupportMode.DOUBLE)  # the support mode solved for


class WholeBodyQpController(LeafSystem):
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
      the same indices (per foot the contact wrench the output torques imply at So in S,
      found by the constrained forward dynamics with the stance soles held, at the
      estimated state when read; its CoP, margins and feasibility; the QP's base
      residual, overall feasibility, solver 3 = QP or 4 = QP failed and the last torques
      held, clamp count), then ``QP_DIAGNOSTICS``: DAQP status, iterations, failure count,
      solve time and the task errors of the last solve, and ``qp_held``.

    Discrete state, three groups written together by each solve: the solve record
    (``last_solve``: 7 figures, the 11 TASK_NAMES values and the estimated state solved
    from, nq + nv: 91), the torques (30) [N m], and the solve's M, h and per side J_V_WS_S
    and J'_S v (nv^2 + nv + 2 (6 nv + 6) = 1776; zeros off stance), which the diagnostics
    use while the estimate is unchanged. Events: a periodic discrete update (the solve,
    ``solve_period``, ``robot.cycle.CONTROL`` phase), the same at initialization, and as
    a forced discrete update (``ExecuteForcedEvents`` solves at a context's inputs, as a
    unit test or notebook may want). In a context never initialized nothing is solved:
    zero torques, ``qp_held`` 1, ``feasible`` 0.

    ``tick_times_us``: wall time of each solve [us]. Only these timing records live in
    this object; everything a solve leaves for the next is in the Context.
    """

    #: Names of the ``diagnostics`` entries (callers label the trace with them).
    diagnostic_names = DIAGNOSTIC_NAMES

    def __init__(
        self,
        plant: MultibodyPlant,
        model: AtlasModel,
        config: ControllerConfig,
        q_nominal: np.ndarray,
    ):
        super().__init__()
        self.tick_times_us: deque = deque(maxlen=TICK_HISTORY)
        # Per solve, the perf_counter at each stage boundary (``stage_times_us``).
        self._stage_stamps: deque = deque(maxlen=TICK_HISTORY)
        self._blas_thread_setters = _openblas_local_thread_setters()
        self._blas_single_threaded = threading.local()  # .done: this thread's BLAS is set
        #: None, or a callable given each solve's QP data (benchmarks only).
        self.qp_recorder = None
        self._plant, self._model = plant, model
        self._cfg = cfg = config.whole_body_qp
        self._context = plant.CreateDefaultContext()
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
        self._limits_v = np.zeros(nv - 6)  # in v's joint order
        self._limits_v[self._vj] = self._limits
        self._mu = cfg.friction_pyramid_mu
        self._E = E = friction_pyramid_wrenches(cfg.friction_pyramid_mu, cfg.cop_margin)
        self._k = k = E.shape[1]
        self._qps = {
            int(SupportMode.DOUBLE): _ModeQp(2, nv, k, n),
            int(SupportMode.LEFT): _ModeQp(1, nv, k, n),
            int(SupportMode.RIGHT): _ModeQp(1, nv, k, n),
        }
        beta_floor = edge_force_floor(cfg.min_normal_force, cfg.friction_pyramid_mu, k)
        for qp in self._qps.values():
            qp.bl[: qp.nb] = beta_floor  # every stance foot pressed with min_normal_force
        self._vd = np.zeros(nv)
        self._mass = plant.CalcTotalMass(self._context, self._instances)
        self._gravity = plant.gravity_field().gravity_vector().copy()
        self._daqp_settings = {
            "iter_limit": cfg.solver_iteration_limit,
            "primal_tol": cfg.solver_primal_tolerance,
        }
        # Gains per joint in actuator order (posture task).
        self._kp_q = np.full(n, cfg.posture_kp)
        self._kd_q = np.full(n, cfg.posture_kd)
        self._w_q = np.full(n, cfg.posture_weight)
        self._diag_v = np.full(nv, cfg.acceleration_weight)
        self._diag_v[6 + self._vj] += self._w_q
        self._diag_v[:3] += cfg.pelvis_weight
        # The solve record (discrete state: _RECORD_SCALARS, TASK_NAMES, x solved from).
        self._task_slice = slice(len(_RECORD_SCALARS), len(_RECORD_SCALARS) + len(TASK_NAMES))
        self._x_slice = slice(self._task_slice.stop, self._task_slice.stop + nq + nv)
        record = np.zeros(self._x_slice.stop)
        record[_R["solve_time"]] = np.nan
        self._record = self.DeclareDiscreteState(record)
        self._torques = self.DeclareDiscreteState(n)
        # The solve's M (nv x nv), h (nv), and per side J_V_WS_S (6 x nv) and J'_S v (6)
        # (zeros off stance): the diagnostics read them while the estimate is the one
        # solved from, instead of computing them again.
        self._jac_size = size = 6 * nv + 6
        self._jac_start = {s: nv * nv + nv + i * size for i, s in enumerate(SIDES)}
        self._dynamics = self.DeclareDiscreteState(nv * nv + nv + len(SIDES) * size)
        offset = event_offset(cfg.solve_period, plant.time_step(), CONTROL)
        self.DeclarePeriodicDiscreteUpdateEvent(cfg.solve_period, offset, self._solve_update)
        self.DeclareInitializationDiscreteUpdateEvent(self._solve_update)
        self.DeclareForcedDiscreteUpdateEvent(self._solve_update)
        self._tolerance = config.feasibility_tolerance
        # FK of q_d: the positions with the pelvis at the world origin (P = W).
        plant.SetPositions(self._context_d, q_nominal)
        plant.SetFreeBodyPose(self._context_d, self._pelvis, RigidTransform())
        self._q_d_full = plant.GetPositions(self._context_d).copy()

        declare_controller_inputs(self, nq, nv, n)
        self.DeclareStateOutputPort("actuation", self._torques)
        self.DeclareVectorOutputPort(  # from the solve's state and the estimate alone
            "diagnostics",
            BasicVector(len(DIAGNOSTIC_NAMES)),
            self._calc_diagnostics,
            prerequisites_of_calc={
                self.xd_ticket(),
                self.input_port_ticket(self._state_port.get_index()),
            },
        )

    @property
    def stage_times_us(self) -> list:
        """Per solve (most recent last, up to TICK_HISTORY), the wall time of each of
        ``STAGES`` [us] (arrays of len(STAGES))."""
        return [np.diff(stamps) * 1e6 for stamps in self._stage_stamps]

    def last_solve(self, context) -> dict:
        """The solve record of a (controller) context: ``solve_time`` [s] (NaN before the
        first solve), ``mode``, ``failures``, ``status``, ``iterations``, ``solver``,
        ``solve_us``, then ``task`` (TASK_NAMES order) and ``x``, the estimated state it
        solved from (nq + nv)."""
        record = context.get_discrete_state(self._record).get_value()
        out = {name: float(record[i]) for i, name in enumerate(_RECORD_SCALARS)}
        out["task"], out["x"] = record[self._task_slice].copy(), record[self._x_slice].copy()
        return out

    def solve_failures(self, context) -> int:
        """Failed QP solves since the start of the simulation of ``context`` (a context of
        this system; each failure held the previous torques)."""
        return int(context.get_discrete_state(self._record).get_value()[_R["failures"]])

    # ------------------------------------------------------------------ solve
    def _solve_update(self, context, discrete_state):
        """The solve: the torques and the record from this instant's inputs."""
        start = perf_counter()
        mode = int(self._mode_port.Eval(context)[0])
        if mode not in self._qps:
            mode = int(SupportMode.DOUBLE)
        record = context.get_discrete_state(self._record).get_value()
        u_last = context.get_discrete_state(self._torques).get_value()
        x = self._state_port.Eval(context)
        desired = self._desired_port.Eval(context)
        accel = self._accel_port.Eval(context) if self._accel_port.HasValue(context) else None
        if not getattr(self._blas_single_threaded, "done", False):  # once per thread
            for set_threads in self._blas_thread_setters:
                set_threads(1)  # this thread only (see _openblas_local_thread_setters)
            self._blas_single_threaded.done = True
        sol = QpSolution(self._n)
        self._solve(sol, int(record[_R["failures"]]), u_last, x, desired, accel, mode)
        values = np.empty(record.size)
        values[_R["solve_time"]], values[_R["mode"]] = context.get_time(), mode
        values[_R["failures"]] = sol.failures
        values[_R["status"]], values[_R["iterations"]] = sol.status, sol.iterations
        values[_R["solver"]], values[_R["solve_us"]] = sol.solver, sol.solve_us
        values[self._task_slice] = sol.task
        values[self._x_slice] = x
        discrete_state.get_mutable_vector(self._record).SetFromVector(values)
        discrete_state.get_mutable_vector(self._torques).SetFromVector(sol.u)
        discrete_state.get_mutable_vector(self._dynamics).SetFromVector(self._packed(sol))
        self.tick_times_us.append(1e6 * (perf_counter() - start))
        return EventStatus.Succeeded()

    def _packed(self, sol: QpSolution) -> np.ndarray:
        """The ``_dynamics`` state of a solve (its M, h, sole Jacobians and biases)."""
        nv, size = self._nv, self._jac_size
        out = np.zeros(nv * nv + nv + len(SIDES) * size)
        out[: nv * nv], out[nv * nv : nv * nv + nv] = sol.M.reshape(-1), sol.h
        for J, bias, side in zip(sol.Jc, sol.bias, sol.stance, strict=True):
            start = self._jac_start[side]
            out[start : start + 6 * nv], out[start + 6 * nv : start + size] = J.reshape(-1), bias
        return out

    def _unpacked(self, context, stance: tuple) -> tuple:
        """(M, h, Jc, bias) of the last solve, from the ``_dynamics`` state."""
        nv, size = self._nv, self._jac_size
        d = context.get_discrete_state(self._dynamics).get_value()
        M, h = d[: nv * nv].reshape(nv, nv), d[nv * nv : nv * nv + nv]
        starts = [self._jac_start[s] for s in stance]
        Jc = tuple(d[a : a + 6 * nv].reshape(6, nv) for a in starts)
        bias = tuple(d[a + 6 * nv : a + size] for a in starts)
        return M, h, Jc, bias

    def _recorded(self, context, x: np.ndarray) -> QpSolution:
        """The last solve, from the Context: its torques and figures, and (``held``)
        whether the estimate ``x`` read now is a later one than it solved from."""
        record = context.get_discrete_state(self._record).get_value()
        sol = QpSolution(self._n)
        sol.u = context.get_discrete_state(self._torques).get_value().copy()
        solved = not math.isnan(record[_R["solve_time"]])
        if solved:
            sol.task = record[self._task_slice].copy()
        sol.mode = int(record[_R["mode"]])
        sol.status, sol.iterations = int(record[_R["status"]]), int(record[_R["iterations"]])
        sol.failures, sol.solver = int(record[_R["failures"]]), record[_R["solver"]]
        sol.solve_us = record[_R["solve_us"]]
        sol.stance = _STANCE[sol.mode] if solved else ()
        sol.held = not (solved and np.array_equal(x, record[self._x_slice]))
        return sol

    def _solve(self, sol: QpSolution, failures: int, u_last, x, desired, accel, mode: int):
        """Solves the QP of support ``mode`` at the estimated state ``x``, the desired
        state ``desired`` and acceleration ``accel`` (None: zero) into ``sol``; a failed
        solve keeps ``u_last`` and counts one more than ``failures``."""
        plant, ctx, cfg, world = self._plant, self._context, self._cfg, self._world
        n = self._n
        stance = _STANCE[mode]
        swing = None if len(stance) == 2 else ("left" if stance == ("right",) else "right")
        qp = self._qps[mode]
        stamps = [perf_counter()]
        plant.SetPositionsAndVelocities(ctx, x)
        v = x[self._nq :]

        # ---- Drake calls (those of a kind back to back).
        M, h, Jc, bc = self._contact_dynamics(v, stance)
        jac, bias = plant.CalcJacobianSpatialVelocity, plant.CalcBiasSpatialAcceleration
        soles = self._soles
        J_T = plant.CalcJacobianAngularVelocity(ctx, _kV, self._torso_frame, world, world)
        b_T = bias(ctx, _kV, self._torso_frame, _ZERO3, world, world).get_coeffs()[:3]
        if swing is not None:
            J_sw = jac(ctx, _kV, soles[swing], _ZERO3, world, world)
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
        weights = _shares_between(p_WS["left"], p_WS["right"], p_com, stance)  # the forces'
        ref = self._references(desired, R_WS, p_WS, stance, swing)
        anchors = ref["anchors"]  # of the desired posture's CoM: the references
        # Desired velocities: v_d with the base velocity that keeps each anchor sole
        # still (blended like the anchors); the CoM's from the plant at those velocities.
        vd = self._vd
        vd[6 + self._vj] = desired[n:]
        vb = np.zeros(6)
        for i, s in enumerate(stance):
            w = anchors[s]
            if w > 0.0:
                J = Jc[i]
                vb += w * dgesv(J[:, :6], -(J[:, 6:] @ vd[6:]), 0, 0)[2]
        vd[:6] = vb
        plant.SetVelocities(ctx, vd)
        v_com_d = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx, self._instances)

        stamps.append(perf_counter())
        # ---- Acceleration tasks: cost 1/2 w |J v' - r|^2 with r = a - J' v.
        e_com = ref["p_WCm"] - p_com
        a_com = cfg.com_kp * e_com + cfg.com_kd * (v_com_d - v_com)
        e_P = ref["e_P"](R_WP)
        a_P = cfg.pelvis_kp * e_P + cfg.pelvis_kd * (vb[:3] - v[:3])
        e_T = ref["e_T"](R_WT)
        a_T = cfg.torso_kp * e_T + cfg.torso_kd * (J_T @ (vd - v))
        Hv, fv = qp.Hv, qp.g
        Hv[:] = cfg.torso_weight * (J_T.T @ J_T)
        fv[:] = cfg.torso_weight * (J_T.T @ (a_T - b_T))  # -f_v (the KKT's right-hand side)
        # The pelvis' angular velocity is v[0:3] (in W): its Jacobian is [I 0] (its
        # weight is on the diagonal added below).
        fv[:3] += cfg.pelvis_weight * a_P
        e_sw = np.zeros(6)
        if swing is not None:
            e_sw[:3] = rotation_error(ref["R_WSw"] @ R_WS[swing].T)
            e_sw[3:] = ref["p_WSw"] - p_WS[swing]
            V_err = J_sw @ (vd - v)
            a_sw = np.concatenate(
                [
                    cfg.swing_kp_rotation * e_sw[:3] + cfg.swing_kd_rotation * V_err[:3],
                    cfg.swing_kp * e_sw[3:] + cfg.swing_kd * V_err[3:],
                ]
            )
            Hv += cfg.swing_weight * (J_sw.T @ J_sw)
            fv += cfg.swing_weight * (J_sw.T @ (a_sw - b_sw))
        # Posture: a* = q''_d + kp (q_d - q) + kd (v_d - v), actuator order.
        a_star = self._kp_q * (desired[:n] - x[self._qi]) + self._kd_q * (desired[n:] - v[self._vi])
        if accel is not None:
            a_star += accel
        qp.Hv_diag += self._diag_v  # posture, pelvis and regularisation weights
        fv[6 + self._vj] += self._w_q * a_star

        stamps.append(perf_counter())
        # ---- Equalities C v' = d0 + D beta: stance soles J_S v' = -J'_S v; base rows
        # M_b v' = -h_b + G_b beta, G = sum_S J_S^T E (per sole block of beta).
        nb, mc = qp.nb, qp.mc
        C, d0 = qp.C, qp.d0
        JE = [J.T @ self._E for J in Jc]  # (nv, k) generalized force of unit edge forces
        for i, J in enumerate(Jc):
            C[6 * i : 6 * i + 6] = J
            d0[6 * i : 6 * i + 6] = -bc[i]
        C[mc - 6 :] = M[:6]
        d0[mc - 6 :] = -h[:6]
        G = JE[0] if len(JE) == 1 else np.hstack(JE)  # (nv, nb)
        G_b = G[:6]
        # Best v' given beta (min 1/2 v'^T H_v v' - g^T v' s.t. C v' = d0 + D beta), by the
        # Schur complement S = C H_v^-1 C^T: with lam0 = S^-1 (C H_v^-1 g - d0),
        # v' = v0 + V beta, v0 = H_v^-1 (g - C^T lam0), V = H_v^-1 C^T S^-1[:, base] G_b;
        # substituted, the cost is 1/2 beta^T G_b^T S^-1[base, base] G_b beta
        # - lam0[base]^T G_b beta + const.
        U, info = dpotrf(Hv, 0, 1)  # H_v = U^T U
        Y = dtrtrs(U, C.T, 0, 1)[0]  # U^-T C^T
        y_g = dtrtrs(U, fv, 0, 1)[0]  # U^-T g
        S = Y.T @ Y
        rhs = qp.rhs  # [C H_v^-1 g - d0, E_base]
        rhs[:, 0] = Y.T @ y_g - d0
        T = dposv(S, rhs, 0, 0, 0)[1]
        lam0, Sb = T[:, 0], T[:, 1:]
        v0 = dtrtrs(U, y_g - Y @ lam0, 0, 0)[0]
        V = dtrtrs(U, Y, 0, 0)[0] @ (Sb @ G_b)  # H_v^-1 C^T S^-1[:, base] G_b

        stamps.append(perf_counter())
        # ---- The reduced QP over beta: 1/2 beta^T H beta + f^T beta.
        H, f = qp.H, qp.f
        H[:] = G_b.T @ (Sb[mc - 6 :] @ G_b)
        f[:] = -(G_b.T @ lam0[mc - 6 :])
        # CoM: m a_com = F_W beta + m g (Newton), cost 1/2 w |F_W beta / m + g - a_c|^2.
        F_W = np.hstack([R_WS[s] @ self._E[3:] for s in stance])
        w_m = cfg.com_weight / self._mass
        H += (w_m / self._mass) * (F_W.T @ F_W)
        f += w_m * (F_W.T @ (self._gravity - a_com))
        for i, s in enumerate(stance):
            qp.H_diag[i * self._k : (i + 1) * self._k] += cfg.force_weight / (
                weights[s] + cfg.share_floor
            )
        # Torque rows: tau_j = M_j v' + h_j - G_j beta = tau0 + A beta.
        tau0 = M[6:] @ v0 + h[6:]
        qp.A[:] = M[6:] @ V - G[6:]
        qp.bu[nb:] = self._limits_v - tau0
        qp.bl[nb:] = -self._limits_v - tau0
        if self.qp_recorder is not None:  # benchmarks/bench_qp.py: the QP in both forms
            Hb = H - G_b.T @ (Sb[mc - 6 :] @ G_b)
            self.qp_recorder(
                {
                    "H": H.copy(), "f": f.copy(), "A": qp.A.copy(), "bu": qp.bu.copy(),
                    "bl": qp.bl.copy(), "Hb": Hb, "fb": f + G_b.T @ lam0[mc - 6 :],
                    "Hv": Hv.copy(), "g": fv.copy(), "C": C.copy(), "d0": d0.copy(), "G": G.copy(),
                    "M": M.copy(), "h": h.copy(), "limits_v": self._limits_v.copy(),
                }
            )  # fmt: skip

        stamps.append(perf_counter())
        beta, status, iterations = self._daqp_solve(qp)
        stamps.append(perf_counter())
        sol.solve_us = 1e6 * (stamps[-1] - stamps[-2])
        sol.status, sol.iterations = status, iterations
        sol.stance, sol.mode, sol.M, sol.h, sol.Jc, sol.bias = stance, mode, M, h, Jc, bc
        if status >= 1:
            vdot = v0 + V @ beta
            u = (tau0 + qp.A @ beta)[self._vj]
            np.minimum(np.maximum(u, -self._limits), self._limits, out=u)
            sol.solver = SOLVER_QP
            sol.beta = beta.copy()
            base = M[:6] @ vdot + h[:6] - G_b @ beta
            com_task = _norm(F_W @ beta / self._mass + self._gravity - a_com)
        else:
            u = u_last.copy()  # the last torques sent
            sol.solver = SOLVER_QP_FAILED
            sol.beta = np.zeros(nb)
            base = np.full(6, np.nan)
            com_task = float("nan")
        sol.failures = failures + (status < 1)
        sol.u = u
        stamps.append(perf_counter())
        self._stage_stamps.append(stamps)
        sol.task = np.array(
            [
                _norm(e_com),  # com_error
                e_com[0],  # com_error_x
                e_com[1],  # com_error_y
                ref["p_WCm"][0],  # com_desired_x
                ref["p_WCm"][1],  # com_desired_y
                com_task,  # com_accel_task_error
                _norm(e_P),  # pelvis_orientation_error
                _norm(e_T),  # torso_orientation_error
                _norm(e_sw[3:]),  # swing_sole_error
                _norm(e_sw[:3]),  # swing_sole_rotation_error
                _norm(base),  # base_residual
            ]
        )

    def _daqp_solve(self, qp: _ModeQp):
        """(x, exit flag, iterations) of the mode's QP, solved cold (no active set kept
        from an earlier solve, which may have been another simulator's)."""
        xs, _, flag, info = daqp.solve(
            qp.H, qp.f, qp.A, qp.bu, qp.bl, qp.sense, **self._daqp_settings
        )
        return xs, int(flag), int(info["iterations"])

    def _references(self, desired, R_WS, p_WS, stance, swing) -> dict:
        """Commanded p_WCm, orientation errors (functions of the measured R) and the swing
        sole's pose, by FK of q_d with the base anchored at the stance soles, each made
        level (``robot.model.level_pose``: the measured origin and heading, flat).

        In double support the two anchors are blended by the desired posture's own load
        shares (where its CoM lies between its sole centres), not the measured CoM's: a
        blend by the measured CoM closes a loop (the CoM moves toward a foot, the
        reference anchored at that foot weighs more, and where the posture does not fit
        both feet exactly that reference lies further out) that walked a CoM off the
        polygon's edge (seed 7, 9th step)."""
        plant, ctx = self._plant, self._context_d
        q = self._q_d_full
        q[self._qi] = desired[: self._n]
        plant.SetPositions(ctx, q)
        p_PCm = plant.CalcCenterOfMassPositionInWorld(ctx, self._instances)
        X_PS = [self._soles[s].CalcPoseInWorld(ctx) for s in SIDES]
        R_PS = {s: X.rotation().matrix() for s, X in zip(SIDES, X_PS, strict=True)}
        p_PS = {s: X.translation() for s, X in zip(SIDES, X_PS, strict=True)}
        R_PT = plant.EvalBodyPoseInWorld(ctx, self._torso).rotation().matrix()
        weights = _shares_between(p_PS["left"], p_PS["right"], p_PCm, stance)
        p_WCm = np.zeros(3)
        R_WP_d = []  # (weight, R_WP_d) per anchor
        X_WP_main = None  # (R_WP, p_WP) of the main anchor
        for s, w in weights.items():
            if w <= 0.0:
                continue
            R_WP, p_WP = level_anchor(R_WS[s], p_WS[s], R_PS[s], p_PS[s])
            p_WCm += w * (R_WP @ p_PCm + p_WP)
            R_WP_d.append((w, R_WP))
            if X_WP_main is None or w > 0.5:
                X_WP_main = (R_WP, p_WP)

        def e_P(R_WP):
            return sum(w * rotation_error(R @ R_WP.T) for w, R in R_WP_d)

        def e_T(R_WT):
            return sum(w * rotation_error(R @ R_PT @ R_WT.T) for w, R in R_WP_d)

        out = {"p_WCm": p_WCm, "e_P": e_P, "e_T": e_T, "anchors": weights}
        if swing is not None:
            R_WP, p_WP = X_WP_main
            out["p_WSw"] = R_WP @ p_PS[swing] + p_WP
            out["R_WSw"] = R_WP @ R_PS[swing]
        return out

    # ---------------------------------------------------------------- outputs
    def _calc_diagnostics(self, context, output) -> None:
        """The last solve's torques judged at this context's estimated state."""
        x = self._state_port.Eval(context)
        sol = self._recorded(context, x)
        if sol.stance and not sol.held:  # at the estimate solved from: the solve's own
            sol.M, sol.h, sol.Jc, sol.bias = self._unpacked(context, sol.stance)
        elif sol.stance:
            self._plant.SetPositionsAndVelocities(self._context, x)
            sol.M, sol.h, sol.Jc, sol.bias = self._contact_dynamics(x[self._nq :], sol.stance)
        output.SetFromVector(self.diagnostics_vector(sol))

    def _contact_dynamics(self, v: np.ndarray, stance: tuple) -> tuple:
        """(M, h = C v - tau_g + D v, J_V_WS_S and J'_S v of each stance sole) at the
        state already set in the scratch context (velocities ``v``)."""
        plant, ctx, world, soles = self._plant, self._context, self._world, self._soles
        M = plant.CalcMassMatrix(ctx)
        h = plant.CalcBiasTerm(ctx) - plant.CalcGravityGeneralizedForces(ctx) + self._damping * v
        jac, bias = plant.CalcJacobianSpatialVelocity, plant.CalcBiasSpatialAcceleration
        Jc = tuple(jac(ctx, _kV, soles[s], _ZERO3, world, soles[s]) for s in stance)
        bc = tuple(bias(ctx, _kV, soles[s], _ZERO3, world, soles[s]).get_coeffs() for s in stance)
        return M, h, Jc, bc

    def implied_wrenches(self, sol: QpSolution) -> dict:
        """side -> F_S (6): the contact wrench at So, in S, that the output torques imply
        with the stance soles held still (constrained forward dynamics:
        ``M v' + h = B u + sum J_S^T F_S``, ``J_S v' + J'_S v = 0``); zero off stance."""
        out = {s: np.zeros(6) for s in SIDES}
        if not sol.stance:
            return out
        nv, m = self._nv, 6 * len(sol.stance)
        Jc = np.vstack(sol.Jc)
        K = np.zeros((nv + m, nv + m))
        K[:nv, :nv], K[:nv, nv:], K[nv:, :nv] = sol.M, -Jc.T, Jc
        rhs = np.zeros(nv + m)
        rhs[6 + self._vj] = sol.u
        rhs[:nv] -= sol.h
        rhs[nv:] = -np.concatenate(sol.bias)
        F = np.linalg.solve(K, rhs)[nv:]
        for i, s in enumerate(sol.stance):
            out[s] = F[6 * i : 6 * i + 6]
        return out

    def diagnostics_vector(self, sol: QpSolution) -> np.ndarray:
        """The ``diagnostics`` output (DIAGNOSTIC_NAMES) of one solution."""
        out = np.zeros(len(DIAGNOSTIC_NAMES))
        wrenches = self.implied_wrenches(sol)
        all_ok = bool(sol.stance)
        for i, side in enumerate(SIDES):
            block = out[i * _NF : (i + 1) * _NF]
            F = wrenches[side]
            block[:6] = F
            in_stance = side in sol.stance
            cop_x, cop_y, margin, ratio, _ = foot_feasibility(F, self._mu)
            ok = stance_wrench_feasible(F, self._mu)
            if in_stance:
                block[6:10] = cop_x, cop_y, margin, ratio
            block[10] = float(in_stance)
            block[11] = float(ok or not in_stance)
            all_ok &= bool(block[11])
        out[_I["residual"]] = sol.task[_TASK_RESIDUAL] if len(sol.task) else np.nan
        out[_I["feasible"]] = float(all_ok)
        out[_I["solver"]] = sol.solver
        out[_I["clamped_joints"]] = float(np.count_nonzero(np.abs(sol.u) >= self._limits - 1e-9))
        out[_I["qp_status"]] = sol.status
        out[_I["qp_iterations"]] = sol.iterations
        out[_I["qp_solve_failures"]] = sol.failures
        out[_I["qp_solve_us"]] = sol.solve_us
        out[_I["qp_held"]] = float(sol.held)
        if len(sol.task):
            out[_TASK_SLICE] = sol.task
        return out


def _shares_between(pl, pr, p_com, stance: tuple) -> dict:
    """side -> share: where p_com's (x, y) lies from pr (left share 0) to pl (1), clipped."""
    if len(stance) == 1:
        return {stance[0]: 1.0}
    dx, dy = pl[0] - pr[0], pl[1] - pr[1]
    t = ((p_com[0] - pr[0]) * dx + (p_com[1] - pr[1]) * dy) / (dx * dx + dy * dy)
    t = min(max(float(t), 0.0), 1.0)
    return {"left": t, "right": 1.0 - t}

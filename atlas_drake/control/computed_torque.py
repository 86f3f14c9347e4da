"""ComputedTorqueController: contact-consistent computed torque for floating-base Atlas.

The thesis' law ``tau = M (q''_d + Kd e' + Kp e) + C q' + g - J^T F`` made exact for a
robot that stands on its feet instead of being bolted to the world. Each tick:

1. v' from joint PD made consistent with the stance soles
   (``control.acceleration.ConsistentAcceleration``).
2. ``tau_id = M v' + C v - tau_g`` by Drake's recursive inverse dynamics.
3. Contact forces: the 6 unactuated (base) rows of ``tau_id`` must come from the
   ground; ``control.wrench.WrenchDistributor`` finds non-negative edge forces on the
   stance soles' friction pyramids that give them. When it leaves a residual larger
   than ``feasibility_tolerance``, the accelerations are re-projected onto what the
   feasible contact wrench can give.
4. ``u = (tau_id - sum_feet J_S^T F_S)`` on the actuated rows, clamped to the effort
   limits.

Mode ``pd_gravity`` (the baseline the thesis argues against) applies
``u = diag(M_nominal) (Kp e + Kd e') + gravity compensation``, the gravity torques
being computed with the same contact-force distribution (v' = 0, v = 0); it has no
mass-matrix coupling, no Coriolis terms and no acceleration feedforward.

Frames: W world; S the sole frame of a foot, origin So at the centre of the sole's
contact rectangle. Spatial vectors are Drake's ``[rotational; translational]``.
"""

from collections import deque
from time import perf_counter

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces
from scipy.linalg.blas import dgemv

from atlas_drake.control.acceleration import ConsistentAcceleration, joint_gains_by_mode
from atlas_drake.control.config import ControllerConfig
from atlas_drake.control.ports import declare_controller_ports
from atlas_drake.control.wrench import (
    DIAGNOSTIC_NAMES,
    ContactSolution,
    WrenchDistributor,
    diagnostics_vector,
)
from atlas_drake.robot.contact import SIDES, STANCE_SIDES, left_load_share
from atlas_drake.robot.model import AtlasModel
from atlas_drake.robot.systems import NoWitnessLeafSystem

#: How many tick times ``TickTimer.times_us`` keeps.
TICK_HISTORY = 200_000
_kV = JacobianWrtVariable.kV
_ZERO3 = np.zeros(3)


class TickTimer:
    """Wall time of each controller tick [us], most recent last (a diagnostic of the
    machine, not of the simulation: it is kept outside the Context on purpose)."""

    def __init__(self, history: int = TICK_HISTORY):
        self.times_us: deque = deque(maxlen=history)
        self._start = 0.0

    def start(self) -> None:
        self._start = perf_counter()

    def stop(self) -> None:
        self.times_us.append(1e6 * (perf_counter() - self._start))


class PdGravityBaseline:
    """The ``pd_gravity`` feedback: ``diag(M_nominal) [Kp Kd] [e; e']`` per support mode."""

    def __init__(self, plant: MultibodyPlant, model: AtlasModel, config, q_nominal):
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, q_nominal)
        self._m_diag = np.diag(plant.CalcMassMatrix(context))[model.v_index].copy()
        self._gains = joint_gains_by_mode(model, config)

    def feedback(self, mode: int, error: np.ndarray) -> np.ndarray:
        """Joint torques (30) [N m] for the error [e; e'] (60) in actuator order."""
        return self._m_diag * (self._gains[mode] @ error)


class ComputedTorqueController(NoWitnessLeafSystem):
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
        self.timer = TickTimer()
        self._plant = plant
        self._context = plant.CreateDefaultContext()  # scratch: set from the input each tick
        self._forces = MultibodyForces(plant)
        self._world = plant.world_frame()
        self._sole_frames = {s: model.sole_frame(plant, s) for s in SIDES}
        # The stance sole frames of each support mode, in SIDES order.
        self._stance_frames = {
            int(mode): tuple(self._sole_frames[s] for s in sides)
            for mode, sides in STANCE_SIDES.items()
        }
        nv, nq, n = plant.num_velocities(), plant.num_positions(), len(model.joint_names)
        base = np.setdiff1d(np.arange(nv), model.v_index)
        if len(base) != 6 or not np.array_equal(base, np.arange(6)):
            raise ValueError("expected the floating base's 6 velocities first in v")
        self._qv_in_x = np.concatenate([model.q_index, nq + model.v_index])
        self._vj_from_actuator = model.v_index - 6  # actuator order -> joint rows of v
        self._instances = [model.instance]
        self._limits = model.effort_limits * config.effort_limit_scale
        self._neg_limits = -self._limits
        self._accelerations = ConsistentAcceleration(plant, model, config)
        self._wrenches = WrenchDistributor(config, nv)
        self._E = self._wrenches.edge_wrenches
        self._mu = config.friction_pyramid_mu
        self._tolerance = config.feasibility_tolerance
        self._baseline = (
            PdGravityBaseline(plant, model, config, q_nominal)
            if config.mode == "pd_gravity"
            else None
        )

        declare_controller_ports(
            self,
            nq,
            nv,
            n,
            lambda: ContactSolution(n),
            "contact-consistent torques",
            len(DIAGNOSTIC_NAMES),
        )

    @property
    def tick_times_us(self) -> deque:
        """Wall time of each tick (one solve of the cache entry) [us], most recent last."""
        return self.timer.times_us

    # ------------------------------------------------------------------ solve
    # Cost of a tick: with operands of 6 to 36 entries, the per-call overhead of each
    # numpy operation (2-9 us here) outweighs its arithmetic, so the hot path keeps
    # calls few and cheap (see the BLAS calling convention in ``control.wrench``) and
    # makes its Drake calls directly.
    def _calc_solution(self, context, value) -> None:
        self.timer.start()
        self._solve(context, value.get_mutable_value())
        self.timer.stop()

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

        if self._baseline is not None:
            tau = -plant.CalcGravityGeneralizedForces(ctx)
        else:
            accel = self._accel_port.Eval(context) if self._accel_port.HasValue(context) else None
            vdot = self._accelerations.accelerations(ctx, x, desired, accel, mode, Js, frames)
            plant.CalcForceElementsContribution(ctx, self._forces)
            tau = plant.CalcInverseDynamics(ctx, vdot, self._forces)

        share = self._left_share() if len(stance) == 2 else 0.0
        JEjT = self._wrenches.distribute(tau[:6], Js, stance, share, sol)  # joint cols of E^T J
        if sol.solver == 1 and sol.residual > self._tolerance:
            tau = self._accelerations.reproject(ctx, tau, Js, sol)
        # u = tau_j - sum_feet J_S,j^T F_S (overwriting our tau), in actuator order.
        u = dgemv(-1.0, JEjT, sol.beta, 1.0, tau[6:], 0, 1, 0, 1, 1, 1)[self._vj_from_actuator]
        if self._baseline is not None:
            u += self._baseline.feedback(mode, desired - x[self._qv_in_x])
        sol.u_raw = u
        np.minimum(np.maximum(u, self._neg_limits), self._limits, out=sol.u)

    def _left_share(self) -> float:
        """The left foot's load share (``robot.contact.left_load_share``) in the tick's
        plant context."""
        ctx, world = self._context, self._world
        points = self._plant.CalcPointsPositions  # p_WSo (3, 1): cheaper than the pose
        p_left = points(ctx, self._sole_frames["left"], _ZERO3, world)[:, 0]
        p_right = points(ctx, self._sole_frames["right"], _ZERO3, world)[:, 0]
        com = self._plant.CalcCenterOfMassPositionInWorld(ctx, self._instances)
        return left_load_share(p_left, p_right, com)

    # ---------------------------------------------------------------- outputs
    def _calc_actuation(self, context, output) -> None:
        output.SetFromVector(self._solution.Eval(context).u)

    def _calc_diagnostics(self, context, output) -> None:
        sol = self._solution.Eval(context)
        output.SetFromVector(
            diagnostics_vector(sol, self._E, self._mu, self._tolerance, self._limits)
        )

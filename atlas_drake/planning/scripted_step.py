"""ScriptedStep: one scripted step with no learning, the controller's exam.

From the nominal stance: shift the CoM over the centre of the stance sole (target
posture by ``PostureSolver`` with both soles where they are), let the force
distribution unload the other foot, switch to single support, move the swing sole
on the computed path (lift, forward, lower to ``landing_depth`` below the floor, then probe further
down), wait for touch-down *confirmed by contact force*, switch back to double support
with the targets re-anchored to the measured landed posture, and shift the CoM back
to the middle of the two sole centres. Then stand.

The discrete update (``period``) advances the phases from the measured state and
contact forces; the outputs are the current motion evaluated at the context time,
so ``desired_state`` is smooth at the controller's rate.
"""

from enum import IntEnum

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.systems.framework import EventStatus

from atlas_drake.kinematics.motion import Hold, JointPath, PostureShift
from atlas_drake.kinematics.posture import PostureSolver, PostureTasks, sole_poses, swing_joint_path
from atlas_drake.planning.config import LoadTransferConfig
from atlas_drake.robot.contact import SupportMode, other_side, single_support, touched_down
from atlas_drake.robot.cycle import PLANNING, event_offset
from atlas_drake.robot.model import AtlasModel, foot_normal_forces
from atlas_drake.robot.systems import NoWitnessLeafSystem


class StepPhase(IntEnum):
    START = 0
    SHIFT_TO_STANCE = 1  # double support, CoM toward the stance sole centre
    SWING = 2  # single support, swing sole on its path
    WAIT_TOUCHDOWN = 3  # single support, swing sole held just below the floor
    SHIFT_BACK = 4  # double support, CoM back between the feet
    STAND = 5  # done
    FAILED = 6  # touch-down not confirmed in time; holding double support


class _StepState:
    """The step's mutable plan (abstract state)."""

    def __init__(self, motion, phase=StepPhase.START, mode=SupportMode.DOUBLE):
        self.motion = motion
        self.phase = phase
        self.mode = mode
        self.phase_start = 0.0
        self.touchdown_time = np.nan
        self.swing_force = 0.0  # swing-foot normal force at the last update [N]


class ScriptedStep(NoWitnessLeafSystem):
    """One scripted step (see the module docstring).

    Input ports: ``estimated_state`` (73, plant state), ``contact_results``
    (ContactResults). Output ports: ``desired_state`` (60: q_d, v_d actuator order
    [rad, rad/s]), ``desired_acceleration`` (30 [rad/s^2]), ``support_mode`` (1,
    ``SupportMode``), ``step_status`` (3: phase ``StepPhase``, touch-down time [s]
    or NaN, swing-foot normal force [N]).
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        model: AtlasModel,
        q_nominal: np.ndarray,
        config: LoadTransferConfig,
        period: float = 0.01,
    ):
        super().__init__()
        self._plant, self._model, self._config = plant, model, config
        self._context = plant.CreateDefaultContext()
        self._solver = PostureSolver(plant, model)
        self._swing_plan = config.swing
        self._stance = config.stance_foot
        self._swing = other_side(self._stance)
        self._single = single_support(self._stance)
        n = len(model.joint_names)
        nx = plant.num_positions() + plant.num_velocities()
        self._state_port = self.DeclareVectorInputPort("estimated_state", nx)
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults())
        )
        self._plan = self.DeclareAbstractState(
            AbstractValue.Make(_StepState(Hold(q_nominal[model.q_index])))
        )
        self.DeclareVectorOutputPort("desired_state", 2 * n, self._calc_desired_state)
        self.DeclareVectorOutputPort("desired_acceleration", n, self._calc_desired_acceleration)
        self.DeclareVectorOutputPort("support_mode", 1, self._calc_support_mode)
        self.DeclareVectorOutputPort("step_status", 3, self._calc_status)
        self.DeclarePeriodicUnrestrictedUpdateEvent(  # the PLANNING phase (robot.cycle)
            period, event_offset(period, plant.time_step(), PLANNING), self._update
        )
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)  # the first tick

    # ------------------------------------------------------------ outputs
    def _calc_desired_state(self, context, output):
        q, v, _ = self._plan_of(context).motion.eval(context.get_time())
        output.SetFromVector(np.concatenate([q, v]))

    def _calc_desired_acceleration(self, context, output):
        output.SetFromVector(self._plan_of(context).motion.eval(context.get_time())[2])

    def _calc_support_mode(self, context, output):
        output.SetFromVector([float(self._plan_of(context).mode)])

    def _calc_status(self, context, output):
        plan = self._plan_of(context)
        output.SetFromVector([float(plan.phase), plan.touchdown_time, plan.swing_force])

    def _plan_of(self, context) -> _StepState:
        return context.get_abstract_state(int(self._plan)).get_value()

    # ------------------------------------------------------------- update
    def _update(self, context, state):
        t = context.get_time()
        plan = self._plan_of(context)
        x = self._state_port.Eval(context)
        plant, ctx = self._plant, self._context
        plant.SetPositionsAndVelocities(ctx, x)
        q_meas = plant.GetPositions(ctx)
        forces = foot_normal_forces(plant, self._contact_port.Eval(context), self._model)
        cfg, qi = self._config, self._model.q_index
        new = None
        if plan.phase == StepPhase.START:
            target = self._com_over(q_meas, (self._stance,))
            motion = PostureShift(plan.motion.q_end, target[qi], t, cfg.shift_duration)
            new = _StepState(motion, StepPhase.SHIFT_TO_STANCE, SupportMode.DOUBLE)
        elif plan.phase == StepPhase.SHIFT_TO_STANCE:
            if t >= plan.motion.end_time + cfg.settle_duration:
                motion = self._swing_motion(q_meas, plan.motion.q_end, t)
                new = _StepState(motion, StepPhase.SWING, self._single)
        elif plan.phase == StepPhase.SWING:
            if t >= plan.phase_start + cfg.swing.duration:
                new = _StepState(plan.motion, StepPhase.WAIT_TOUCHDOWN, self._single)
        lowering = plan.phase == StepPhase.WAIT_TOUCHDOWN or (
            plan.phase == StepPhase.SWING and t > plan.phase_start + 0.5 * cfg.swing.duration
        )
        if touched_down(forces[self._swing], cfg.swing.touchdown_force, lowering):
            # Touch-down confirmed: re-anchor on the landed posture, shift back.
            target = self._com_over(q_meas, ("left", "right"))
            motion = PostureShift(q_meas[qi], target[qi], t, cfg.shift_duration)
            new = _StepState(motion, StepPhase.SHIFT_BACK, SupportMode.DOUBLE)
            new.touchdown_time = t
        elif plan.phase == StepPhase.WAIT_TOUCHDOWN and t > plan.motion.end_time:
            new = _StepState(Hold(q_meas[qi]), StepPhase.FAILED, SupportMode.DOUBLE)
        elif plan.phase == StepPhase.SHIFT_BACK and t >= plan.motion.end_time:
            new = _StepState(Hold(plan.motion.q_end), StepPhase.STAND, SupportMode.DOUBLE)
            new.touchdown_time = plan.touchdown_time
        if new is None:  # same phase: a copy that records this update's force
            new = _StepState(plan.motion, plan.phase, plan.mode)
            new.phase_start, new.touchdown_time = plan.phase_start, plan.touchdown_time
        else:
            new.phase_start = t
            if np.isnan(new.touchdown_time):
                new.touchdown_time = plan.touchdown_time
        new.swing_force = forces[self._swing]
        state.get_mutable_abstract_state(int(self._plan)).set_value(new)
        return EventStatus.Succeeded()

    def _com_over(self, q_meas: np.ndarray, sides) -> np.ndarray:
        """Posture with both soles where they are and the CoM over the sides' centres."""
        soles = sole_poses(self._plant, self._context, self._model)
        target = np.mean([soles[s].translation()[:2] for s in sides], axis=0)
        return self._solver.solve(q_meas, PostureTasks(soles, target))

    def _swing_motion(self, q_meas: np.ndarray, q_body: np.ndarray, t0: float) -> JointPath:
        """The swing leg's joint path (``kinematics.swing_joint_path``), body held."""
        cfg, model = self._config, self._model
        soles = sole_poses(self._plant, self._context, model)
        q = q_meas.copy()
        q[model.q_index] = q_body
        land = soles[self._swing].translation() + np.array([cfg.step_forward, 0.0, 0.0])
        return swing_joint_path(
            self._solver, model, q, soles[self._stance], self._stance, land, self._swing_plan, t0
        )

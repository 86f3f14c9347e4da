"""GaitPlanner: the thesis' static gait cycle, with three approximate-Q-learning agents.

A thin LeafSystem over named parts:
- ``planning.phases.GaitCycle``: the phase machine (SETTLE, SHIFT, CONVERGE, SWING,
  REANCHOR, FINAL_SHIFT, STAND, STOPPED), one tick of a ``Plan`` value;
- ``planning.com_driver.ComDriver``: the acting agent's moves, rewards and checks;
- ``planning.action_maps``: how an action becomes joint targets;
- ``planning.plan``: the plan value, its records and the status names.

All of the planner's state is in its Context (abstract state): the plan (with the
phase changes, touch-downs and episodes it recorded), the three agents (weights and
visit counts, learning online) and the random generator of its decisions. Two
simulators of one diagram, or a re-initialised one, share nothing.
"""

import copy
from dataclasses import is_dataclass

import numpy as np
from pydrake.common.containers import namedview
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import EventStatus

from atlas_drake.kinematics.posture import PostureError, PostureSolver
from atlas_drake.planning.action_maps import make_action_map
from atlas_drake.planning.com_driver import ComDriver
from atlas_drake.planning.config import GaitConfig
from atlas_drake.planning.footsteps import FootstepError, FootstepPlan
from atlas_drake.planning.phases import GaitCycle
from atlas_drake.planning.plan import PLANNER_STATUS_NAMES, GaitPhase, Plan
from atlas_drake.planning.robot_view import RobotView
from atlas_drake.robot.cycle import PLANNING, event_offset
from atlas_drake.robot.model import AtlasModel
from atlas_drake.robot.systems import NoWitnessLeafSystem
from atlas_drake.safety.config import SafetyConfig
from atlas_drake.safety.status import SAFETY_STATUS_NAMES
from atlas_drake.safety.system import SafetyStatus
from atlas_drake.sensing.fault_monitor import message as fault_message

#: The ``planner_status`` vector by name: ``PlannerStatus(vector).steps_completed``.
PlannerStatus = namedview("PlannerStatus", PLANNER_STATUS_NAMES)


class Learners:
    """The agents (name -> ApproximateQAgent) and the generator of the planner's random
    choices: abstract state of the planner, copied with the Context.

    Copy on write: the framework copies the planner's state at every tick (an
    unrestricted update works on a copy), and the agents change only when an action
    ends. A copy therefore shares the agents and the generator with its original, and
    whichever of the two is then asked for them (``agents``, ``rng``) copies them first.
    """

    def __init__(self, agents: dict, rng: np.random.Generator):
        self._agents, self._rng, self._shared = agents, rng, False

    def __deepcopy__(self, memo):
        self._shared = True  # neither may now change what the other holds
        copied = Learners(self._agents, self._rng)
        copied._shared = True
        return copied

    def _own(self) -> None:
        if self._shared:
            # The agents' lists of numbers are copied as flat lists (their items are
            # immutable), 20x cheaper than a generic deep copy.
            self._agents = {name: _copy_agent(a, {}) for name, a in self._agents.items()}
            self._rng = copy_generator(self._rng)
            self._shared = False

    @property
    def agents(self) -> dict:
        """name -> ApproximateQAgent, this value's own (changing them changes no copy)."""
        self._own()
        return self._agents

    @property
    def rng(self) -> np.random.Generator:
        """The planner's generator, this value's own."""
        self._own()
        return self._rng


def copy_generator(rng: np.random.Generator) -> np.random.Generator:
    """An independent generator in the same state as ``rng`` (the same stream follows):
    3x cheaper than ``copy.deepcopy``, which pickles the bit generator."""
    bit_generator = type(rng.bit_generator)(0)
    bit_generator.state = rng.bit_generator.state
    return np.random.Generator(bit_generator)


def _copy_agent(agent, memo):
    new = copy.copy(agent)
    for name, value in vars(agent).items():
        if isinstance(value, np.random.Generator):
            setattr(new, name, copy_generator(value))
        elif isinstance(value, list) and (not value or isinstance(value[0], (int, float))):
            setattr(new, name, list(value))  # a flat list of numbers
        elif is_dataclass(value) and value.__dataclass_params__.frozen:
            pass  # immutable: shared
        else:
            setattr(new, name, copy.deepcopy(value, memo))
    return new


class GaitPlanner(NoWitnessLeafSystem):
    """The gait cycle and the three learning agents (see the module docstring).

    Input ports:
    - ``estimated_state`` (nq + nv): plant state [m, rad, m/s, rad/s].
    - ``safety_status`` (``len(SAFETY_STATUS_NAMES)``): the safety system's status.
    - ``foot_normal_forces`` (2): the ground's normal force on the left and the right
      foot [N] (from the foot force-torque sensors, or exact): for touch-down.
    - ``sensor_fault`` (3, optional: may be left unconnected): the
      ``sensing.monitor.FaultMonitor``'s [code, index, since]; on a fault the planner
      stops (STOPPED, the commanded posture held) with the fault as its message.

    Output ports (from the state: no direct feedthrough):
    - ``proposed_joint_targets`` (60): q_d then v_d of the 30 joints, actuator order
      [rad, rad/s].
    - ``support_mode`` (1): ``SupportMode``.
    - ``planner_status`` (``len(PLANNER_STATUS_NAMES)``): see PLANNER_STATUS_NAMES.
    - ``footstep_plan`` (``planning.footsteps.FootstepPlan``): the footholds of the
      walk, planned at initialization from the measured soles.

    ``agents`` and ``rng`` are the initial value of the learners' state (deep-copied
    into each new context); ``set_learners`` replaces them in one context.
    ``force_noise``: the standard deviation of the ``foot_normal_forces`` readings [N];
    touch-down needs at least ``robot.contact.TOUCHDOWN_NOISE_SIGMAS`` of it
    (``robot.contact.touchdown_threshold``).
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        model: AtlasModel,
        q_nominal: np.ndarray,
        config: GaitConfig,
        safety_config: SafetyConfig,
        agents: dict,
        rng: np.random.Generator,
        *,
        force_noise: float,
    ):
        super().__init__()
        self._plant, self._model, self._config = plant, model, config
        self._view = view = RobotView(plant, model)
        solver = PostureSolver(plant, model)
        pelvis_z = _pelvis_height(plant, model, q_nominal)
        action_map = make_action_map(
            config.action_map, plant, model, q_nominal, solver, pelvis_z, config
        )
        self._driver = ComDriver(view, action_map, config, safety_config)
        self._cycle = GaitCycle(
            view, solver, self._driver, config, safety_config, q_nominal, pelvis_z, force_noise
        )
        n = len(model.joint_names)
        nx = plant.num_positions() + plant.num_velocities()
        self._state_port = self.DeclareVectorInputPort("estimated_state", nx)
        self._status_port = self.DeclareVectorInputPort("safety_status", len(SAFETY_STATUS_NAMES))
        self._forces_port = self.DeclareVectorInputPort("foot_normal_forces", 2)
        self._fault_port = self.DeclareVectorInputPort("sensor_fault", 3)
        self._plan = self.DeclareAbstractState(
            AbstractValue.Make(Plan(GaitPhase.SETTLE, np.array(q_nominal), np.zeros(n)))
        )
        self._learners = self.DeclareAbstractState(
            AbstractValue.Make(Learners(copy.deepcopy(agents), copy.deepcopy(rng)))
        )
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        # Each tick in the PLANNING phase (robot.cycle): from the estimate of the state at
        # the tick, before the controller's solve for it.
        self.DeclarePeriodicUnrestrictedUpdateEvent(
            config.planner_period,
            event_offset(config.planner_period, plant.time_step(), PLANNING),
            self._update,
        )
        plan_ticket = {self.abstract_state_ticket(self._plan)}
        self.DeclareVectorOutputPort(
            "proposed_joint_targets", 2 * n, self._calc_targets, prerequisites_of_calc=plan_ticket
        )
        self.DeclareVectorOutputPort(
            "support_mode", 1, self._calc_mode, prerequisites_of_calc=plan_ticket
        )
        self.DeclareAbstractOutputPort(
            "footstep_plan",
            lambda: AbstractValue.Make(FootstepPlan((), ())),
            self._calc_footsteps,
            prerequisites_of_calc=plan_ticket,
        )
        self.DeclareVectorOutputPort(
            "planner_status",
            len(PLANNER_STATUS_NAMES),
            self._calc_status,
            prerequisites_of_calc=plan_ticket,
        )

    @property
    def touchdown_force(self) -> float:
        """The swing foot's normal force that confirms touch-down [N]: the configured
        ``swing.touchdown_force`` or five sigma of the force readings' noise."""
        return self._cycle.touchdown_force

    # ------------------------------------------------------------ the context
    def plan(self, context) -> Plan:
        """The phase machine's state in a (planner) context: phase, steps_completed,
        phase_log, steps_log, episodes, ..."""
        return context.get_abstract_state(int(self._plan)).get_value()

    def footsteps(self, context):
        """The walk's ``FootstepPlan`` in a (planner) context (after initialization)."""
        return self.plan(context).footsteps

    def message(self, context) -> str:
        """Why the planner stopped ('' when it did not)."""
        return self.plan(context).message

    def agents(self, context) -> dict:
        """name -> ApproximateQAgent in a (planner) context, as they have learned so far:
        the Context's own objects (``Learners.agents`` first copies any a clone of the
        context still shares), so changing them changes this context's learners only."""
        return context.get_abstract_state(int(self._learners)).get_value().agents

    def set_learners(self, context, agents: dict, rng: np.random.Generator) -> None:
        """Puts (copies of) agents and a generator into a (planner) context."""
        value = Learners(copy.deepcopy(agents), copy.deepcopy(rng))
        context.get_mutable_abstract_state(int(self._learners)).set_value(value)

    # ---------------------------------------------------------------- outputs
    def _calc_targets(self, context, output):
        plan = self.plan(context)
        output.SetFromVector(np.concatenate([plan.q_cmd[self._model.q_index], plan.v_cmd]))

    def _calc_footsteps(self, context, output):
        output.set_value(self.plan(context).footsteps)

    def _calc_mode(self, context, output):
        output.SetFromVector([float(self.plan(context).mode)])

    def _calc_status(self, context, output):
        output.SetFromVector(self.plan(context).status_vector())

    # ---------------------------------------------------------------- updates
    def _initialize(self, context, state):
        x = self._state_port.Eval(context)
        self._view.set_measured(x)
        q = x[: self._plant.num_positions()].copy()
        plan = Plan(GaitPhase.SETTLE, q, np.zeros(len(self._model.joint_names)))
        plan.phase_start = context.get_time()
        try:
            plan.footsteps = self._cycle.footsteps()
        except FootstepError as e:
            plan.footsteps = FootstepPlan((), ())
            self._cycle.stop(plan, plan.phase_start, f"no footstep plan to the goal ({e})")
        self._cycle.finish(plan)
        state.get_mutable_abstract_state(int(self._plan)).set_value(plan)
        return EventStatus.Succeeded()

    def _update(self, context, state):
        """One tick. ``state`` is the framework's copy of the context's state: the
        learners in it are changed in place; the plan gets a new value."""
        t = context.get_time()
        x = self._state_port.Eval(context)
        status = SafetyStatus(self._status_port.Eval(context))
        self._view.set_measured(x)
        learners = state.get_mutable_abstract_state(int(self._learners)).get_mutable_value()
        # A new plan value: the one in the context is never modified in place.
        plan = copy.copy(self.plan(context))
        if plan.phase != GaitPhase.STOPPED and self._fault_port.HasValue(context):
            code, index, since = self._fault_port.Eval(context)
            if code > 0.5:  # an instrument the walk cannot trust: stop and stand
                names = self._model.joint_names
                self._cycle.stop(plan, t, fault_message(code, index, since, names))
                self._cycle.log_phase(plan, t)
        try:
            self._cycle.advance(
                plan,
                t,
                status.fallen > 0.5,
                status,
                lambda: self._swing_forces(context),
                learners,
            )
        except PostureError as e:
            # A swing, re-anchor or base placement with no solution: stop and stand.
            plan = copy.copy(self.plan(context))
            self._cycle.stop(plan, t, f"no posture for the targets ({e})")
            self._cycle.log_phase(plan, t)
        self._cycle.finish(plan)
        state.get_mutable_abstract_state(int(self._plan)).set_value(plan)
        return EventStatus.Succeeded()

    def _swing_forces(self, context) -> dict:
        """side -> ground normal force on that foot [N]."""
        left, right = self._forces_port.Eval(context)
        return {"left": float(left), "right": float(right)}


def _pelvis_height(plant, model, q) -> float:
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    return float(model.pelvis(plant).EvalPoseInWorld(ctx).translation()[2])

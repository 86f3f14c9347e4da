"""TargetSmoother: turns step-wise approved joint targets into a smooth desired state.

The planner changes its targets a small increment at a time (and the safety system
may hold them); the controller needs positions, velocities and accelerations that
are continuous and whose accelerations stay small, because with
the feet on the ground every joint acceleration is a whole-body acceleration that
the soles must be able to push for. Each joint follows the input through a
critically damped second-order filter,

    q'' = w^2 (u - q) - 2 w q',

whose closed-form solution for an input u held between updates is evaluated at the
context time, so the outputs are exact and smooth between the discrete updates. A
step of the input by d gives a peak acceleration of w^2 d; a ramp of speed V is
followed with a lag of 2 V / w and no acceleration.

(Not a Drake discrete filter or ``FirstOrderLowPassFilter``: the closed form is exact
at any time between the updates, so the controller's reads are smooth at any rate.)
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, ValueProducer

from atlas_drake.robot.cycle import CONTROL, event_offset
from atlas_drake.robot.model import AtlasModel
from atlas_drake.robot.systems import NoWitnessLeafSystem


class TargetSmoother(NoWitnessLeafSystem):
    """Critically damped second-order filter of the joint targets (module docstring).

    Input ports:
    - ``approved_joint_targets`` (60): q_d then v_d of the 30 joints, actuator order
      [rad, rad/s]; only q_d is followed (v_d is ignored: a held or vetoed target is
      just a position).
    - ``estimated_state`` (nq + nv): plant state; the filter starts at the measured
      joint positions, at rest.

    Output ports:
    - ``desired_state`` (60): filtered q, q' [rad, rad/s].
    - ``desired_acceleration`` (30): filtered q'' [rad/s^2].

    Discrete state (size 91): filter q (30), q' (30), held input u (30), time of the
    last update [s].

    Events: every ``period`` [s], in the ``robot.cycle.CONTROL`` phase, an unrestricted
    update takes the input (so the controller's solve at that instant, a discrete update,
    follows the approval of the same cycle); at initialization the filter starts at the
    measured joint positions, at rest.
    """

    def __init__(
        self,
        model: AtlasModel,
        natural_frequency: float,
        period: float,
        nq: int,
        time_step: float,
    ):
        super().__init__()
        n = len(model.joint_names)
        self._n, self._w, self._qi = n, float(natural_frequency), model.q_index
        self._input = self.DeclareVectorInputPort("approved_joint_targets", 2 * n)
        self._state_port = self.DeclareVectorInputPort(
            "estimated_state", nq + len(model.v_index) + 6
        )
        self._state = self.DeclareDiscreteState(3 * n + 1)
        # Takes the approved targets in the CONTROL phase (robot.cycle) of a plant of
        # ``time_step`` [s], those the safety system approved in the same cycle's PLANNING
        # phase. The updates are unrestricted, applied before the instant's discrete ones:
        # the controller's solve at the same instant (and its first, at initialization)
        # reads the filter just updated.
        self.DeclarePeriodicUnrestrictedUpdateEvent(
            period, event_offset(period, time_step, CONTROL), self._update
        )
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        # (q, q', q'') at the context time, computed once for both outputs.
        self._now = self.DeclareCacheEntry(
            description="filter output at the context time",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(np.zeros(3 * n)), calc=self._calc_now
            ),
            prerequisites_of_calc={self.xd_ticket(), self.time_ticket()},
        )
        ticket = {self._now.ticket()}
        self.DeclareVectorOutputPort(
            "desired_state", BasicVector(2 * n), self._calc_state, prerequisites_of_calc=ticket
        )
        self.DeclareVectorOutputPort(
            "desired_acceleration",
            BasicVector(n),
            self._calc_acceleration,
            prerequisites_of_calc=ticket,
        )

    def _initialize(self, context, state):
        q = self._state_port.Eval(context)[self._qi]
        n = self._n
        x = np.zeros(3 * n + 1)
        x[:n], x[2 * n : 3 * n], x[-1] = q, q, context.get_time()
        state.get_mutable_discrete_state(self._state).SetFromVector(x)
        return EventStatus.Succeeded()

    def _update(self, context, state):
        n, t = self._n, context.get_time()
        q, v, _ = self._evaluate(context, t)
        x = np.empty(3 * n + 1)
        x[:n], x[n : 2 * n] = q, v
        x[2 * n : 3 * n] = self._input.Eval(context)[:n]
        x[-1] = t
        state.get_mutable_discrete_state(self._state).SetFromVector(x)
        return EventStatus.Succeeded()

    def _evaluate(self, context, t: float):
        """(q, q', q'') at time t from the state at the last update."""
        x = context.get_discrete_state(self._state).value()
        n, w = self._n, self._w
        q0, v0, u, t0 = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[-1]
        tau = max(t - t0, 0.0)
        e0 = q0 - u
        c = v0 + w * e0
        decay = np.exp(-w * tau)
        e = (e0 + c * tau) * decay
        v = (v0 - w * c * tau) * decay
        a = (-2.0 * w * v0 - w * w * e0 + w * w * c * tau) * decay
        return u + e, v, a

    def _calc_now(self, context, value):
        q, v, a = self._evaluate(context, context.get_time())
        value.set_value(np.concatenate([q, v, a]))

    def _calc_state(self, context, output):
        output.SetFromVector(self._now.Eval(context)[: 2 * self._n])

    def _calc_acceleration(self, context, output):
        output.SetFromVector(self._now.Eval(context)[2 * self._n :])

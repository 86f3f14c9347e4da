"""FaultMonitor: the robot's watch over its instruments (the detectors of
``sensing.fault_monitor``, once a sensing cycle).

Each sensing cycle, in its ``robot.cycle.SENSING`` phase (a discrete update, so after
the instruments' sample of that instant, like the estimator's), the monitor appends the
readings and the commands of the moment to a window and asks the detectors; the first
fault found is latched in its ``sensor_fault`` output [code, index, since] (code 0: none;
``sensing.fault_monitor.FAULT_CODES``), which the planner reads at its tick of the same
cycle and stops on (``planning.planner``); its ``encoder_faults`` flags tell the
estimator which encoders not to trust (``sensing.estimator``).
"""

import numpy as np
from pydrake.systems.framework import EventStatus

from atlas_drake.robot.contact import SIDES, STANCE_SIDES, normalize_mode
from atlas_drake.robot.cycle import SENSING, event_offset
from atlas_drake.robot.systems import NoWitnessLeafSystem
from atlas_drake.sensing.fault_monitor import (
    ENCODER_LOST,
    ENCODER_STUCK,
    DetectorConfig,
    first_fault,
)

#: Samples kept (the detectors' window, and before it where a stuck reading began).
HISTORY = 40


class FaultMonitor(NoWitnessLeafSystem):
    """Input ports: ``joint_positions`` (n), ``joint_velocities`` (n) the encoders'
    readings [rad, rad/s];
    ``foot_normal_forces`` (2) the F/T sensors' normal forces [N]; ``desired_state``
    (2 n) the commanded joint positions and velocities [rad, rad/s] (actuator order);
    ``support_mode`` (1) the commanded ``SupportMode``.

    Output ports (from the state): ``sensor_fault`` (3): [code, index, since [s]] of the
    first fault detected, latched (all 0 while none); ``encoder_faults`` (n): 1 for the
    encoder of that fault (stuck or lost), else 0.

    Discrete state: the window (HISTORY samples of [t, q_read (n), q_cmd (n), forces
    (2), stance (2), v_read (n)], oldest first, and the number of samples taken), the
    fault (3), the encoder flags (n).
    """

    def __init__(
        self,
        n_joints: int,
        weight: float,
        period: float,
        time_step: float,
        config: DetectorConfig | None = None,
        tracked: np.ndarray | None = None,
    ):
        super().__init__()
        self._n, self._weight = n_joints, float(weight)
        # The joints held to their commands (``fault_monitor.stuck_encoders``; None: all).
        self._tracked = None if tracked is None else np.asarray(tracked, dtype=bool)
        self._config = config or DetectorConfig()
        self._row = 1 + 3 * n_joints + 4
        self._q = self.DeclareVectorInputPort("joint_positions", n_joints)
        self._v = self.DeclareVectorInputPort("joint_velocities", n_joints)
        self._f = self.DeclareVectorInputPort("foot_normal_forces", 2)
        self._cmd = self.DeclareVectorInputPort("desired_state", 2 * n_joints)
        self._mode = self.DeclareVectorInputPort("support_mode", 1)
        self._history = self.DeclareDiscreteState(HISTORY * self._row + 1)
        self._fault = self.DeclareDiscreteState(3)
        self._flags = self.DeclareDiscreteState(n_joints)
        self.DeclareStateOutputPort("sensor_fault", self._fault)
        self.DeclareStateOutputPort("encoder_faults", self._flags)
        self.DeclarePeriodicDiscreteUpdateEvent(
            period, event_offset(period, time_step, SENSING), self._update
        )

    def _update(self, context, discrete_state):
        fault = context.get_discrete_state(self._fault).get_value()
        if fault[0] > 0.5:  # latched
            return EventStatus.DidNothing()
        n = self._n
        history = context.get_discrete_state(self._history).get_value()
        count = int(history[-1])
        rows = history[:-1].reshape(HISTORY, self._row)
        stance_sides = STANCE_SIDES[normalize_mode(self._mode.Eval(context)[0])]
        row = np.concatenate(
            [
                [context.get_time()],
                self._q.Eval(context),
                self._cmd.Eval(context)[:n],
                self._f.Eval(context),
                [1.0 if s in stance_sides else 0.0 for s in SIDES],
                self._v.Eval(context),
            ]
        )
        rows = np.vstack([rows[1:], row])
        count = min(count + 1, HISTORY)
        window = rows[HISTORY - count :]
        found = first_fault(
            window[:, 0],
            window[:, 1 : 1 + n],
            window[:, 1 + n : 1 + 2 * n],
            window[:, 1 + 2 * n : 3 + 2 * n],
            window[:, 3 + 2 * n : 5 + 2 * n] > 0.5,
            self._weight,
            window[:, 5 + 2 * n :],
            self._config,
            self._tracked,
        )
        discrete_state.get_mutable_vector(self._history).SetFromVector(
            np.concatenate([rows.ravel(), [count]])
        )
        if found is not None:
            discrete_state.get_mutable_vector(self._fault).SetFromVector(found.vector())
            if found.code in (ENCODER_STUCK, ENCODER_LOST):
                flags = np.zeros(n)
                flags[found.index] = 1.0
                discrete_state.get_mutable_vector(self._flags).SetFromVector(flags)
        return EventStatus.Succeeded()

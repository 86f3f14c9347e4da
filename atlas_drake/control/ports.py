"""The ports every joint controller declares (so the controllers are interchangeable).

Inputs ``estimated_state`` (nq + nv), ``desired_state`` (2 n), ``desired_acceleration``
(n), ``support_mode`` (1) (``declare_controller_inputs``); outputs ``actuation`` (n) and
``diagnostics`` (``num_diagnostics``). ``declare_controller_ports`` adds the outputs of a
controller that computes each tick when read: one cache entry holding the tick's
solution, computed from the time, all inputs and the system's state (if any), both
outputs from it. (``WholeBodyQpController`` instead solves in a periodic discrete update
and outputs its state.)
"""

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, ValueProducer


def declare_controller_inputs(system, nq: int, nv: int, n: int) -> None:
    """Declares the four input ports on ``system``: sets ``_state_port``,
    ``_desired_port``, ``_accel_port`` and ``_mode_port``."""
    system._state_port = system.DeclareVectorInputPort(name="estimated_state", size=nq + nv)
    system._desired_port = system.DeclareVectorInputPort(name="desired_state", size=2 * n)
    system._accel_port = system.DeclareVectorInputPort(name="desired_acceleration", size=n)
    system._mode_port = system.DeclareVectorInputPort(name="support_mode", size=1)


def declare_controller_ports(
    system, nq: int, nv: int, n: int, solution, description: str, num_diagnostics: int
) -> None:
    """Declares them on ``system``: sets ``_state_port``, ``_desired_port``,
    ``_accel_port``, ``_mode_port`` and ``_solution``; ``solution()`` makes a fresh
    solution value; the system provides ``_calc_solution``, ``_calc_actuation`` and
    ``_calc_diagnostics``."""
    declare_controller_inputs(system, nq, nv, n)
    system._solution = system.DeclareCacheEntry(
        description=description,
        value_producer=ValueProducer(
            allocate=lambda: AbstractValue.Make(solution()), calc=system._calc_solution
        ),
        prerequisites_of_calc={
            system.time_ticket(),
            system.all_input_ports_ticket(),
            system.all_state_ticket(),
        },
    )
    ticket = {system._solution.ticket()}
    system.DeclareVectorOutputPort(
        "actuation", n, system._calc_actuation, prerequisites_of_calc=ticket
    )
    system.DeclareVectorOutputPort(
        "diagnostics",
        BasicVector(num_diagnostics),
        system._calc_diagnostics,
        prerequisites_of_calc=ticket,
    )

"""The control cycle's pipeline: when, within a plant step, each role acts.

The plant steps at m dt (dt its time step). A role of period T acts at k T - lead dt
(k = 1, 2, ...), ``lead`` a fraction of a plant step: strictly between two plant steps,
so that

1. its events never coincide with a plant step in floating point (an event at
   k T + offset with offset a whole number of plant steps is a hair off m dt about a
   third of the time, on either side of the step), and
2. the roles act in order, each reading what the one before it wrote, in the interval
   before the plant step at k T:

   - ``SENSING``: the instruments are read (from the state the plant's last step
     gave; an unrestricted update) and the estimate is updated (a discrete one: Drake's
     Simulator applies an instant's unrestricted updates before its discrete ones);
   - ``PLANNING``: the planner decides from that estimate (unrestricted), and the
     safety system checks its proposal (discrete);
   - ``CONTROL``: the smoother takes the targets just approved (unrestricted), and the
     controller solves (discrete); its torques act from the plant step at k T.

So the torques of the step at k T are solved from the estimate of the state at k T (no
latency from sensing to actuation; the plant's output ports are sampled at its steps,
``use_sampled_output_ports``, so a reading between steps is the last step's) and from
the planner's decision of that same interval, and between two solves no role runs at
all: the plant's actuation is the controller's state, held (a zero-order hold). The
first tick of each role is its initialization event, at t = 0. By default every role
has the one period, 10 ms (100 Hz): the planner's, the safety system's (equal by
``Scenario.validate``), the sensing cycle's and the solve's.

Roles that must act in order at one instant share its period and offset: event times
are offset + k period in floating point, equal for two roles only then (in a variant
tried with the smoother at 5 ms and the safety system at 10 ms, their "same" instant was
an ulp apart about a third of the time). The pipeline needs a discrete plant (dt > 0).
"""

#: Fractions of a plant step by which each role acts before its tick (module docstring).
SENSING, PLANNING, CONTROL = 0.75, 0.5, 0.25


def event_offset(period: float, time_step: float, lead: float) -> float:
    """The offset [s] of a periodic event of ``period`` [s] that acts ``lead`` plant
    steps (of ``time_step`` [s]) before each tick k period, k >= 1:
    ``period - lead * time_step``. Raises ValueError for a continuous plant
    (``time_step`` 0: no steps to act between) or a period not longer than the lead (the
    event would fall at or before t = 0)."""
    if time_step <= 0.0:
        raise ValueError("the control cycle's pipeline needs a discrete plant (time_step > 0)")
    offset = period - lead * time_step
    if offset <= 0.0:
        raise ValueError(
            f"a period of {period:g} s is too short to act {lead:g} of a plant step "
            f"({time_step:g} s) before its tick"
        )
    return offset

"""Pushes: external wrenches on Atlas's bodies, from the scenario, through the plant's
applied-spatial-force input port.

A scenario lists them (all fields but ``point`` and ``torque`` required)::

    disturbances:
      - {time: 1.0, duration: 0.1, body: utorso, force: [50, 0, 0]}  # [s], [s], name, [N] W
      - {time: 4.0, duration: 0.2, body: pelvis, force: [0, 30, 0], point: [0, 0, 0.1]}

Each is applied while ``time <= t < time + duration`` (so a push of force F for
``duration`` gives the impulse F * duration at the plant's step): the force ``force``
(in W) at the point ``point`` of the body (in the body frame B, from its origin Bo),
plus the torque ``torque`` (in W). ``DisturbanceSource`` outputs them as the list of
``ExternallyAppliedSpatialForce`` the plant's port takes; ``build_station`` connects it
when the list is not empty and checks the body names.
"""

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce_, MultibodyPlant

from atlas_drake.robot.systems import NoWitnessLeafSystem
from atlas_drake.validation import Range, check, check_ranges, check_value, positive

#: The plant's port type: a list of ExternallyAppliedSpatialForce (double).
_Force = ExternallyAppliedSpatialForce_[float]


@dataclass
class Disturbance:
    """One push on one body (module docstring)."""

    time: float = 0.0  # start [s]
    duration: float = 0.1  # length; the force acts while time <= t < time + duration [s]
    body: str = "utorso"  # name of the body pushed (a body of the plant)
    force: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # f, in W [N]
    point: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # p_BoBq_B [m]
    torque: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # tau, in W [N m]

    RANGES: ClassVar[dict] = {
        "time": Range(0.0, 3600.0, "s"),
        "duration": positive(60.0, "s"),
    }

    def validate(self, section: str) -> "Disturbance":
        """Raise ScenarioError on a value that cannot be used; return self."""
        check_ranges(section, self)
        check(bool(self.body), f"{section}.body must be a body name")
        limits = {"force": (1e5, "N"), "point": (2.0, "m"), "torque": (1e4, "N m")}
        for name, (limit, unit) in limits.items():
            value = getattr(self, name)
            check(len(value) == 3, f"{section}.{name} must have 3 entries, got {len(value)}")
            for k, v in enumerate(value):
                check_value(f"{section}.{name}[{k}]", v, Range(-limit, limit, unit))
        return self

    @property
    def impulse(self) -> float:
        """|force| * duration [N s]."""
        return float(np.linalg.norm(self.force)) * self.duration


def check_bodies(plant: MultibodyPlant, disturbances: list) -> str | None:
    """A one-line message naming the first disturbance whose body the plant lacks."""
    for i, d in enumerate(disturbances):
        if not plant.HasBodyNamed(d.body):
            return f"disturbances[{i}].body: the plant has no body named {d.body!r}"
    return None


class DisturbanceSource(NoWitnessLeafSystem):
    """The scenario's pushes as the plant's externally applied spatial forces.

    Output ports (no inputs; a function of the context time only):
    - ``applied_spatial_force`` (abstract, list of ``ExternallyAppliedSpatialForce``):
      for each disturbance active at t, the spatial force F_Bq_W = [torque; force] (in W)
      at the point Bq (p_BoBq_B) of its body; for the plant's
      ``get_applied_spatial_force_input_port()``.
    - ``disturbance_wrench`` (6): the sum of the active disturbances' [torque (N m);
      force (N)] in W (for the traces; zero when none is active).
    """

    def __init__(self, plant: MultibodyPlant, disturbances: list):
        super().__init__()
        message = check_bodies(plant, disturbances)
        if message is not None:
            raise ValueError(message)
        self._items = []
        for d in disturbances:
            body = plant.GetBodyByName(d.body)
            wrench = np.concatenate([np.asarray(d.torque, float), np.asarray(d.force, float)])
            self._items.append((d.time, d.time + d.duration, body.index(), wrench, d.point))
        self.DeclareAbstractOutputPort(
            "applied_spatial_force",
            lambda: AbstractValue.Make([_Force()]),
            self._calc_forces,
        )
        self.DeclareVectorOutputPort("disturbance_wrench", 6, self._calc_wrench)

    def _active(self, t: float):
        # Half-open windows, with a tolerance for the plant's step times.
        return [item for item in self._items if item[0] - 1e-9 <= t < item[1] - 1e-9]

    def _calc_forces(self, context, output) -> None:
        forces = []
        for _, _, body_index, wrench, point in self._active(context.get_time()):
            f = _Force()
            f.body_index = body_index
            f.p_BoBq_B = np.asarray(point, float)
            f.F_Bq_W = SpatialForce(tau=wrench[:3], f=wrench[3:])
            forces.append(f)
        output.set_value(forces)

    def _calc_wrench(self, context, output) -> None:
        total = np.zeros(6)
        for item in self._active(context.get_time()):
            total += item[3]
        output.SetFromVector(total)

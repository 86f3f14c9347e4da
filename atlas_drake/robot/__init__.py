"""The robot layer: Atlas in a MultibodyPlant (``model``), the base class of the project's
Python systems (``systems``), and the Drake-free vocabulary of its joints (``joints``),
contacts (``contact``: sides, soles, support modes) and control cycle (``cycle``).

Import from the modules: ``model`` and ``systems`` need pydrake, the others do not.
"""

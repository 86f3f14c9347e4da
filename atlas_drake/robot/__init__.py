"""The robot layer: Atlas in a MultibodyPlant (``model``), and the Drake-free vocabulary
of its joints (``joints``) and contacts (``contact``: sides, soles, support modes).

Import from the modules: ``atlas_drake.robot.model`` needs pydrake, the others do not.
"""

"""``NoWitnessLeafSystem``: a Python LeafSystem that pydrake need not look up at every step.

After every unrestricted update (the discrete plant's step is one, with
``use_sampled_output_ports``: 1000 times a simulated second) Drake's Simulator asks the
diagram for its witness functions, and pydrake asks each Python LeafSystem whether it
overrides ``DoGetWitnessFunctions``. That method is not bound in Python, so the look-up
fails, and is repeated, at every step (microseconds per system and step: a few percent of
a walk). Here the name is bound to a C++ method (the public ``GetWitnessFunctions``),
which tells pybind11 the class overrides nothing; it remembers that, and the C++ default
(no witness functions) answers from then on.
"""

from pydrake.systems.framework import LeafSystem


class NoWitnessLeafSystem(LeafSystem):
    """A LeafSystem without witness functions, as cheap as a C++ one to ask for them."""

    DoGetWitnessFunctions = LeafSystem.GetWitnessFunctions

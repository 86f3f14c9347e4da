"""The package list, found rather than typed (pyproject.toml holds all the rest).

Every package under ``atlas_drake/`` (a folder with an ``__init__.py``) is found, so a
new subpackage installs with no edit here; the models are the package
``atlas_drake_models`` from ``models/`` (``package-dir`` and ``package-data`` in
pyproject.toml). A ``[tool.setuptools.packages.find]`` table cannot say this: find
names a package after its folder (``models``), and the table replaces the whole list.
tests/test_packaging.py checks the built wheel against the tree.
"""

from setuptools import find_packages, setup

setup(packages=[*find_packages(include=["atlas_drake", "atlas_drake.*"]), "atlas_drake_models"])

"""The project's robot models, installed as the package ``atlas_drake_models``.

``models/atlas/package.xml`` declares the ROS-style package ``atlas_drake_models``
so URDFs refer to each other as ``package://atlas_drake_models/...``.
"""

from pathlib import Path

#: Folder holding ``package.xml`` of the ``atlas_drake_models`` package.
ATLAS_PACKAGE_DIR = Path(__file__).resolve().parent / "atlas"

#: URL of the project's Atlas URDF, resolvable by a PackageMap that knows
#: ``ATLAS_PACKAGE_DIR``.
ATLAS_URL = "package://atlas_drake_models/urdf/atlas.urdf"

"""``python -m atlas_drake COMMAND ...``: the same as ``atlas-drake COMMAND ...``."""

import sys

from atlas_drake.cli.main import main

sys.exit(main())

"""``python -m atlas_drake.fragility``: the same as ``atlas-drake fragility``
(cli.fragility_command)."""

import sys

from atlas_drake.cli.fragility_command import main

if __name__ == "__main__":
    sys.exit(main(prog="python -m atlas_drake.fragility"))

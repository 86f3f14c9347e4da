"""``python -m atlas_drake.sweep``: the same as ``atlas-drake sweep`` (cli.sweep_command)."""

import sys

from atlas_drake.cli.sweep_command import main

if __name__ == "__main__":
    sys.exit(main(prog="python -m atlas_drake.sweep"))

"""``python -m atlas_drake.run``: the same as ``atlas-drake run`` (cli.run_command)."""

import sys

from atlas_drake.cli.run_command import main

if __name__ == "__main__":
    sys.exit(main(prog="python -m atlas_drake.run"))

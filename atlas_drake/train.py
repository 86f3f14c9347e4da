"""``python -m atlas_drake.train``: the same as ``atlas-drake train`` (cli.train_command)."""

import sys

from atlas_drake.cli.train_command import main

if __name__ == "__main__":
    sys.exit(main(prog="python -m atlas_drake.train"))

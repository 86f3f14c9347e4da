"""``python -m atlas_drake.exams``: the same as ``atlas-drake exams`` (cli.exams_command)."""

import sys

from atlas_drake.cli.exams_command import main

if __name__ == "__main__":
    sys.exit(main(prog="python -m atlas_drake.exams"))

"""A run's logged signals for other tools.

    atlas-drake traces export runs/<run> --csv [--out DIR]

writes one CSV a signal (``state.csv``, ``actuation.csv``, ...) into ``<run>/csv/`` (or
DIR): a header ``time [s],<column> [<unit>],...`` then a row per logged sample.
"""

import sys
from pathlib import Path

from atlas_drake.analysis.traces import export_csv
from atlas_drake.cli import OneLineParser, run_trace


def main(argv=None, prog: str = "atlas-drake traces") -> int:
    parser = OneLineParser(prog=prog, description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True, metavar="export")
    export = commands.add_parser("export", help="write the signals as CSV files")
    export.add_argument("run", type=Path, help="a run folder, or its traces.npz")
    export.add_argument("--csv", action="store_true", required=True, help="as CSV (one a signal)")
    export.add_argument("--out", type=Path, default=None, help="folder (default <run>/csv)")
    args = parser.parse_args(argv)
    trace, out, problem = run_trace(args.run, args.out, "csv")
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    for written in export_csv(trace, out):
        print(written)
    return 0

"""Redraw the figures of a walk from its run folder (or its traces.npz), without pydrake.

    atlas-drake plots runs/<run> [--out DIR]

Writes the PNGs of ``atlas_drake.analysis.plots.save_all`` into ``<run>/plots/`` (or
DIR) and prints their paths.
"""

import sys
from pathlib import Path

from atlas_drake.analysis.plots import save_all
from atlas_drake.cli import OneLineParser, add_figure_options, run_trace


def main(argv=None, prog: str = "atlas-drake plots") -> int:
    parser = OneLineParser(prog=prog, description=__doc__.split("\n\n")[0])
    parser.add_argument("run", type=Path, help="a run folder, or its traces.npz")
    parser.add_argument("--out", type=Path, default=None, help="folder for the figures")
    add_figure_options(parser)
    args = parser.parse_args(argv)
    trace, out, problem = run_trace(args.run, args.out, "plots")
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    for written in save_all(trace, out, args.dpi, args.format):
        print(written)
    return 0

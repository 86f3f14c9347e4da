"""Compare runs: their summaries side by side and overlay figures.

    atlas-drake compare runs/a runs/b [runs/sweep ...] [--out DIR]

prints a table (steps, distance, speed, least margin, tracking error, controller tick,
wall time, ...) and writes com_paths, support_margins and tracking figures into DIR
(default ``runs/compare``). A sweep's folder (``results.json``) adds a column a case.
"""

import sys
from pathlib import Path

from atlas_drake.analysis.compare import CompareError, load_runs, overlay_figures, table
from atlas_drake.cli import OneLineParser, add_figure_options, folder_problem


def main(argv=None, prog: str = "atlas-drake compare") -> int:
    parser = OneLineParser(prog=prog, description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", type=Path, help="run folders (or sweep folders)")
    parser.add_argument("--out", type=Path, default=Path("runs/compare"), help="figure folder")
    add_figure_options(parser)
    args = parser.parse_args(argv)
    try:
        runs = load_runs(args.runs)
    except CompareError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(table(runs))
    for run in runs:
        for note in run.notes:
            print(f"note: {run.name}: {note}", file=sys.stderr)
    problem = folder_problem(args.out)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    for stem, figure in overlay_figures(runs).items():
        path = args.out / f"{stem}.{args.format}"
        figure.savefig(path, dpi=args.dpi)
        print(path)
    return 0

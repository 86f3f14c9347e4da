"""A robustness campaign: one walk per case of a spec, on Dask distributed.

    atlas-drake sweep SPEC.yaml --out DIR [--workers N] [--scheduler ADDRESS]

runs the spec's cases (axes and their values, or listed cases, over a base scenario) on
a LocalCluster of N worker processes (default: one per core), or on an existing cluster
(--scheduler tcp://HOST:8786), and writes DIR/cases/<case>/ (a run folder each),
DIR/results.csv, DIR/results.json and the figures. A rerun skips the cases already
finished (atlas_drake.sim.dask_runner.run_sweep).

Exit status: 0 when every case walked all its steps; 1 when a case fell, stopped early
or failed to run (how many of each on stderr); 2 for bad input (one line); 130 when
interrupted.
"""

import sys
from pathlib import Path

from atlas_drake.cli import OneLineParser, add_figure_options
from atlas_drake.sim.campaign import SweepError, load_spec, outcomes


def main(argv=None, prog: str = "atlas-drake sweep") -> int:
    parser = OneLineParser(prog=prog, description=__doc__.split("\n\n")[0])
    parser.add_argument("spec", type=Path, help="the sweep spec (YAML)")
    parser.add_argument("--out", type=Path, required=True, help="the sweep's folder")
    parser.add_argument("--workers", type=int, default=None, help="local worker processes")
    parser.add_argument("--scheduler", default=None, help="an existing Dask scheduler address")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    add_figure_options(parser)
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error("--workers must be at least 1")
    try:
        spec = load_spec(args.spec)
        args.out.mkdir(parents=True, exist_ok=True)
    except SweepError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"error: cannot write {args.out}: {e.strerror}", file=sys.stderr)
        return 2
    from atlas_drake.sim.dask_runner import run_sweep  # here: bad input stays fast

    try:
        rows, results = run_sweep(
            spec,
            args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            quiet=args.quiet,
            figure_format=args.format,
            dpi=args.dpi,
        )
    except KeyboardInterrupt:
        print("interrupted: finished cases are kept; a rerun goes on", file=sys.stderr)
        return 130
    counts = outcomes(rows)
    print(f"{counts['walked']}/{len(rows)} cases walked all their steps; results: {results}")
    short = len(rows) - counts["walked"]
    if short:
        print(
            f"{short} of {len(rows)} cases did not walk all their steps: {counts['fell']} "
            f"fell, {counts['stopped']} stopped early, {counts['failed']} failed to run",
            file=sys.stderr,
        )
        return 1
    return 0

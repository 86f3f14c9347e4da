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

import argparse
import sys

from atlas_drake.cli import OneLineParser, add_campaign_options, campaign_spec


def main(argv=None, prog: str = "atlas-drake sweep") -> int:
    parser = OneLineParser(
        prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    add_campaign_options(parser, "sweep")
    args = parser.parse_args(argv)
    from atlas_drake.sim.campaign import load_spec, outcomes  # here: --help needs no Drake

    spec, problem = campaign_spec(load_spec, args.spec, args.out)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    from atlas_drake.sim.dask_runner import run_sweep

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

"""Fragility curves: survival against one or two factors, several seeds a grid point.

    atlas-drake fragility SPEC.yaml --out DIR [--workers N] [--scheduler ADDRESS]

runs every grid point of the spec (the sweep's base and axes, plus seeds: N) with
random_seed 0..N-1, on a LocalCluster of N worker processes (default: one per core) or
on an existing cluster (--scheduler tcp://HOST:8786), and writes DIR/cases/<case>/ (a
run folder each; DIR/reference/ for the undisturbed walks a push.phase needs),
DIR/results.csv (a row a run: factors, seed, survived, steps, min margin, peak CoM
error) and the figures: survival against the factor with its Wilson 95% band, a
heatmap for two factors, the largest push survived by direction and phase
(atlas_drake.sim.fragility_sweep.run_fragility). A rerun skips the finished runs.

Exit status: 0 when every run gave a result (a fall is one: a measured point); 1 when
a run gave none (it crashed, wrote no summary, hit an error inside the simulation, or
its reference walk never reached its push phase), counted on stderr; 2 for bad input
(one line); 130 when interrupted.
"""

import argparse
import sys

from atlas_drake.cli import OneLineParser, add_campaign_options, campaign_spec


def main(argv=None, prog: str = "atlas-drake fragility") -> int:
    parser = OneLineParser(
        prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    add_campaign_options(parser, "fragility")
    args = parser.parse_args(argv)
    # Here, so that --help needs no Drake:
    from atlas_drake.sim.fragility_sweep import failed_runs, load_fragility_spec, run_fragility

    spec, problem = campaign_spec(load_fragility_spec, args.spec, args.out)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    try:
        rows, results, figures = run_fragility(
            spec,
            args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            quiet=args.quiet,
            figure_format=args.format,
            dpi=args.dpi,
        )
    except KeyboardInterrupt:
        print("interrupted: finished runs are kept; a rerun goes on", file=sys.stderr)
        return 130
    survived = sum(r["survived"] is True for r in rows)
    fell = sum(r["survived"] is False for r in rows)
    print(f"{len(rows)} runs: {survived} survived, {fell} fell; results: {results}")
    print("figures: " + ", ".join(str(p) for p in figures))
    failed = failed_runs(rows)
    if failed:
        print(
            f"{len(failed)} of {len(rows)} runs gave no result (the error column of "
            f"{results}); first: {failed[0]['case']}: {failed[0]['error']}",
            file=sys.stderr,
        )
        return 1
    return 0

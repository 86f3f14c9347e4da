"""The thesis' curriculum experiment (Fig. 33): curriculum pre-training vs direct learning.

For each repetition two agents learn online in the side-10 test world on the same random
(start, goal) pairs: "curriculum", pre-trained in worlds of side 3, 6 and 9 until its
weights settle, and "direct", from zero weights. Moves slip to a neighbouring compass
direction with probability --slip and carry a Gaussian position error (--position-noise
units per axis). Then the ablation repeats it for each exploration bonus of
--sweep-exploration, with slip 0 and with --slip (atlas_drake.learning.experiment).

Writes DIR/figure33.png (box plots of displacements / optimal displacements per
iteration), DIR/path_score.png, DIR/ablation.csv and DIR/ablation.png, DIR/summary.json
and DIR/weights/{approach}_rep{NN}.json. Ctrl-C writes what is finished (exit 130).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from atlas_drake.cli import OneLineParser, add_figure_options, whole_number
from atlas_drake.learning import AgentParameters
from atlas_drake.learning.experiment import (
    APPROACHES,
    DEFAULT_MAX_SWEEPS,
    DEFAULT_POSITION_NOISE,
    DEFAULT_SLIP,
    DEFAULT_SWEEP_EXPLORATION,
    EXPERIMENT_CURRICULUM,
    ExperimentError,
    ExperimentSettings,
    ablation_markdown,
    format_value,
    run_experiment,
)

PROG = "python -m atlas_drake.train"


def _real(low: float, high: float = math.inf):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not low <= value <= high or not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{text} is not in [{low:g}, {high:g}]")
        return value

    return parse


def _bonus_list(text: str) -> tuple[float, ...]:
    if text.strip().lower() == "none":
        return ()
    parse = _real(0.0)
    values = tuple(parse(part) for part in text.split(","))
    if len(set(values)) != len(values):
        raise argparse.ArgumentTypeError(f"{text!r} repeats a value")
    return values


def parse_args(argv: Sequence[str] | None = None, prog: str = PROG) -> argparse.Namespace:
    """The command line (see ``--help``)."""
    parser = OneLineParser(
        prog=prog,
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--repetitions",
        type=whole_number(1),
        default=20,
        help="independent repetitions per approach (default 20)",
    )
    parser.add_argument(
        "--iterations",
        type=whole_number(1),
        default=20,
        help="episodes in the side-10 test world per repetition (default 20)",
    )
    parser.add_argument(
        "--seed", type=whole_number(0), default=0, help="root seed of the SeedSequence (default 0)"
    )
    parser.add_argument(
        "--slip",
        type=_real(0.0, 1.0),
        default=DEFAULT_SLIP,
        help=f"probability that a move goes to a neighbouring direction (default {DEFAULT_SLIP})",
    )
    parser.add_argument(
        "--position-noise",
        type=_real(0.0),
        default=DEFAULT_POSITION_NOISE,
        help="standard deviation of each move's position error per axis [units] "
        f"(default {DEFAULT_POSITION_NOISE})",
    )
    parser.add_argument(
        "--max-sweeps",
        type=whole_number(1),
        default=DEFAULT_MAX_SWEEPS,
        help="cap on the curriculum's sweeps; a pre-training that reaches it unconverged is "
        f"a warning (default {DEFAULT_MAX_SWEEPS})",
    )
    parser.add_argument(
        "--exploration",
        type=_real(0.0),
        default=AgentParameters().exploration_bonus,
        help="exploration bonus k of f(u, n) = u + k/n "
        f"(default {AgentParameters().exploration_bonus:g})",
    )
    parser.add_argument(
        "--sweep-exploration",
        type=_bonus_list,
        default=DEFAULT_SWEEP_EXPLORATION,
        metavar="K,K,...",
        help="exploration bonuses of the ablation, each with slip 0 and --slip "
        "(default 0,1,5,20; 'none' skips the ablation)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("runs/train"),
        help="output directory, created if missing (default runs/train)",
    )
    parser.add_argument("--quiet", action="store_true", help="print nothing but warnings")
    add_figure_options(parser)
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None, prog: str = PROG) -> int:
    """Runs the experiment and prints its figures; returns the exit status."""
    args = parse_args(argv, prog)
    settings = ExperimentSettings(
        repetitions=args.repetitions,
        iterations=args.iterations,
        seed=args.seed,
        parameters=AgentParameters(exploration_bonus=args.exploration),
        curriculum=replace(
            EXPERIMENT_CURRICULUM,
            slip=args.slip,
            position_noise=args.position_noise,
            max_sweeps=args.max_sweeps,
        ),
        sweep_exploration=args.sweep_exploration,
    )
    try:
        summary = run_experiment(args.out, settings, figure_format=args.format, dpi=args.dpi)
    except ExperimentError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for message in summary["warnings"]:
        print(f"warning: {message}", file=sys.stderr)
    if summary["interrupted"]:
        done = summary["repetitions_completed"]
        asked = bool(args.sweep_exploration)
        ablation = "; the ablation is not written" if asked and "ablation" not in summary else ""
        print(f"interrupted: wrote the {done} finished repetitions{ablation}", file=sys.stderr)
    if not args.quiet:
        f = format_value
        for approach in APPROACHES:
            d = summary["approaches"][approach]
            print(
                f"{approach:10s} median ratio: first {f(d['first_iteration_median_ratio'])}, "
                f"iterations 2-{args.iterations} {f(d['later_iterations_median_ratio'])} "
                f"(mean {f(d['later_iterations_mean_ratio'])}); path area: first "
                f"{f(d['first_iteration_median_path_area'])}, later "
                f"{f(d['later_iterations_median_path_area'])}; failures "
                f"{d['failure_count']}; pre-training: {f(d['pretrain_episodes_median'])} "
                f"episodes, {f(d['pretrain_moves_median'])} moves (medians)"
            )
        if "ablation" in summary:
            print(ablation_markdown(summary["ablation"]["rows"]))
        print(
            f"wrote {args.out}: Fig. 33 part {summary['wall_time_s']:.2f} s, total "
            f"{summary['total_wall_time_s']:.2f} s"
        )
    return 130 if summary["interrupted"] else 0

"""The controller's exams: stand still, track a scripted move, take one scripted step,
survive pushes (atlas_drake.sim.controller_exams); prints their figures as JSON.

    atlas-drake exams [EXAM ...] [--json] [--scenario FILE] [--only stand,...]

push (not in the default list: it runs about a hundred simulations) bisects, for 8
horizontal directions, the largest 0.1 s push on the utorso origin the robot survives at
three moments: standing, mid double-support shift and mid single support of a walk
(--moments picks some); --plot FILE draws them on a polar plot. push --check N_S [N_S ...]
instead pushes once per direction with that impulse (one per moment):

    atlas-drake exams push --json --plot push_polar.png
    atlas-drake exams push --check 60 31 30 --json
"""

import argparse
import json
import sys
from pathlib import Path

from atlas_drake.cli import FIGURE_FORMATS, OneLineParser, add_scenario_options

#: The exams' names and moments (atlas_drake.sim.controller_exams.EXAMS, PUSH_MOMENTS),
#: spelled here so that --help and bad input need no Drake import.
EXAMS = ("stand", "tracking", "step", "push")
PUSH_MOMENTS = ("standing", "shift", "single")


def _problem(args) -> str | None:
    """Why the options cannot run, or None."""
    unknown = set(args.chosen) - set(EXAMS)
    if unknown:
        return f"unknown exam(s): {', '.join(sorted(unknown))}"
    if set(args.moment_list) - set(PUSH_MOMENTS):
        return f"--moments takes {', '.join(PUSH_MOMENTS)}"
    if args.check is not None and len(args.check) not in (1, len(args.moment_list)):
        return f"--check takes 1 or {len(args.moment_list)} impulses"
    if args.plot is not None:
        if Path(args.plot).suffix.lstrip(".") not in FIGURE_FORMATS:
            return f"--plot must end in one of {', '.join(FIGURE_FORMATS)}"
        if not Path(args.plot).resolve().parent.is_dir():
            return f"--plot: no folder {Path(args.plot).parent}"
        if args.check is not None:
            return "--plot draws the bisection; --check has nothing to draw"
        if args.directions is not None:
            return "--plot draws all 8 directions; drop --directions"
    return None


def parse_args(argv=None, prog: str = "atlas-drake exams") -> argparse.Namespace:
    parser = OneLineParser(
        prog=prog,
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_scenario_options(parser)
    parser.add_argument(
        "--only", default="stand,tracking,step", help="comma-separated exams (also: push)"
    )
    parser.add_argument(
        "exams", nargs="*", help="exams to run (stand, tracking, step, push); overrides --only"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--moments",
        default=",".join(PUSH_MOMENTS),
        help=f"push: comma-separated moments (of {', '.join(PUSH_MOMENTS)})",
    )
    parser.add_argument(
        "--check",
        type=float,
        nargs="+",
        metavar="N_S",
        help="push: instead of bisecting, one push of this impulse [N s] in each direction "
        "(one value, or one per moment)",
    )
    parser.add_argument(
        "--directions",
        type=float,
        nargs="+",
        metavar="DEG",
        help="push: only these directions [deg, 0 forward, 90 left] (default: 8 evenly spaced)",
    )
    parser.add_argument("--plot", metavar="FILE", help="push: the polar plot (png, pdf, svg)")
    args = parser.parse_args(argv)
    args.chosen = args.exams or args.only.split(",")
    args.moment_list = args.moments.split(",")
    return args


def main(argv=None, prog: str = "atlas-drake exams") -> int:
    args = parse_args(argv, prog)
    from atlas_drake.sim.scenario import ScenarioError, load_scenario  # --help needs no Drake

    try:
        scenario = load_scenario(args.scenario, data=args.scenario_text, assignments=args.set)
    except ScenarioError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    problem = _problem(args)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    from atlas_drake.sim.controller_exams import run_exams

    check = args.check
    if check is not None and len(check) == 1:
        check = check * len(args.moment_list)
    out = run_exams(
        scenario,
        args.chosen,
        moments=args.moment_list,
        check=check,
        directions=8 if args.directions is None else args.directions,
    )
    print(json.dumps(out, indent=None if args.json else 2))
    if "push" in out and args.plot:
        from atlas_drake.analysis.sweep_plots import push_exam_polar

        reached = {m: r for m, r in out["push"].items() if r["reached"]}
        push_exam_polar(reached).savefig(args.plot, dpi=110)
    return 0

"""Atlas walks statically under the hybrid controller, in Drake: forward (--steps), or to
a goal pose of its feet midpoint (--goal X Y YAW) with turns, side and backward steps.

Pre-trains the three Q-learning agents with the curriculum (or loads them with
--weights), builds the diagram (plant, sensors and state estimator, whole-body QP
controller (or a baseline: --controller), gait planner, support-polygon safety system,
target smoother), simulates the walk, and writes a run folder: summary.json,
traces.npz, plots/, replay.html and weights.json.

Exit status: 0 when every requested step was walked; 3 when the robot fell; 1 when
the planner stopped for another reason (a missed touch-down or a timeout); 2 for bad
input; 130 when interrupted (Ctrl-C). In every case but bad input the run folder
holds what was logged up to the end.
"""

import argparse
import datetime
import sys
from pathlib import Path

from atlas_drake.cli import OneLineParser, add_figure_options, add_scenario_options, folder_problem

#: The choices of --action-map and --controller (planning.config.ACTION_MAPS,
#: control.config.CONTROLLER_MODES), spelled here so that --help and a bad option need
#: no Drake import (tests/test_command.py checks they agree).
ACTION_MAPS = ("com_jacobian", "thesis")
CONTROLLER_MODES = ("whole_body_qp", "computed_torque", "pd_gravity")

RUNS_DIR = Path("runs")


class RunError(Exception):
    """Bad input to the run: reported as one line with exit status 2."""


def parse_args(argv=None, prog: str = "python -m atlas_drake.run") -> argparse.Namespace:
    parser = OneLineParser(
        prog=prog,
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_scenario_options(parser)
    parser.add_argument("--steps", type=int, help="number of steps to walk (default 6)")
    parser.add_argument(
        "--goal",
        type=float,
        nargs=3,
        metavar=("X", "Y", "YAW"),
        help="walk to this pose of the feet midpoint (m, m, deg; the robot starts at the "
        "origin facing +x) and stand there, feet side by side (instead of --steps)",
    )
    parser.add_argument("--seed", type=int, help="random seed (default: the scenario's, 0)")
    parser.add_argument("--out", help="run folder (default: a new timestamped folder in runs/)")
    parser.add_argument("--action-map", choices=ACTION_MAPS, help="action map")
    parser.add_argument("--controller", choices=CONTROLLER_MODES, help="joint controller")
    parser.add_argument("--weights", help="agents' weights (a weights.json of an earlier run)")
    parser.add_argument("--meshcat", action="store_true", help="show the walk live in Meshcat")
    parser.add_argument("--no-replay", action="store_true", help="do not write replay.html")
    parser.add_argument("--no-plots", action="store_true", help="do not write plots/")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    add_figure_options(parser)
    return parser.parse_args(argv)


def make_scenario(args):
    """The scenario with the command line's overrides; raises ScenarioError."""
    from atlas_drake.planning.config import GoalConfig
    from atlas_drake.sim.scenario import ScenarioError, load_scenario

    scenario = load_scenario(args.scenario, data=args.scenario_text, assignments=args.set)
    if args.steps is not None and args.goal is not None:
        raise ScenarioError("--steps and --goal exclude each other (the plan sets the steps)")
    if args.steps is not None:
        scenario.gait.steps = args.steps
    if args.goal is not None:
        x, y, yaw = args.goal
        scenario.gait.goal = GoalConfig(x, y, yaw)
    if args.seed is not None:
        scenario.random_seed = args.seed
    if args.action_map is not None:
        scenario.gait.action_map = args.action_map
    if args.controller is not None:
        scenario.controller.mode = args.controller
    if scenario.gait.steps < 1 and scenario.gait.goal is None:
        raise ScenarioError("--steps must be at least 1")
    return scenario.validate()


def run_folder(out: str | None) -> Path:
    """The run folder, created; raises RunError when it cannot be written."""
    if out is None:
        stamp = datetime.datetime.now().strftime("%Y-%m-%d_%H%M%S")
        folder = RUNS_DIR / stamp
        n = 1
        while folder.exists():
            folder, n = RUNS_DIR / f"{stamp}_{n}", n + 1
    else:
        folder = Path(out)
    problem = folder_problem(folder)
    if problem:
        raise RunError(f"the run folder: {problem}")
    return folder


def main(argv=None, prog: str = "python -m atlas_drake.run") -> int:
    args = parse_args(argv, prog)
    from atlas_drake.sim.scenario import ScenarioError  # here: --help needs no Drake

    try:
        scenario = make_scenario(args)
        if args.weights is not None and not Path(args.weights).is_file():
            raise RunError(f"weights file not found: {args.weights}")
        folder = run_folder(args.out)
    except (ScenarioError, RunError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    from atlas_drake.sim.walk import WalkError, walk

    try:
        result = walk(
            scenario,
            folder,
            weights=args.weights,
            meshcat=args.meshcat,
            replay=not args.no_replay,
            plots=not args.no_plots,
            progress=not args.quiet,
            figure_format=args.format,
            dpi=args.dpi,
        )
    except WalkError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # before the simulation started: nothing logged yet
        print("interrupted before the simulation started", file=sys.stderr)
        return 130
    s = result.summary
    if s.get("goal") is not None:
        print(
            f"goal ({s['goal'][0]:.3f}, {s['goal'][1]:.3f}, {s['goal'][2]:.1f} deg) by "
            f"{s['footstep_strategy']}: final pose error {s['final_position_error_m'] * 1000:.1f}"
            f" mm, {s['final_yaw_error_deg']:.2f} deg"
        )
    print(
        f"{s['steps_completed']}/{s['steps_requested']} steps, distance {s['distance_m']:.3f} m, "
        f"fell: {s['fell']}, min support margin {s['min_support_margin_m'] * 1000:.1f} mm, "
        f"sim {s['sim_time_s']:.1f} s in {s['wall_time_s']:.1f} s "
        f"(realtime factor {s['realtime_factor']:.2f}); {s['end_reason']}"
    )
    print(f"run folder: {folder}")
    return result.exit_status

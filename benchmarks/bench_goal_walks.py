"""The walks to a goal of issue 12: goals x seeds, each ``python -m atlas_drake.run --goal``.

Runs every (goal, seed) walk as its own process (``--no-plots --no-replay --quiet``),
at most ``--jobs`` at a time (the machine has 2 shared cores: 1 or 2), into
``--out/<name>/``, skipping walks whose folder already has a ``summary.json`` (so an
interrupted benchmark resumes), then prints a Markdown table: steps, simulated and
wall time, final position and yaw error of the feet midpoint, least support margin,
exit status. Done when each walk ends standing with exit 0, no fall, within 3 cm and
5 deg of its goal.

Usage: ``python benchmarks/bench_goal_walks.py [--out DIR] [--jobs 1] [--seeds 0 1 2 3 4]``
(about 30-120 s of wall time per walk).
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

GOALS = ((1.0, 0.0, 0.0), (0.6, 0.4, 90.0), (0.0, -0.3, 0.0), (-0.3, 0.0, 0.0), (0.0, 0.0, 180.0))
ROOT = Path(__file__).resolve().parent.parent


def name(goal, seed) -> str:
    return "goal_" + "_".join(f"{v:g}" for v in goal) + f"_seed{seed}"


def command(goal, seed, folder: Path) -> list:
    args = [sys.executable, "-m", "atlas_drake.run", "--goal", *(f"{v:g}" for v in goal)]
    return args + [
        "--seed",
        str(seed),
        "--no-plots",
        "--no-replay",
        "--quiet",
        "--out",
        str(folder),
    ]


def run_all(out: Path, seeds, jobs: int) -> dict:
    """name -> exit status of the walks run (those already done are not rerun)."""
    queue = [
        (g, s) for s in seeds for g in GOALS if not (out / name(g, s) / "summary.json").exists()
    ]
    running, status = [], {}
    while queue or running:
        for proc, key in list(running):
            if proc.poll() is not None:
                running.remove((proc, key))
                status[key] = proc.returncode
                (out / key / "exit_status").write_text(str(proc.returncode))
        while queue and len(running) < jobs:
            goal, seed = queue.pop(0)
            folder = out / name(goal, seed)
            folder.mkdir(parents=True, exist_ok=True)
            log = open(folder / "run.log", "w")  # noqa: SIM115 (closed with the process)
            proc = subprocess.Popen(command(goal, seed, folder), stdout=log, stderr=log, cwd=ROOT)
            running.append((proc, name(goal, seed)))
        time.sleep(1.0)
    return status


def table(out: Path, seeds) -> str:
    rows = [
        "| goal (m, m, deg) | seed | steps | sim [s] | wall [s] | position error [mm] "
        "| yaw error [deg] | least support margin [mm] | fell | exit |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for goal in GOALS:
        for seed in seeds:
            folder = out / name(goal, seed)
            g = ", ".join(f"{v:g}" for v in goal)
            if not (folder / "summary.json").exists():
                rows.append(f"| {g} | {seed} | no summary | | | | | | | |")
                continue
            s = json.loads((folder / "summary.json").read_text())
            rc = (folder / "exit_status").read_text() if (folder / "exit_status").exists() else "?"
            rows.append(
                f"| {g} | {seed} | {s['steps_completed']}/{s['steps_requested']} "
                f"| {s['sim_time_s']:.1f} | {s['wall_time_s']:.0f} "
                f"| {s['final_position_error_m'] * 1000:.1f} | {s['final_yaw_error_deg']:.2f} "
                f"| {s['min_support_margin_m'] * 1000:.1f} | {s['fell']} | {rc} |"
            )
    return "\n".join(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/goal_walks", help="folder of the run folders")
    parser.add_argument("--jobs", type=int, default=1, help="walks at a time (1 or 2)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    args = parser.parse_args()
    out = Path(args.out)
    run_all(out, args.seeds, args.jobs)
    print(table(out, args.seeds))


if __name__ == "__main__":
    main()

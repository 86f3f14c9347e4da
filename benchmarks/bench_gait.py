"""Where a step's time goes: walks of N steps and their gait figures.

For each seed, one walk of the scenario (default: the default scenario, sensor noise on,
10 steps) and, from its phase log (``atlas_drake.analysis.gait_timing``): the mean
step length, the average speed (``distance_m`` over the simulated time after the first
settle), the time per step split by part (shift, settle, swing, touch-down, re-anchor),
the vetoes, the least support margin, and the real-time factor. The mean over the seeds
closes the report.

Usage: ``python benchmarks/bench_gait.py [--steps 10] [--seeds 0 1 ...] [--scenario FILE]
[--set NAME=VALUE ...] [--json]``.
"""

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from atlas_drake.analysis.gait_timing import STEP_PARTS, walk_timing  # noqa: E402
from atlas_drake.sim.scenario import ScenarioError, load_scenario  # noqa: E402
from atlas_drake.sim.walk import walk  # noqa: E402


def gait_figures(scenario, folder: Path) -> dict:
    """One walk's gait figures (``walk_timing``) and its summary's safety and speed."""
    result = walk(scenario, folder, replay=False, plots=False, progress=False)
    s = result.summary
    meta = result.trace.meta
    figures = walk_timing(
        meta["phases"],
        meta["steps"],
        s["distance_m"],
        s["sim_time_s"],
        scenario.gait.swing.duration,
    )
    return {
        "seed": scenario.random_seed,
        **figures,
        "steps_requested": s["steps_requested"],
        "fell": s["fell"],
        "end_reason": s["end_reason"],
        "vetoed_actions": s["vetoed_actions"],
        "min_support_margin_m": s["min_support_margin_m"],
        "sim_time_s": s["sim_time_s"],
        "wall_time_s": s["wall_time_s"],
        "realtime_factor": s["realtime_factor"],
    }


def _mean(rows, key):
    values = [r[key] for r in rows if r[key] is not None]
    return float(np.mean(values)) if values else None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=10, help="steps per walk (10)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0], help="seeds (0)")
    parser.add_argument("--scenario", help="scenario YAML (default: the default scenario)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in args.seeds:
            try:
                scenario = load_scenario(args.scenario, assignments=args.set)
                scenario.gait.steps = args.steps
                scenario.random_seed = seed
                scenario.validate()
            except ScenarioError as e:
                print(f"error: {e}", file=sys.stderr)
                return 2
            rows.append(gait_figures(scenario, Path(tmp) / f"seed{seed}"))
    parts = {
        k: float(np.mean([r["time_per_step_by_part_s"][k] or 0.0 for r in rows]))
        for k in STEP_PARTS
    }
    report = {
        "walks": rows,
        "mean": {
            "mean_step_length_m": _mean(rows, "mean_step_length_m"),
            "speed_m_s": _mean(rows, "speed_m_s"),
            "time_per_step_s": _mean(rows, "time_per_step_s"),
            "time_per_step_by_part_s": parts,
            "realtime_factor": _mean(rows, "realtime_factor"),
        },
        "walked_all_steps": sum(r["steps"] == r["steps_requested"] and not r["fell"] for r in rows),
        "fell": sum(r["fell"] for r in rows),
        "vetoed_actions": sum(r["vetoed_actions"] for r in rows),
    }
    if args.json:
        print(json.dumps(report))
        return 0
    for r in rows:
        split = ", ".join(f"{k} {v:.2f}" for k, v in r["time_per_step_by_part_s"].items() if v)
        print(
            f"seed {r['seed']}: {r['steps']}/{r['steps_requested']} steps of "
            f"{r['mean_step_length_m']:.3f} m, {r['speed_m_s']:.4f} m/s, "
            f"{r['time_per_step_s'] or 0:.2f} s a step ({split}); margin "
            f"{1000 * r['min_support_margin_m']:.1f} mm, RTF {r['realtime_factor']:.2f}"
        )
    m = report["mean"]
    print(
        f"mean: {m['mean_step_length_m']:.3f} m steps, {m['speed_m_s']:.4f} m/s, "
        f"{m['time_per_step_s'] or 0:.2f} s a step; {report['walked_all_steps']}/{len(rows)} "
        f"walked every step, {report['fell']} fell"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Benchmark of the learning core: the full default experiment and one pre-training.

Measures, on this machine and in this run:
- the full default experiment, ``atlas-drake train`` (20 repetitions x 2
  approaches x 20 iterations, then the exploration/slip ablation), as a subprocess: wall
  time including interpreter start-up, imports, the figures and the files (target <= 60 s),
  and its Fig. 33 part alone as the run reports it (``wall_time_s``, target <= 20 s);
- one curriculum pre-training in the experiment's world (repetition 0's agent; target
  <= 1 s), and the median and maximum over the experiment's 20 pre-trainings;
- the baseline: one plain direct-learning run (one agent, 20 episodes in the side-10
  world), against which the figures above are given as ratios; the thesis' ~180 s for
  direct learning is reported as a reference figure.

Usage: ``python benchmarks/bench_train.py [--json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from atlas_drake.learning import (  # noqa: E402
    ApproximateQAgent,
    experiment,  # noqa: E402
    pretrain_curriculum,
    run_episode,
)

THESIS_DIRECT_LEARNING_S = 180.0  # "about three minutes" (thesis ch. 5)
TARGET_EXPERIMENT_S = 60.0  # the whole default run, ablation included
TARGET_FIGURE33_S = 20.0  # its Fig. 33 part
TARGET_PRETRAIN_S = 1.0


def repetition_zero_generators(seed: int = 0):
    """The (pairs, curriculum, direct, curriculum world, direct world) generators of
    repetition 0, as learning.experiment makes them."""
    rep = np.random.SeedSequence(seed).spawn(1)[0]
    return [np.random.default_rng(s) for s in rep.spawn(5)]


def time_pretraining(repeats: int = 3) -> float:
    """Median wall time of repetition 0's curriculum pre-training."""
    times = []
    for _ in range(repeats):
        curriculum_rng = repetition_zero_generators()[1]
        agent = ApproximateQAgent(rng=curriculum_rng)
        t0 = time.perf_counter()
        pretrain_curriculum(agent, experiment.EXPERIMENT_CURRICULUM)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def time_direct_run(iterations: int = 20, repeats: int = 5) -> float:
    """Median wall time of one direct-learning run: repetition 0's direct agent."""
    times = []
    for _ in range(repeats):
        pair_rng, _, direct_rng, _, world_rng = repetition_zero_generators()
        env = experiment.EXPERIMENT_CURRICULUM.world(experiment.TEST_SIDE, world_rng)
        pairs = [env.random_pair(pair_rng) for _ in range(iterations)]
        agent = ApproximateQAgent(rng=direct_rng)
        t0 = time.perf_counter()
        for start, goal in pairs:
            run_episode(env, agent, start, goal)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def time_experiment() -> tuple[float, dict]:
    """Wall time of the default experiment as a subprocess, and its summary."""
    with tempfile.TemporaryDirectory() as tmp:
        env = {
            **os.environ,
            "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
        }
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "atlas_drake.train", "--out", tmp, "--quiet"],
            check=True,
            cwd=ROOT,
            env=env,
        )
        wall = time.perf_counter() - t0
        summary = json.loads((Path(tmp) / "summary.json").read_text())
    return wall, summary


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()

    direct_s = time_direct_run()
    pretrain_s = time_pretraining()
    experiment_s, summary = time_experiment()
    curriculum = summary["approaches"]["curriculum"]
    report = {
        "machine": {
            "python": platform.python_version(),
            "cpus": os.cpu_count(),
            "platform": platform.platform(),
        },
        "experiment_wall_s": experiment_s,
        "experiment_in_process_wall_s": summary["total_wall_time_s"],
        "experiment_target_s": TARGET_EXPERIMENT_S,
        "figure33_part_wall_s": summary["wall_time_s"],
        "figure33_part_target_s": TARGET_FIGURE33_S,
        "ablation_wall_s": summary.get("ablation_wall_time_s"),
        "pretrain_wall_s": pretrain_s,
        "pretrain_wall_s_median_of_experiment": curriculum["pretrain_wall_s_median"],
        "pretrain_wall_s_max_of_experiment": curriculum["pretrain_wall_s_max"],
        "pretrain_target_s": TARGET_PRETRAIN_S,
        "baseline_direct_run_wall_s": direct_s,
        "experiment_over_baseline": experiment_s / direct_s,
        "pretrain_over_baseline": pretrain_s / direct_s,
        "thesis_direct_learning_s": THESIS_DIRECT_LEARNING_S,
        "experiment_over_thesis_direct": experiment_s / THESIS_DIRECT_LEARNING_S,
        "within_targets": experiment_s <= TARGET_EXPERIMENT_S
        and summary["wall_time_s"] <= TARGET_FIGURE33_S
        and pretrain_s <= TARGET_PRETRAIN_S,
    }
    if args.json:
        print(json.dumps(report, indent=1))
    else:
        print(
            f"default experiment (subprocess): {experiment_s:6.2f} s  "
            f"(target {TARGET_EXPERIMENT_S:g} s; {report['experiment_over_baseline']:.0f}x "
            f"one direct run; thesis direct learning ~{THESIS_DIRECT_LEARNING_S:g} s)"
        )
        print(
            f"  its Fig. 33 part:              {summary['wall_time_s']:6.2f} s  "
            f"(target {TARGET_FIGURE33_S:g} s); ablation {report['ablation_wall_s']:.2f} s"
        )
        print(
            f"one curriculum pre-training:     {pretrain_s:6.3f} s  "
            f"(target {TARGET_PRETRAIN_S:g} s; over the experiment median "
            f"{report['pretrain_wall_s_median_of_experiment']:.3f} s, max "
            f"{report['pretrain_wall_s_max_of_experiment']:.3f} s)"
        )
        print(f"baseline, one direct run:        {direct_s:6.4f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

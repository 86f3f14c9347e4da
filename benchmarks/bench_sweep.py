"""Benchmark of the sweep: the same 8 one-step cases on 1 and on 2 Dask workers.

Runs ``atlas_drake.sim.dask_runner.run_cases`` on one LocalCluster worker and on two (fresh
folders each), ``--rounds`` times in the order 1 2 2 1 1 2 ... (with an even number of
rounds a machine that drifts steadily slower or faster through the run favours neither);
reports each sweep's wall time, their ratio (``speedup_2_over_1`` = all 1-worker walls /
all 2-worker walls, target >= 1.8 on a 2-core machine) and whether every sweep's results
are identical (every row, wall times aside).

The machine's own baseline, measured in the same run first: the plant alone
(``bench_standing.plant_only``) simulating ``--baseline-time`` seconds in one process,
then in two processes at once (released together by a barrier, after their imports).
``machine_speedup_2_over_1`` = 2 x (one alone) / (the two together): what two
processes of this kind of work gain on this machine at all, the ceiling of the sweep's
speed-up; ``sweep_over_machine`` is the sweep's fraction of it.

Usage: ``python benchmarks/bench_sweep.py [--json] [--cases 8] [--rounds 2] [--baseline-time 10]``.
"""

import argparse
import json
import multiprocessing
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from atlas_drake.sim.campaign import load_spec  # noqa: E402
from atlas_drake.sim.dask_runner import run_cases  # noqa: E402

TIMES = ("wall_time_s",)


def _plant_alone(barrier, results, duration: float) -> None:
    """In a worker process: imports, waits for the others, then times the plant alone."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_standing import plant_only

    from atlas_drake.sim.scenario import Scenario

    barrier.wait()
    start = time.perf_counter()
    plant_only(Scenario(), duration)
    results.put(time.perf_counter() - start)


def machine_speedup(duration: float) -> dict:
    """The plant alone for ``duration`` s in 1 process, then in 2 at once (module
    docstring): wall seconds and 2 x one / two."""
    context = multiprocessing.get_context("spawn")
    walls = {}
    for n in (1, 2):
        barrier, results = context.Barrier(n), context.Queue()
        procs = [
            context.Process(target=_plant_alone, args=(barrier, results, duration))
            for _ in range(n)
        ]
        for p in procs:
            p.start()
        times = [results.get() for _ in procs]
        for p in procs:
            p.join()
        walls[n] = max(times)
    return {
        "plant_alone_1_process_s": round(walls[1], 2),
        "plant_alone_2_processes_s": round(walls[2], 2),
        "machine_speedup_2_over_1": round(2.0 * walls[1] / walls[2], 3),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--cases", type=int, default=8)
    parser.add_argument("--rounds", type=int, default=2, help="sweeps per worker count")
    parser.add_argument("--baseline-time", type=float, default=10.0)
    args = parser.parse_args()
    if args.cases < 1 or args.rounds < 1:
        parser.error("--cases and --rounds must be at least 1")
    machine = machine_speedup(args.baseline_time)
    with tempfile.TemporaryDirectory() as tmp:
        spec_path = Path(tmp) / "spec.yaml"
        seeds = list(range(args.cases))
        spec_path.write_text(f"base: {{gait: {{steps: 1}}}}\naxes: {{random_seed: {seeds}}}\n")
        spec = load_spec(spec_path)
        walls, results = {1: [], 2: []}, []
        for sweep in range(2 * args.rounds):
            workers = (1, 2, 2, 1)[sweep % 4]
            start = time.perf_counter()
            rows = run_cases(spec, Path(tmp) / f"sweep{sweep}", workers, None, quiet=True)
            walls[workers].append(time.perf_counter() - start)
            results.append([{k: v for k, v in r.items() if k not in TIMES} for r in rows])
    speedup = sum(walls[1]) / sum(walls[2])
    report = {
        "cases": args.cases,
        "rounds": args.rounds,
        "walls_1_worker_s": [round(w, 2) for w in walls[1]],
        "walls_2_workers_s": [round(w, 2) for w in walls[2]],
        "speedup_2_over_1": round(speedup, 3),
        **machine,
        "sweep_over_machine": round(speedup / machine["machine_speedup_2_over_1"], 3),
        "identical_results": all(r == results[0] for r in results),
        "successes": min(sum(r["success"] for r in rows) for rows in results),
    }
    if args.json:
        print(json.dumps(report))
    else:
        for k, v in report.items():
            print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

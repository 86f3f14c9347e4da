"""The walk against the plant alone: ``walk_over_plant_ratio`` of the default 2-step walk.

One run measures both: the closed-loop 2-step walk (seed 0, default scenario: the
whole-body QP on noisy sensors) simulating 14 s, and the plant alone simulating the same
time with the same step, once just before the walk and once just after (the ratio is
to their mean, so a machine drifting through the run moves both sides alike); also the
same walk on the exact state (``:perfect``) and with the computed-torque baseline, for
comparison. Reports wall and CPU (process) ratios and the controller's tick median.

Usage: ``python benchmarks/bench_walk.py [--json] [--modes whole_body_qp ...]``.
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from atlas_drake.sim.scenario import Scenario  # noqa: E402
from atlas_drake.sim.station import make_simulator  # noqa: E402

#: Simulated time of the walk ratio [s]: a 2-step walk of the default scenario (seed 0)
#: takes about 13.5 s to walk both steps and stand.
WALK_SIM_TIME = 14.0


def walk_ratio(mode: str) -> dict:
    """A 2-step walk (seed 0, pre-trained agents) for ``WALK_SIM_TIME`` against the plant
    alone for the same time and step, run before and after the walk (the mean of the
    two); wall and CPU (process) time of AdvanceTo only. On a shared, loaded machine
    the CPU-time ratio is the steadier figure."""
    from atlas_drake.exams import _walk_station

    label = mode  # as asked: with its ":perfect" or "@N" suffix
    scenario = Scenario()
    scenario.gait.steps = 2
    if mode.endswith(":perfect"):  # the exact state: the controller without the sensing
        mode = mode.removesuffix(":perfect")
        scenario.sensors.mode = "perfect"
    if mode.startswith("whole_body_qp@"):
        scenario.controller.mode = "whole_body_qp"
        cycle = 1e-3 * float(mode.split("@")[1])  # the controller's and sensing's cycle
        scenario.controller.whole_body_qp.solve_period = cycle
        scenario.sensors.period = cycle
    else:
        scenario.controller.mode = mode
    station = _walk_station(scenario)
    simulator = make_simulator(station)
    before = plant_alone(WALK_SIM_TIME)
    wall, cpu = time.perf_counter(), time.process_time()
    simulator.AdvanceTo(WALK_SIM_TIME)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    after = plant_alone(WALK_SIM_TIME)
    plant_wall, plant_cpu = np.mean([before, after], axis=0)
    planner = station.targets.GetSubsystemByName("planner")
    ticks = station.controller.tick_times_us
    return {
        "mode": label,
        "steps_completed": planner.plan(
            planner.GetMyContextFromRoot(simulator.get_context())
        ).steps_completed,
        "sim_time_s": WALK_SIM_TIME,
        "walk_wall_s": wall,
        "walk_cpu_s": cpu,
        "plant_alone_wall_s": plant_wall,
        "plant_alone_cpu_s": plant_cpu,
        "plant_alone_wall_before_after_s": [before[0], after[0]],
        "walk_over_plant_ratio": wall / plant_wall,
        "walk_over_plant_cpu_ratio": cpu / plant_cpu,
        "controller_tick_us_mean": float(np.mean(ticks)),
        "controller_tick_us_median": float(np.median(ticks)),
        "controller_share_of_walk": float(np.sum(ticks) * 1e-6 / wall),
    }


def plant_alone(duration: float) -> tuple[float, float]:
    """(wall, CPU) seconds of the plant alone (bench_standing.plant_only's diagram)."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_standing import plant_only

    result = plant_only(Scenario(), duration)
    return result["wall_s"], result["cpu_s"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument(
        "--modes",
        nargs="+",
        default=["whole_body_qp", "whole_body_qp:perfect", "computed_torque:perfect"],
        help="controller modes (whole_body_qp@N: solve and sense each N ms; :perfect: exact state)",
    )
    args = parser.parse_args()
    results = [walk_ratio(mode) for mode in args.modes]
    report = {"walk_over_plant_ratio": results[0]["walk_over_plant_ratio"], "walks": results}
    print(json.dumps(report) if args.json else json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The walk against the plant alone: ``walk_over_plant_ratio`` of the default 2-step walk.

One run measures both: the closed-loop 2-step walk (seed 0, default scenario: the
whole-body QP on noisy sensors) simulating 14 s, and the plant alone simulating the same
time with the same step, the two advancing in turns of 0.5 s of simulated time (so a
machine drifting through the run moves both sides alike); also the same walk on the
exact state (``:perfect``), with the computed-torque baseline, and with another
control cycle (``whole_body_qp@5``: sensing and solving each 5 ms instead of the
default 10), for comparison. Reports wall and CPU (process) ratios and the controller's
tick median.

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
#: The walk and the plant alone advance in turns of this much simulated time [s], so that
#: both run on the machine as it is in the same few seconds (``walk_ratio``).
TURN_SIM_TIME = 0.5


def walk_ratio(mode: str) -> dict:
    """A 2-step walk (seed 0, pre-trained agents) for ``WALK_SIM_TIME`` against the plant
    alone for the same time and step; wall and CPU (process) time of AdvanceTo only.

    The two simulations advance in turns of ``TURN_SIM_TIME`` (the walk first in even
    turns, the plant first in odd ones), and each side's times are summed. Run one after
    the other instead (the plant alone before and after a 40 s walk), the same code's
    ratio ranged from 2.0 to 3.2 on this shared 2-core machine, whose speed drifts
    within a minute and moves the plant's C++ and the controllers' Python differently;
    in turns, both see the same machine."""
    from bench_standing import plant_only_simulator

    from atlas_drake.sim.controller_exams import walk_station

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
    station = walk_station(scenario)
    simulator = make_simulator(station)
    plant_simulator = plant_only_simulator(Scenario())[0]
    times = {"walk": np.zeros(2), "plant": np.zeros(2)}  # (wall, CPU) [s]
    turn_ratios = []
    turns = int(round(WALK_SIM_TIME / TURN_SIM_TIME))
    for k in range(turns):
        t = min((k + 1) * TURN_SIM_TIME, WALK_SIM_TIME)
        turn = {}
        order = (("walk", simulator), ("plant", plant_simulator))
        for name, sim in order if k % 2 == 0 else order[::-1]:
            wall, cpu = time.perf_counter(), time.process_time()
            sim.AdvanceTo(t)
            turn[name] = np.array([time.perf_counter() - wall, time.process_time() - cpu])
            times[name] += turn[name]
        turn_ratios.append(turn["walk"][0] / turn["plant"][0])
    (wall, cpu), (plant_wall, plant_cpu) = times["walk"], times["plant"]
    planner = station.targets.GetSubsystemByName("planner")
    ticks = station.controller.tick_times_us
    return {
        "mode": label,
        "steps_completed": planner.plan(
            planner.GetMyContextFromRoot(simulator.get_context())
        ).steps_completed,
        "sim_time_s": WALK_SIM_TIME,
        "turn_sim_time_s": TURN_SIM_TIME,
        "walk_wall_s": wall,
        "walk_cpu_s": cpu,
        "plant_alone_wall_s": plant_wall,
        "plant_alone_cpu_s": plant_cpu,
        "walk_over_plant_ratio": wall / plant_wall,
        "walk_over_plant_cpu_ratio": cpu / plant_cpu,
        # Per turn: the walk's phases cost differently (single support solves more).
        "turn_ratio_quartiles": [float(v) for v in np.percentile(turn_ratios, [25, 50, 75])],
        "controller_tick_us_mean": float(np.mean(ticks)),
        "controller_tick_us_median": float(np.median(ticks)),
        "controller_share_of_walk": float(np.sum(ticks) * 1e-6 / wall),
    }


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

"""Benchmark of standing: the closed loop against the plant alone, and one controller tick.

Simulates ``--duration`` seconds (default 5) of standing twice in one run:
- the full closed loop, ``diagram.build_station(Scenario())`` (plant + Python
  ComputedTorqueController + target source + loggers), from the nominal posture;
- the plant alone holding the same posture with Drake's built-in implicit PD
  actuators (the ceiling: no Python systems, same plant config and initial state).

Then times the controller's output computation in isolation on realistic inputs
(a logged state and the logged targets, FixValue'd into a controller context; the
state changes slightly every call so the cache is invalidated), in double support
and, at the nominal posture, in single support on the right foot (the CoM is then
between the feet, so that tick takes the NNLS path), and breaks one double-support
tick down into the Drake calls it makes.

Prints, and with ``--json`` emits one JSON object with ``controller_tick_us_median``,
``closed_loop_wall_s``, ``plant_only_wall_s``, ``overhead_ratio`` (closed / plant-only),
``max_joint_error_deg``, ``pelvis_drift_m`` and extras. Targets on the 2-core
development machine: tick median <= 150 us, overhead ratio <= 1.6.

Usage: ``python benchmarks/bench_standing.py [--json] [--duration 5]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from importlib import metadata
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pydrake.multibody.plant import AddMultibodyPlant  # noqa: E402
from pydrake.multibody.tree import (  # noqa: E402
    JacobianWrtVariable,
    JointActuatorIndex,
    MultibodyForces,
    PdControllerGains,
)
from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput  # noqa: E402

from atlas_drake.control.wrench import DIAGNOSTIC_NAMES  # noqa: E402
from atlas_drake.robot.contact import SIDES, SupportMode  # noqa: E402
from atlas_drake.robot.model import add_atlas, nominal_posture  # noqa: E402
from atlas_drake.sim.scenario import Scenario  # noqa: E402
from atlas_drake.sim.station import build_station, make_simulator  # noqa: E402

TARGET_TICK_US = 150.0
TARGET_OVERHEAD = 1.6
#: Implicit PD gains of the plant-only baseline [N m/rad, N m s/rad]: stiff enough
#: that the posture holds to well under a degree (checked and reported).
PD_KP = 1e4
PD_KD = 1e2


def _joint_error_deg(q_index, targets_q: np.ndarray, states: np.ndarray) -> float:
    return float(np.degrees(np.abs(targets_q - states[:, q_index])).max())


def closed_loop(scenario: Scenario, duration: float) -> dict:
    """The full station from the nominal posture; wall time of AdvanceTo only."""
    start = time.perf_counter()
    station = build_station(scenario)
    simulator = make_simulator(station)
    build = time.perf_counter() - start
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    wall = time.perf_counter() - start
    context = simulator.get_context()
    _, x = station.log("state", context)
    _, targets = station.log("targets", context)
    _, diag = station.log("diagnostics", context)
    n = len(station.model.joint_names)
    return {
        "station": station,
        "states": x,
        "targets": targets,
        "build_s": build,
        "wall_s": wall,
        "max_joint_error_deg": _joint_error_deg(station.model.q_index, targets[:, :n], x),
        "pelvis_drift_m": float(np.linalg.norm(x[-1, 4:7] - x[0, 4:7])),
        "feasible_fraction": float(diag[:, DIAGNOSTIC_NAMES.index("feasible")].mean()),
        # Ticks timed inside the simulation, between the plant's and the loggers' work
        # (colder caches than the isolated loop of controller_tick).
        "tick_in_loop_us_median": float(np.median(station.controller.tick_times_us)),
    }


def plant_only_simulator(scenario: Scenario):
    """(simulator, state logger, model, q_d) of the plant alone: implicit PD actuators
    holding the nominal posture, initialised at it."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(scenario.plant_config, builder)
    model = add_atlas(
        plant,
        scenario.model_url,
        scenario.ground_static_friction,
        scenario.ground_dynamic_friction,
    )
    # GetJointActuatorIndices() is empty before Finalize: index the actuators directly.
    for i in range(plant.num_actuators()):
        plant.get_mutable_joint_actuator(JointActuatorIndex(i)).set_controller_gains(
            PdControllerGains(p=PD_KP, d=PD_KD)
        )
    plant.Finalize()
    model.finalize(plant)
    q_nominal = nominal_posture(plant, model, scenario.stand)
    q_d = q_nominal[model.q_index]
    desired = builder.AddSystem(ConstantVectorSource(np.concatenate([q_d, np.zeros_like(q_d)])))
    nu = plant.num_actuated_dofs(model.instance)
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(nu)))
    builder.Connect(desired.get_output_port(), plant.get_desired_state_input_port(model.instance))
    builder.Connect(zero.get_output_port(), plant.get_actuation_input_port(model.instance))
    logger = LogVectorOutput(
        plant.get_state_output_port(model.instance), builder, scenario.publish_period
    )
    diagram = builder.Build()
    simulator = Simulator(diagram)
    plant_context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetPositions(plant_context, q_nominal)
    plant.SetVelocities(plant_context, np.zeros(plant.num_velocities()))
    simulator.Initialize()
    return simulator, logger, model, q_d


def plant_only(scenario: Scenario, duration: float) -> dict:
    """The plant with implicit PD actuators holding the nominal posture."""
    start = time.perf_counter()
    simulator, logger, model, q_d = plant_only_simulator(scenario)
    build = time.perf_counter() - start
    start, cpu = time.perf_counter(), time.process_time()
    simulator.AdvanceTo(duration)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    x = logger.FindLog(simulator.get_context()).data().T
    return {
        "build_s": build,
        "wall_s": wall,
        "cpu_s": cpu,
        "max_joint_error_deg": _joint_error_deg(model.q_index, q_d[None, :], x),
        "pelvis_drift_m": float(np.linalg.norm(x[-1, 4:7] - x[0, 4:7])),
    }


def _median_us(samples_ns: list[int]) -> float:
    return float(np.median(samples_ns) / 1e3)


def controller_tick(station, x: np.ndarray, desired: np.ndarray, mode: int, calls: int) -> dict:
    """Median wall time [us] of ``actuation.Eval`` on a fixed-input controller context."""
    controller = station.controller
    ctx = controller.CreateDefaultContext()
    state_value = controller.GetInputPort("estimated_state").FixValue(ctx, x)
    controller.GetInputPort("desired_state").FixValue(ctx, desired)
    controller.GetInputPort("support_mode").FixValue(ctx, [float(mode)])
    actuation = controller.GetOutputPort("actuation")
    diagnostics = controller.GetOutputPort("diagnostics")
    x = np.array(x, dtype=float)
    iv = station.plant.num_positions() + 6  # a joint velocity entry
    samples = []
    for i in range(calls + 20):
        x[iv] += 1e-9 if i % 2 == 0 else -1e-9
        # GetMutableData() is what invalidates the controller's cache: call it each time.
        state_value.GetMutableData().get_mutable_value().SetFromVector(x)
        t0 = time.perf_counter_ns()
        actuation.Eval(ctx)
        t1 = time.perf_counter_ns()
        if i >= 20:  # warm-up
            samples.append(t1 - t0)
    solver = diagnostics.Eval(ctx)[DIAGNOSTIC_NAMES.index("solver")]
    return {
        "median_us": _median_us(samples),
        "p90_us": float(np.percentile(samples, 90) / 1e3),
        "solver": int(solver),
    }


def tick_breakdown(station, x: np.ndarray, calls: int) -> dict:
    """Median [us] of each Drake call one double-support computed-torque tick makes,
    in the controller's order, on the controller's own plant context."""
    plant = station.plant
    ctx = plant.CreateDefaultContext()
    forces = MultibodyForces(plant)
    world = plant.world_frame()
    soles = {s: station.model.sole_frame(plant, s) for s in SIDES}
    kv, zero3 = JacobianWrtVariable.kV, np.zeros(3)
    vdot = np.zeros(plant.num_velocities())
    instances = [station.model.instance]
    x = np.array(x, dtype=float)
    iv = plant.num_positions() + 6

    def jac(frame, frame_a):
        return plant.CalcJacobianSpatialVelocity(ctx, kv, frame, zero3, frame_a, frame)

    def bias(frame, frame_a):
        return plant.CalcBiasSpatialAcceleration(ctx, kv, frame, zero3, frame_a, frame)

    def set_state():
        x[iv] += 1e-9
        plant.SetPositionsAndVelocities(ctx, x)

    steps = {
        "set_state": set_state,
        "sole_jacobians_2": lambda: (jac(soles["left"], world), jac(soles["right"], world)),
        "relative_jacobian": lambda: jac(soles["left"], soles["right"]),
        "relative_bias": lambda: bias(soles["left"], soles["right"]),
        "stance_bias": lambda: bias(soles["right"], world),
        "force_elements": lambda: plant.CalcForceElementsContribution(ctx, forces),
        "inverse_dynamics": lambda: plant.CalcInverseDynamics(ctx, vdot, forces),
        "com_and_sole_poses": lambda: (
            soles["left"].CalcPoseInWorld(ctx),
            soles["right"].CalcPoseInWorld(ctx),
            plant.CalcCenterOfMassPositionInWorld(ctx, instances),
        ),
    }
    samples = {name: [] for name in steps}
    for i in range(calls + 20):
        for name, fn in steps.items():  # in order: later calls reuse the kinematics cache
            t0 = time.perf_counter_ns()
            fn()
            t1 = time.perf_counter_ns()
            if i >= 20:
                samples[name].append(t1 - t0)
    out = {name: round(_median_us(s), 1) for name, s in samples.items()}
    out["drake_calls_total"] = round(sum(out.values()), 1)
    return out


def tick_profile(station, x: np.ndarray, desired: np.ndarray, calls: int) -> dict:
    """Median [us] per double-support tick spent inside each of the controller's helper
    methods (inclusive: ``consistent_acceleration`` contains its Jacobian and bias calls),
    measured by wrapping them on the instance; ``rest`` is the remainder of the tick (port
    Evals, error and gains, inverse dynamics, clamping, cache bookkeeping)."""
    controller = station.controller
    # name -> (the object, its method) the tick calls through an attribute.
    parts = {
        "consistent_acceleration": (controller._accelerations, "accelerations"),
        "distribute": (controller._wrenches, "distribute"),
        "left_share": (controller, "_left_share"),
    }
    names = tuple(parts)
    spent = {name: 0 for name in names}
    originals = {name: getattr(obj, attr) for name, (obj, attr) in parts.items()}

    def wrap(name, fn):
        def timed(*args, **kwargs):
            t0 = time.perf_counter_ns()
            out = fn(*args, **kwargs)
            spent[name] += time.perf_counter_ns() - t0
            return out

        return timed

    for name, (obj, attr) in parts.items():
        setattr(obj, attr, wrap(name, originals[name]))
    try:
        ctx = controller.CreateDefaultContext()
        state_value = controller.GetInputPort("estimated_state").FixValue(ctx, x)
        controller.GetInputPort("desired_state").FixValue(ctx, desired)
        controller.GetInputPort("support_mode").FixValue(ctx, [float(SupportMode.DOUBLE)])
        actuation = controller.GetOutputPort("actuation")
        x = np.array(x, dtype=float)
        iv = station.plant.num_positions() + 6
        rows = []
        for i in range(calls + 20):
            x[iv] += 1e-9 if i % 2 == 0 else -1e-9
            state_value.GetMutableData().get_mutable_value().SetFromVector(x)
            for name in names:
                spent[name] = 0
            t0 = time.perf_counter_ns()
            actuation.Eval(ctx)
            total = time.perf_counter_ns() - t0
            if i >= 20:
                rows.append([spent[n] for n in names] + [total])
    finally:
        for obj, attr in parts.values():
            delattr(obj, attr)  # back to the class's methods
    med = np.median(np.array(rows), axis=0) / 1e3
    out = {name: round(float(v), 1) for name, v in zip(names, med[:-1], strict=True)}
    out["tick_total"] = round(float(med[-1]), 1)
    top = out["consistent_acceleration"] + out["distribute"] + out["left_share"]
    out["rest"] = round(out["tick_total"] - top, 1)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--duration", type=float, default=5.0, help="simulated seconds (5)")
    parser.add_argument("--calls", type=int, default=2000, help="timed controller ticks (2000)")
    args = parser.parse_args()
    if args.duration <= 0 or args.calls < 1:
        parser.error("--duration must be > 0 and --calls >= 1")

    scenario = Scenario()
    # This benchmark times ComputedTorqueController's tick and its internals (the
    # whole-body QP, now the default, has benchmarks/bench_qp.py).
    scenario.controller.mode = "computed_torque"
    scenario.sensors.mode = "perfect"  # the controller alone, on the exact state
    closed = closed_loop(scenario, args.duration)
    ceiling = plant_only(scenario, args.duration)
    station = closed["station"]
    n = len(station.model.joint_names)

    # Realistic inputs: the last logged state and targets of the closed-loop run.
    x_end, desired = closed["states"][-1], closed["targets"][-1]
    double = controller_tick(station, x_end, desired, int(SupportMode.DOUBLE), args.calls)
    x_nominal = np.concatenate([station.q_nominal, np.zeros(station.plant.num_velocities())])
    q_d = station.q_nominal[station.model.q_index]
    single = controller_tick(
        station, x_nominal, np.concatenate([q_d, np.zeros(n)]), int(SupportMode.RIGHT), args.calls
    )
    breakdown = tick_breakdown(station, x_end, args.calls)
    breakdown["python_and_numpy"] = round(double["median_us"] - breakdown["drake_calls_total"], 1)
    profile = tick_profile(station, x_end, desired, args.calls)

    sim = args.duration
    result = {
        "controller_tick_us_median": round(double["median_us"], 1),
        "closed_loop_wall_s": round(closed["wall_s"], 3),
        "plant_only_wall_s": round(ceiling["wall_s"], 3),
        "overhead_ratio": round(closed["wall_s"] / ceiling["wall_s"], 3),
        "max_joint_error_deg": round(closed["max_joint_error_deg"], 4),
        "pelvis_drift_m": round(closed["pelvis_drift_m"], 5),
        # extras
        "controller_tick_us_p90": round(double["p90_us"], 1),
        "controller_tick_us_median_in_loop": round(closed["tick_in_loop_us_median"], 1),
        "controller_tick_solver": double["solver"],
        "controller_tick_us_median_single_support": round(single["median_us"], 1),
        "controller_tick_solver_single_support": single["solver"],
        "tick_breakdown_us": breakdown,
        "tick_profile_us": profile,
        "plant_only_max_joint_error_deg": round(ceiling["max_joint_error_deg"], 4),
        "plant_only_pelvis_drift_m": round(ceiling["pelvis_drift_m"], 5),
        "plant_only_pd_gains": {"p": PD_KP, "d": PD_KD},
        "closed_loop_realtime_factor": round(sim / closed["wall_s"], 3),
        "plant_only_realtime_factor": round(sim / ceiling["wall_s"], 3),
        "closed_loop_feasible_fraction": closed["feasible_fraction"],
        "closed_loop_build_s": round(closed["build_s"], 3),
        "plant_only_build_s": round(ceiling["build_s"], 3),
        "duration_s": sim,
        "time_step_s": scenario.plant_config.time_step,
        "tick_calls": args.calls,
        "targets": {"controller_tick_us_median": TARGET_TICK_US, "overhead_ratio": TARGET_OVERHEAD},
        "meets_targets": bool(
            double["median_us"] <= TARGET_TICK_US
            and closed["wall_s"] / ceiling["wall_s"] <= TARGET_OVERHEAD
        ),
        "drake_version": metadata.version("drake"),
        "python": platform.python_version(),
        "cpus": os.cpu_count(),
    }
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"standing {sim:g} s, plant step {scenario.plant_config.time_step * 1e3:g} ms")
    print(
        f"  closed loop : {closed['wall_s']:.2f} s wall "
        f"({result['closed_loop_realtime_factor']:.2f}x real time), max joint error "
        f"{closed['max_joint_error_deg']:.3f} deg, pelvis drift "
        f"{closed['pelvis_drift_m'] * 1e3:.2f} mm"
    )
    print(
        f"  plant only  : {ceiling['wall_s']:.2f} s wall "
        f"({result['plant_only_realtime_factor']:.2f}x real time), max joint error "
        f"{ceiling['max_joint_error_deg']:.3f} deg, pelvis drift "
        f"{ceiling['pelvis_drift_m'] * 1e3:.2f} mm (implicit PD p={PD_KP:g}, d={PD_KD:g})"
    )
    print(
        f"  overhead ratio (closed / plant only): {result['overhead_ratio']:.2f}"
        f"  (target <= {TARGET_OVERHEAD})"
    )
    print(
        f"  controller tick median: double support {double['median_us']:.0f} us "
        f"(target <= {TARGET_TICK_US:g}), single support {single['median_us']:.0f} us "
        f"(solver {single['solver']})"
    )
    print(
        "  one double-support tick, Drake calls [us]: "
        + ", ".join(f"{k} {v}" for k, v in breakdown.items())
    )
    print(
        "  one double-support tick, controller methods [us]: "
        + ", ".join(f"{k} {v}" for k, v in profile.items())
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

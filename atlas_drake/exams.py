"""The controller's exams: stand still, track a scripted move, take one scripted step.

Each ``run_*`` builds the station with ``sim.station.build_station``, simulates, and
returns a dict of measured figures (JSON-ready). The tests assert on them; this
command prints them::

    python -m atlas_drake.exams [--json] [--scenario FILE] [--only stand,tracking,step]
"""

import json
import sys
import time

import numpy as np
from pydrake.systems.framework import EventStatus

from atlas_drake.cli import OneLineParser
from atlas_drake.control.wrench import DIAGNOSTIC_NAMES
from atlas_drake.kinematics.motion import Sinusoid
from atlas_drake.planning.motion_targets import MotionTargets
from atlas_drake.planning.scripted_step import ScriptedStep, StepPhase
from atlas_drake.robot.contact import SIDES, SupportMode, other_side
from atlas_drake.sim.scenario import Scenario, ScenarioError, load_scenario
from atlas_drake.sim.station import Station, build_station, make_simulator

#: The scripted move of the tracking exam: joint -> amplitude [deg] at 0.5 Hz.
TRACKING_MOVE_DEG = {
    "back_bky": 4.0,  # torso pitch
    "l_arm_shz": 8.0,  # arm swing
    "r_arm_shz": -8.0,
    "l_arm_elx": 8.0,  # elbows (nominal 0.4 rad bent, clear of their limits)
    "r_arm_elx": -8.0,
}


def _simulate(station: Station, duration: float):
    """Runs to ``duration`` or to a fall; returns (simulator, wall time [s])."""
    simulator = make_simulator(station)
    plant, pelvis = station.plant, station.model.pelvis(station.plant)

    def monitor(root_context):
        z = plant.EvalBodyPoseInWorld(
            plant.GetMyContextFromRoot(root_context), pelvis
        ).translation()[2]
        if z < station.scenario.safety.fall_pelvis_height:
            return EventStatus.ReachedTermination(station.diagram, "fell")
        return EventStatus.DidNothing()

    simulator.set_monitor(monitor)
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    return simulator, time.perf_counter() - start


def _joint_errors_deg(station: Station, context) -> np.ndarray:
    """|q_d - q| per logged sample and joint [deg], (N, 30)."""
    _, x = station.log("state", context)
    _, targets = station.log("targets", context)
    n = len(station.model.joint_names)
    return np.degrees(np.abs(targets[:, :n] - x[:, station.model.q_index]))


def _sole_positions(station: Station, states: np.ndarray) -> dict:
    """side -> (N, 3) sole-centre positions p_WSo along logged states."""
    plant = station.plant
    ctx = plant.CreateDefaultContext()
    out = {s: [] for s in SIDES}
    for x in states:
        plant.SetPositions(ctx, x[: plant.num_positions()])
        for s in SIDES:
            out[s].append(station.model.sole_frame(plant, s).CalcPoseInWorld(ctx).translation())
    return {s: np.array(v) for s, v in out.items()}


def _common(station: Station, simulator, wall: float) -> dict:
    context = simulator.get_context()
    t, x = station.log("state", context)
    _, diag = station.log("diagnostics", context)
    errors = _joint_errors_deg(station, context)
    pelvis_z = x[:, 6]
    return {
        "sim_time_s": float(context.get_time()),
        "wall_time_s": wall,
        "realtime_factor": float(context.get_time() / wall) if wall > 0 else None,
        "fell": bool(pelvis_z.min() < station.scenario.safety.fall_pelvis_height),
        "max_joint_error_deg": float(errors.max()),
        "rms_joint_error_deg": float(np.sqrt(np.mean(errors**2))),
        "feasible_fraction": float(diag[:, DIAGNOSTIC_NAMES.index("feasible")].mean()),
        "samples": len(t),
    }


def run_stand(scenario: Scenario, duration: float | None = None) -> dict:
    """Stand at the nominal posture: drift, joint error and foot slip."""
    station = build_station(scenario)
    simulator, wall = _simulate(station, duration or scenario.stand_duration)
    result = _common(station, simulator, wall)
    _, x = station.log("state", simulator.get_context())
    soles = _sole_positions(station, x)
    slip = max(float(np.max(np.linalg.norm(p[:, :2] - p[0, :2], axis=1))) for p in soles.values())
    result.update(
        pelvis_height_drift_m=float(abs(x[-1, 6] - x[0, 6])),
        pelvis_drift_m=float(np.linalg.norm(x[-1, 4:7] - x[0, 4:7])),
        foot_slip_m=slip,
    )
    return result


def scripted_move(parts) -> MotionTargets:
    """The tracking exam's target source: TRACKING_MOVE_DEG at 0.5 Hz about the
    nominal posture, in double support (a ``diagram.TargetFactory``)."""
    model = parts.model
    amplitude = np.zeros(len(model.joint_names))
    for name, deg in TRACKING_MOVE_DEG.items():
        amplitude[model.index(name)] = np.radians(deg)
    q0 = parts.q_nominal[model.q_index]
    return MotionTargets(Sinusoid(q0, amplitude, 0.5), SupportMode.DOUBLE)


def simulate_tracking(scenario: Scenario, mode: str, duration: float = 4.0):
    """(station, simulator, wall time [s]) of the scripted move under one mode."""
    station = build_station(_with_mode(scenario, mode), scripted_move)
    simulator, wall = _simulate(station, duration)
    return station, simulator, wall


def tracking_series(scenario: Scenario, mode: str, duration: float = 4.0) -> dict:
    """Time series of the scripted move: ``t`` (N,) [s], ``q`` and ``q_d`` (N, 30) [rad]
    in actuator order, and the joint ``names``."""
    station, simulator, _ = simulate_tracking(scenario, mode, duration)
    t, x = station.log("state", simulator.get_context())
    _, targets = station.log("targets", simulator.get_context())
    n = len(station.model.joint_names)
    return {
        "t": t,
        "q": x[:, station.model.q_index],
        "q_d": targets[:, :n],
        "names": list(station.model.joint_names),
    }


def run_tracking(scenario: Scenario, mode: str, duration: float = 4.0) -> dict:
    """Track the scripted torso-pitch and arm-swing move with one controller mode."""
    station, simulator, wall = simulate_tracking(scenario, mode, duration)
    result = _common(station, simulator, wall)
    result["mode"] = mode
    return result


def run_load_transfer(scenario: Scenario) -> dict:
    """One scripted step (``stepping.ScriptedStep``); figures per foot, every tick logged."""
    scenario = _copy(scenario)
    scenario.publish_period = scenario.plant_config.time_step  # log every controller tick
    cfg = scenario.load_transfer

    def targets(parts):
        return ScriptedStep(parts.plant, parts.model, parts.q_nominal, cfg)

    station = build_station(scenario, targets)
    duration = 4 * cfg.shift_duration + 2 * cfg.settle_duration + cfg.swing.duration + 2.0
    simulator, wall = _simulate(station, duration)
    result = _common(station, simulator, wall)
    context = simulator.get_context()
    t, diag = station.log("diagnostics", context)
    _, status = station.log("step_status", context)
    _, x = station.log("state", context)
    swing = other_side(cfg.stance_foot)
    col = {n: i for i, n in enumerate(DIAGNOSTIC_NAMES)}
    per_foot = {}
    for side in SIDES:
        stance = diag[:, col[f"{side}_in_stance"]] > 0.5
        per_foot[side] = {
            "min_normal_force_n": float(diag[stance, col[f"{side}_f_z"]].min()),
            "min_cop_margin_m": float(diag[stance, col[f"{side}_cop_margin"]].min()),
            "max_friction_ratio": float(diag[stance, col[f"{side}_friction_ratio"]].max()),
        }
    soles = _sole_positions(station, x[[0, -1]])
    phase = status[:, 0]
    result.update(
        final_phase=StepPhase(int(phase[-1])).name,
        touchdown_time_s=float(status[-1, 1]),
        single_support_s=float(
            np.sum(phase == StepPhase.SWING) + np.sum(phase == StepPhase.WAIT_TOUCHDOWN)
        )
        * scenario.publish_period,
        infeasible_ticks=int(np.sum(diag[:, col["feasible"]] < 0.5)),
        reprojected_ticks=int(np.sum(diag[:, col["solver"]] == 2)),
        max_residual=float(diag[:, col["residual"]].max()),
        feet=per_foot,
        step_length_m=float(soles[swing][-1, 0] - soles[swing][0, 0]),
        pelvis_forward_m=float(x[-1, 4] - x[0, 4]),
        ticks=len(t),
    )
    return result


def _copy(scenario: Scenario) -> Scenario:
    return load_scenario(defaults=scenario)


def _with_mode(scenario: Scenario, mode: str) -> Scenario:
    scenario = _copy(scenario)
    scenario.controller.mode = mode
    return scenario.validate()


def main(argv=None) -> int:
    parser = OneLineParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", help="scenario YAML overriding the defaults")
    parser.add_argument("--scenario-text", help="YAML text applied after --scenario")
    parser.add_argument(
        "--set", action="append", default=[], metavar="NAME=VALUE", help="one scenario value"
    )
    parser.add_argument("--only", default="stand,tracking,step", help="comma-separated exams")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    try:
        scenario = load_scenario(args.scenario, data=args.scenario_text, assignments=args.set)
    except ScenarioError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    chosen = args.only.split(",")
    unknown = set(chosen) - {"stand", "tracking", "step"}
    if unknown:
        print(f"error: unknown exam(s): {', '.join(sorted(unknown))}", file=sys.stderr)
        return 2
    out = {}
    if "stand" in chosen:
        out["stand"] = run_stand(scenario)
    if "tracking" in chosen:
        out["tracking"] = {m: run_tracking(scenario, m) for m in ("computed_torque", "pd_gravity")}
    if "step" in chosen:
        out["step"] = run_load_transfer(scenario)
    print(json.dumps(out, indent=None if args.json else 2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

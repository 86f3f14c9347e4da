"""The controller's exams: stand still, track a scripted move, take one scripted step,
survive pushes.

Each ``run_*`` builds the station with ``sim.station.build_station``, simulates, and
returns a dict of measured figures (JSON-ready); ``run_exams`` runs several by name. The
tests assert on them; ``atlas-drake exams`` prints them.

``push_survival`` bisects, for 8 horizontal directions, the largest 0.1 s push on the
utorso origin the robot survives at one of three moments (``PUSH_MOMENTS``): standing,
mid double-support shift and mid single support of a walk; ``push_check`` instead
pushes once per direction with one impulse and reports which were survived.
"""

import copy
import time
from functools import lru_cache

import numpy as np
from pydrake.systems.analysis import SimulatorStatus
from pydrake.systems.framework import EventStatus

from atlas_drake.analysis.gait_timing import first_phase_middle
from atlas_drake.control.wrench import DIAGNOSTIC_NAMES
from atlas_drake.kinematics.motion import Sinusoid
from atlas_drake.planning.agents import make_agents
from atlas_drake.planning.motion_targets import MotionTargets
from atlas_drake.planning.plan import GaitPhase
from atlas_drake.planning.scripted_step import ScriptedStep, StepPhase
from atlas_drake.robot.contact import SIDES, SupportMode, other_side
from atlas_drake.robot.joints import gain_group_indices
from atlas_drake.safety.polygon import signed_distance
from atlas_drake.safety.system import fall_monitor, support_polygon_of
from atlas_drake.sim.campaign import PUSH_PHASES
from atlas_drake.sim.disturbances import Disturbance
from atlas_drake.sim.scenario import Scenario, dump_scenario, load_scenario
from atlas_drake.sim.station import Station, build_station, make_simulator
from atlas_drake.sim.walk_diagram import walk_targets

#: The load-transfer exam judges a stance sole's CoP and friction ratio where it presses
#: at least this hard [N].
LOADED_SOLE_FORCE = 1.0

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
    names = station.model.joint_names
    by_group = {g: float(errors[:, idx].max()) for g, idx in gain_group_indices(names).items()}
    pelvis_z = x[:, 6]
    return {
        "sim_time_s": float(context.get_time()),
        "wall_time_s": wall,
        "realtime_factor": float(context.get_time() / wall) if wall > 0 else None,
        "fell": bool(pelvis_z.min() < station.scenario.safety.fall_pelvis_height),
        "max_joint_error_deg": float(errors.max()),
        "worst_joint": names[int(np.argmax(errors.max(axis=0)))],
        "max_joint_error_deg_by_group": by_group,  # legs, back, arms, neck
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
    """One scripted step (``stepping.ScriptedStep``); figures per foot, every plant step
    logged."""
    scenario = _copy(scenario)
    scenario.publish_period = scenario.plant_config.time_step  # log every plant step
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
    names = list(getattr(station.controller, "diagnostic_names", DIAGNOSTIC_NAMES))
    col = {n: i for i, n in enumerate(names)}
    infeasible = diag[:, col["feasible"]] < 0.5
    held = diag[:, col["qp_held"]] > 0.5 if "qp_held" in col else np.zeros(len(t), bool)
    per_foot = {}
    for side in SIDES:
        stance = diag[:, col[f"{side}_in_stance"]] > 0.5
        # A CoP and a friction ratio mean something where the sole presses: an unloading
        # sole's (f_z -> 0) are ratios of vanishing numbers.
        loaded = stance & (diag[:, col[f"{side}_f_z"]] >= LOADED_SOLE_FORCE)
        per_foot[side] = {
            "min_normal_force_n": float(diag[stance, col[f"{side}_f_z"]].min()),
            # At the solves' own estimates (qp_held: the torques judged at a later one).
            "min_normal_force_solved_n": float(diag[stance & ~held, col[f"{side}_f_z"]].min()),
            "min_cop_margin_m": float(diag[loaded, col[f"{side}_cop_margin"]].min()),
            "max_friction_ratio": float(diag[loaded, col[f"{side}_friction_ratio"]].max()),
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
        infeasible_ticks=int(np.sum(infeasible)),
        # ... of them, those logged at the estimate the torques were solved from
        infeasible_solved_ticks=int(np.sum(infeasible & ~held)),
        reprojected_ticks=int(np.sum(diag[:, col["solver"]] == 2)),
        max_residual=float(diag[:, col["residual"]].max()),
        feet=per_foot,
        step_length_m=float(soles[swing][-1, 0] - soles[swing][0, 0]),
        pelvis_forward_m=float(x[-1, 4] - x[0, 4]),
        ticks=len(t),
    )
    return result


#: The moments of ``run_push``: standing still, the middle of the walk's first
#: double-support shift, the middle of its first swing (single support).
PUSH_MOMENTS = ("standing", "shift", "single")
#: When the standing push starts [s], how long it lasts [s], how long after its start
#: the robot must still stand [s], and the body pushed (at its origin).
PUSH_STANDING_TIME = 0.5
PUSH_DURATION = 0.1
PUSH_OBSERVE = 3.0
PUSH_BODY = "utorso"


@lru_cache(maxsize=4)
def _pretrained_agents(seed: int, pretrain: bool):
    """The walk's agents for a seed (as ``walk.walk`` makes them), and the planner's seed."""
    agent_seeds, planner_seed = np.random.SeedSequence(seed).spawn(2)
    agents, _ = make_agents(agent_seeds, pretrain=pretrain)
    return agents, planner_seed


def walk_station(scenario: Scenario) -> Station:
    """The walk's station with fresh copies of the seed's pre-trained agents."""
    agents, planner_seed = _pretrained_agents(scenario.random_seed, scenario.gait.pretrain)
    return build_station(
        scenario, walk_targets(copy.deepcopy(agents), np.random.default_rng(planner_seed))
    )


class MomentNotReached(RuntimeError):
    """The undisturbed walk never reaches a push moment (a controller that cannot walk)."""


@lru_cache(maxsize=8)
def _walk_moments(yaml_text: str) -> dict:
    """moment -> push start time [s] in an undisturbed walk of this scenario (YAML), or,
    for a moment the walk never reaches, the reason (a str: ``run_push`` raises it as
    ``MomentNotReached``; kept as a value so the walk is simulated once either way)."""
    scenario = load_scenario(data=yaml_text)
    scenario.disturbances = []
    station = walk_station(scenario)
    planner = station.targets.GetSubsystemByName("planner")
    simulator = make_simulator(station)
    simulator.set_monitor(
        fall_monitor(station.diagram, station.targets.GetSubsystemByName("safety"))
    )
    t, log = 0.0, ()
    while t < 40.0 and not any(e["phase"] == GaitPhase.REANCHOR.name for e in log):
        t += 0.5
        status = simulator.AdvanceTo(t)
        log = planner.plan(planner.GetMyContextFromRoot(simulator.get_context())).phase_log
        if status.reason() != SimulatorStatus.ReturnReason.kReachedBoundaryTime:
            break

    end = simulator.get_context().get_time()
    out = {}
    for moment in ("shift", "single"):  # the middle of the first SHIFT, SWING
        phase = PUSH_PHASES[moment]
        t = first_phase_middle(log, phase)
        out[moment] = t if t is not None else (
            f"the undisturbed walk has no complete {phase} phase (it ended at {end:.2f} s: "
            f"{status.message() or 'no stop, none by then'})"
        )  # fmt: skip
    return out


def run_push(scenario: Scenario, direction_deg: float, impulse: float, moment: str) -> dict:
    """One push of ``impulse`` [N s] over ``PUSH_DURATION`` on the utorso origin, horizontal,
    ``direction_deg`` from +x (forward) toward +y (left), at ``moment`` (``PUSH_MOMENTS``).

    Standing: the nominal posture held in double support, pushed at
    ``PUSH_STANDING_TIME``. Walking moments: the walk of ``walk.walk`` (same seed and
    agents), pushed at the middle of its first shift or swing. Fallen: the pelvis
    below ``safety.fall_pelvis_height`` or (walks) the safety system's fall detection within
    ``PUSH_OBSERVE`` after the push, or (standing) the CoM outside the support polygon
    at the end. Returns figures of the run: survived, push time, the peak CoM error and
    the QP's failures (when the controller reports them).
    """
    if moment not in PUSH_MOMENTS:
        raise ValueError(f"moment must be one of {PUSH_MOMENTS}")
    scenario = _copy(scenario)
    t_push = PUSH_STANDING_TIME
    if moment != "standing":
        t_push = _walk_moments(dump_scenario(scenario))[moment]
        if isinstance(t_push, str):
            raise MomentNotReached(t_push)
    a = np.radians(direction_deg)
    force = (impulse / PUSH_DURATION) * np.array([np.cos(a), np.sin(a), 0.0])
    scenario.disturbances = [
        Disturbance(time=t_push, duration=PUSH_DURATION, body=PUSH_BODY, force=force.tolist())
    ]
    scenario.publish_period = 0.01
    end = t_push + PUSH_OBSERVE
    if moment == "standing":
        station = build_station(scenario)
        simulator, wall = _simulate(station, end)
        context = simulator.get_context()
        plant_ctx = station.plant.GetMyContextFromRoot(context)
        polygon = support_polygon_of(station.plant, plant_ctx, station.model, SupportMode.DOUBLE)
        com = station.plant.CalcCenterOfMassPositionInWorld(plant_ctx, [station.model.instance])
        _, x = station.log("state", context)
        pelvis_z = station.plant.GetPositions(plant_ctx)[6]  # the last instant (a fall's)
        fell = bool(min(x[:, 6].min(), pelvis_z) < scenario.safety.fall_pelvis_height)
        fell = fell or signed_distance(polygon, com) < 0
    else:
        station = walk_station(scenario)
        simulator = make_simulator(station)
        safety = station.targets.GetSubsystemByName("safety")
        simulator.set_monitor(fall_monitor(station.diagram, safety))
        start = time.perf_counter()
        status = simulator.AdvanceTo(end)
        wall = time.perf_counter() - start
        context = simulator.get_context()
        # The monitor ends the run at the fall, before a logger sees the fallen status:
        # ask the safety system's state (and the simulator) rather than the logs.
        terminated = status.reason() == SimulatorStatus.ReturnReason.kReachedTerminationCondition
        fallen = safety.status(safety.GetMyContextFromRoot(context))["fallen"] > 0.5
        _, x = station.log("state", context)
        fell = bool(terminated or fallen or x[:, 6].min() < scenario.safety.fall_pelvis_height)
    result = {
        "moment": moment,
        "direction_deg": float(direction_deg),
        "impulse_n_s": float(impulse),
        "push_time_s": float(t_push),
        "survived": not fell,
        "sim_time_s": float(context.get_time()),
        "wall_time_s": wall,
    }
    names = list(getattr(station.controller, "diagnostic_names", DIAGNOSTIC_NAMES))
    t, diag = station.log("diagnostics", context)
    after = t >= t_push
    for name in ("com_error", "qp_solve_failures"):
        if name in names and after.any():
            result[f"max_{name}"] = float(np.nanmax(diag[after, names.index(name)]))
    return result


def push_directions(directions) -> list[float]:
    """The push directions of the exam [deg]: ``directions`` evenly spaced from 0
    (forward) toward +y (left), or, given a sequence of angles [deg], those."""
    if isinstance(directions, int):
        return [360.0 * i / directions for i in range(directions)]
    return [float(d) for d in directions]


def push_survival(
    scenario: Scenario,
    moment: str,
    directions: int | list = 8,
    start: float = 25.0,
    ceiling: float = 120.0,
    resolution: float = 2.5,
) -> dict:
    """The largest impulse [N s] survived per direction (``run_push``), by bisection;
    ``directions``: a number evenly spaced, or the angles [deg] (``push_directions``).

    From ``start``: doubled while survived (up to ``ceiling``), halved while not (down
    to ``resolution``), then bisected to ``resolution``. Returns per direction the largest
    survived impulse (0.0 if even ``resolution`` fells it) and the smallest that fell
    (None if ``ceiling`` was survived).
    """
    out = {}
    for deg in push_directions(directions):
        lo, hi, j = 0.0, None, start
        while True:
            if run_push(scenario, deg, j, moment)["survived"]:
                lo = j
                if j >= ceiling:
                    break
                j = min(2 * j, ceiling) if hi is None else 0.5 * (lo + hi)
            else:
                hi = j
                if j <= resolution:
                    break
                j = 0.5 * j if lo == 0.0 else 0.5 * (lo + hi)
            if hi is not None and hi - lo <= resolution:
                break
        out[f"{deg:g}"] = {"survived_n_s": lo, "fell_n_s": hi}
    survived = [v["survived_n_s"] for v in out.values()]
    return {"moment": moment, "reached": True, "directions": out, "min_survived_n_s": min(survived)}


def push_check(scenario: Scenario, moment: str, impulse: float, directions: int | list = 8) -> dict:
    """One push of ``impulse`` [N s] in each of ``directions`` horizontal directions
    (``push_directions``) at ``moment`` (``run_push``): whether each was survived, and
    whether all were."""
    out = {f"{deg:g}": run_push(scenario, deg, impulse, moment)["survived"]
           for deg in push_directions(directions)}  # fmt: skip
    return {"moment": moment, "reached": True, "impulse_n_s": impulse, "survived": out,
            "all_survived": all(out.values())}  # fmt: skip


def _copy(scenario: Scenario) -> Scenario:
    return load_scenario(defaults=scenario)


def _with_mode(scenario: Scenario, mode: str) -> Scenario:
    scenario = _copy(scenario)
    scenario.controller.mode = mode
    return scenario.validate()


EXAMS = ("stand", "tracking", "step", "push")
"""The exams' names; the default set is all but ``push`` (a hundred simulations)."""


def run_exams(
    scenario: Scenario,
    exams=("stand", "tracking", "step"),
    *,
    moments=PUSH_MOMENTS,
    check=None,
    directions=8,
) -> dict:
    """The named exams' figures, JSON-ready: ``{"stand": ..., "tracking": {mode: ...},
    "step": ..., "push" or "push_check": {moment: ...}}``.

    ``push`` bisects the largest survived push for each direction at each of ``moments``
    or, given ``check`` (one impulse [N s] per moment), pushes once per direction with
    it. ``directions``: a count of evenly spaced directions or a list of angles [deg]."""
    unknown = set(exams) - set(EXAMS)
    if unknown:
        raise ValueError(f"unknown exam(s): {', '.join(sorted(unknown))}")
    out = {}
    if "stand" in exams:
        out["stand"] = run_stand(scenario)
    if "tracking" in exams:
        out["tracking"] = {m: run_tracking(scenario, m) for m in ("computed_torque", "pd_gravity")}
    if "step" in exams:
        out["step"] = run_load_transfer(scenario)
    if "push" in exams and check is not None:
        out["push_check"] = {
            m: _unless_not_reached(m, push_check, scenario, m, j, directions)
            for m, j in zip(moments, check, strict=True)
        }
    elif "push" in exams:
        out["push"] = {
            m: _unless_not_reached(m, push_survival, scenario, m, directions) for m in moments
        }
    return out


def _unless_not_reached(moment: str, exam, *args) -> dict:
    """``exam(*args)``, or for a moment the undisturbed walk never reaches (a controller
    that cannot walk: pd_gravity falls in its first shift) ``reached: false`` and why."""
    try:
        return exam(*args)
    except MomentNotReached as e:
        return {"moment": moment, "reached": False, "reason": str(e)}

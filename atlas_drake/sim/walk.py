"""The walk as a library call: ``walk(scenario, folder)`` runs it and writes the run folder.

Used by ``python -m atlas_drake.run`` and the notebooks. The run folder holds:
- ``summary.json``: the figures of the run (see ``summarize``);
- ``traces.npz``: every logged signal (``atlas_drake.analysis.traces.Trace``);
- ``plots/``: the figures of ``atlas_drake.analysis.plots.save_all``;
- ``replay.html``: a self-contained Meshcat recording (unless ``replay=False``);
- ``weights.json``: the three agents after the walk (load them with ``--weights``).
A fall, a stop of the planner or Ctrl-C end the simulation early; everything logged
up to then is still written.
"""

import dataclasses
import json
import logging
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Cylinder, Meshcat, MeshcatCone, Rgba
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import EventStatus

from atlas_drake.analysis.plots import estimate_errors, save_all
from atlas_drake.analysis.traces import Signal, Trace, feet_midpoint_distance, state_names
from atlas_drake.planning.agents import WeightsFileError, load_agents, make_agents, save_agents
from atlas_drake.planning.footsteps import midpoint, wrap
from atlas_drake.planning.plan import AGENT_NAMES, PLANNER_STATUS_NAMES, GaitPhase
from atlas_drake.robot.contact import SOLE
from atlas_drake.safety.status import SAFETY_STATUS_NAMES
from atlas_drake.safety.system import fall_monitor
from atlas_drake.sim.scenario import Scenario, ScenarioError, dump_scenario
from atlas_drake.sim.station import (
    Station,
    build_station,
    check_disturbance_bodies,
    make_simulator,
)
from atlas_drake.sim.walk_diagram import walk_targets

#: After the planner reaches STAND the simulation goes on this long [s].
STAND_HOLD = 1.0
#: Simulated-time budget per requested step before the run is cut off [s].
TIME_PER_STEP_BUDGET = 15.0


class WalkError(Exception):
    """Bad input to a walk (e.g. an unreadable weights file): one line."""


@dataclass
class WalkResult:
    summary: dict
    trace: Trace
    exit_status: int  # 0 all steps, 1 stopped, 3 fell, 130 interrupted
    station: Station
    files: dict = field(default_factory=dict)  # name -> Path of what was written


def walk(
    scenario: Scenario,
    folder: Path,
    weights: str | None = None,
    meshcat=False,
    replay: bool = True,
    plots: bool = True,
    progress: bool = True,
    figure_format: str = "png",
    dpi: int = 110,
) -> WalkResult:
    """Runs the walk and writes the run folder (module docstring). Raises WalkError
    (one line) for bad input found before the simulation: a push on a body the plant
    lacks, an unreadable weights file, a goal no footstep plan reaches."""
    try:
        check_disturbance_bodies(scenario)  # before the pre-training's seconds
    except ScenarioError as e:
        raise WalkError(str(e)) from None
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    seeds = np.random.SeedSequence(scenario.random_seed)
    agent_seeds, planner_seed = seeds.spawn(2)
    pretrain = {}
    start = time.perf_counter()
    if weights is not None:
        try:
            agents = load_agents(weights, agent_seeds)
        except WeightsFileError as e:
            raise WalkError(str(e)) from None
    else:
        agents, results = make_agents(agent_seeds, pretrain=scenario.gait.pretrain)
        pretrain = {
            name: {
                "sweeps": r.sweeps,
                "episodes": r.episodes,
                "converged": r.converged,
                "final_side": r.final_side,
            }
            for name, r in results.items()
        }
    pretrain_wall = time.perf_counter() - start

    viz = _make_meshcat(meshcat or replay, live=bool(meshcat))
    station = build_station(
        scenario, walk_targets(agents, np.random.default_rng(planner_seed)), meshcat=viz
    )
    planner = station.targets.GetSubsystemByName("planner")
    safety = station.targets.GetSubsystemByName("safety")
    simulator = make_simulator(station)
    start_plan = planner.plan(planner.GetMyContextFromRoot(simulator.get_context()))
    footsteps = start_plan.footsteps
    if start_plan.phase == GaitPhase.STOPPED:  # no footstep plan to the goal
        raise WalkError(start_plan.message)
    duration = scenario.gait.settle_duration + TIME_PER_STEP_BUDGET * (len(footsteps) + 1)
    monitor = _Monitor(station, planner, safety, duration, progress, len(footsteps))
    simulator.set_monitor(monitor)
    if station.meshcat is not None:
        draw_footsteps(station.meshcat, footsteps)
    if station.visualizer is not None:
        station.visualizer.StartRecording(False)
    interrupted, error = False, ""
    start = time.perf_counter()
    try:
        simulator.AdvanceTo(duration)
    except KeyboardInterrupt:
        interrupted = True
    except Exception as e:  # a failure inside a system: end the run, keep the logs
        error = f"simulation error: {type(e).__name__}: {' '.join(str(e).split())[:300]}"
    wall = time.perf_counter() - start
    monitor.finish()
    context = simulator.get_context()
    station.diagram.ForcedPublish(context)  # log the final instant too (a fall, Ctrl-C)

    plan = planner.plan(planner.GetMyContextFromRoot(context))
    trace = _trace(station, context, plan, scenario, pretrain)
    files = {
        "summary": folder / "summary.json",
        "traces": folder / "traces.npz",
        "weights": folder / "weights.json",
    }
    # What was logged is written first: whatever fails after, the run is not lost.
    trace.save(files["traces"])
    save_agents(planner.agents(planner.GetMyContextFromRoot(context)), files["weights"])
    end_reason = (
        "interrupted" if interrupted else error or monitor.reason or "reached the time budget"
    )
    try:
        summary = summarize(trace, scenario, wall, pretrain_wall, station, plan, context)
    except Exception as e:  # a defect of ours: say so in the summary, keep the files
        summary = _partial_summary(scenario, plan, wall, f"{type(e).__name__}: {e}")
    summary["interrupted"] = interrupted
    summary["fell"] = summary["fell"] or monitor.reason.startswith("fell")
    summary["end_reason"] = end_reason
    if plots:
        files["plots"] = folder / "plots"
        save_all(trace, files["plots"], dpi, figure_format)
    if replay and station.visualizer is not None:
        station.visualizer.StopRecording()
        draw_disturbances(station, context, scenario.disturbances)
        station.visualizer.PublishRecording()
        files["replay"] = folder / "replay.html"
        files["replay"].write_text(station.meshcat.StaticHtml())
    if interrupted:
        status = 130
    elif summary["fell"]:
        status = 3
    elif summary["steps_completed"] >= summary["steps_requested"]:
        status = 0
    else:
        status = 1
    summary["exit_status"] = status
    files["summary"].write_text(json.dumps(summary, indent=2))
    return WalkResult(summary, trace, status, station, files)


def _make_meshcat(wanted: bool, live: bool):
    """A Meshcat for the live view (``live``) or the recording of the replay."""
    if not wanted:
        return None
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    if not live:  # a recording only: its "listening at http://..." line would mislead
        drake_log.setLevel(logging.WARNING)
    try:
        return Meshcat()
    except Exception as e:  # no free port, for instance: the walk goes on without it
        print(f"warning: Meshcat unavailable ({e}); no replay", file=sys.stderr)
        return None
    finally:
        drake_log.setLevel(level)


class _Monitor:
    """Ends the simulation on a fall, a planner stop (a sensor fault's STAND_HOLD after
    it), or STAND_HOLD after STAND;
    draws the progress bar."""

    def __init__(self, station, planner, safety, duration, progress: bool, steps: int):
        self._diagram, self._planner, self._safety = station.diagram, planner, safety
        self._duration, self._progress = duration, progress
        self._steps = steps
        self._fall = fall_monitor(station.diagram, safety)
        self._stand_since = None
        self._last_draw = 0.0
        self._started = None  # wall clock at the first draw
        self._last_line = None
        self.reason = ""

    def __call__(self, root_context):
        t = root_context.get_time()
        plan = self._planner.plan(self._planner.GetMyContextFromRoot(root_context))
        if self._progress and time.perf_counter() - self._last_draw > 0.5:
            self._draw(t, plan)
        fell = self._fall(root_context)
        if fell.severity() == EventStatus.Severity.kReachedTermination:
            self.reason = fell.message()
            return fell
        if plan.phase == GaitPhase.STOPPED:
            self.reason = f"planner stopped: {plan.message}"
            # A sensor fault stops a walk that could go on standing: it stands
            # STAND_HOLD first, to show it does (a fall in that time is the end reason).
            if plan.message.startswith("sensor fault") and t < plan.phase_start + STAND_HOLD:
                return EventStatus.DidNothing()
            if plan.message.startswith("sensor fault"):
                self.reason += f"; stood {STAND_HOLD:g} s"
            return EventStatus.ReachedTermination(self._diagram, self.reason)
        if plan.phase == GaitPhase.STAND:
            self._stand_since = t if self._stand_since is None else self._stand_since
            if t - self._stand_since >= STAND_HOLD:
                self.reason = "walked every step and stood"
                return EventStatus.ReachedTermination(self._diagram, self.reason)
        return EventStatus.DidNothing()

    def _draw(self, t, plan):
        now = time.perf_counter()
        self._last_draw = now
        if self._started is None:
            self._started = now
        elapsed = now - self._started
        rtf = t / elapsed if elapsed > 0 else 0.0
        done = plan.steps_completed
        frac = min(done / max(self._steps, 1), 1.0)
        bar = "#" * int(30 * frac) + "-" * (30 - int(30 * frac))
        if done > 0 and rtf > 0:  # the steps so far set the pace
            eta = f"{max(self._steps - done, 0) * t / done / rtf:4.0f} s"
        else:
            eta = "   ?"
        line = (
            f"[{bar}] steps {done}/{self._steps}  t = {t:6.2f} s  {plan.phase.name:<11} "
            f"wall {elapsed:5.0f} s  x{rtf:4.2f} real time  ETA {eta}"
        )
        if sys.stderr.isatty():
            print("\r" + line, end="", file=sys.stderr, flush=True)
        elif (done, int(t // 5)) != self._last_line:
            # Not a terminal (a log, a notebook): a line per step and per 5 s simulated.
            self._last_line = (done, int(t // 5))
            print(line, file=sys.stderr, flush=True)

    def finish(self):
        if self._progress and sys.stderr.isatty():
            print(file=sys.stderr)


def _trace(station, context, plan, scenario, pretrain) -> Trace:
    model = station.model
    joints = list(model.joint_names)
    names = {
        "state": state_names(station.plant),
        "actuation": joints,
        "targets": [f"{j}_q_d" for j in joints] + [f"{j}_v_d" for j in joints],
        "diagnostics": list(station.controller.diagnostic_names),
        "disturbance_wrench": ["tau_x", "tau_y", "tau_z", "f_x", "f_y", "f_z"],
        "support_mode": ["support_mode"],
        "planner_status": list(PLANNER_STATUS_NAMES),
        "safety_status": list(SAFETY_STATUS_NAMES),
        "proposed_joint_targets": [f"{j}_q_d" for j in joints] + [f"{j}_v_d" for j in joints],
        "approved_joint_targets": [f"{j}_q_d" for j in joints] + [f"{j}_v_d" for j in joints],
    }
    meta = {
        "joint_names": joints,
        "effort_limits": model.effort_limits.tolist(),
        "sole": {
            "x_min": SOLE.x_min,
            "x_max": SOLE.x_max,
            "y_outer": SOLE.y_outer,
            "y_inner": SOLE.y_inner,
            "z_sole": SOLE.z_sole,
        },
        "penalty_band_width": scenario.safety.penalty_band_width,
        "goal_tolerance": scenario.safety.goal_tolerance,
        "phases": list(plan.phase_log),
        "sole_poses": [
            {"t": p["t"], "left": p["left"], "right": p["right"]} for p in plan.phase_log
        ],
        "steps": list(plan.steps_log),
        "recoveries": list(plan.recoveries),
        "disturbances": [dataclasses.asdict(d) for d in scenario.disturbances],
        "footsteps": footsteps_dict(plan.footsteps),
        "episodes": [vars(e) for e in plan.episodes],
        "scenario_yaml": dump_scenario(scenario),
        "seed": scenario.random_seed,
        "pretraining": pretrain,
    }
    return trace_from_station(station, context, names, meta)


def summarize(trace, scenario, wall, pretrain_wall, station, plan, context) -> dict:
    """The figures of summary.json (all measured from the trace and the systems)."""
    _, pelvis_z = trace.column("state", "pelvis_z")
    t_margin, margin = trace.column("safety_status", "margin")
    _, vetoes = trace.column("planner_status", "vetoes")
    _, fallen = trace.column("safety_status", "fallen")
    qi = station.model.q_index
    _, (x, targets) = trace.aligned("state", "targets")
    errors = np.degrees(np.abs(targets[:, : len(qi)] - x[:, qi]))
    steps = plan.steps_log
    lengths = [s["step_length_m"] for s in steps]
    durations = np.diff([scenario.gait.settle_duration] + [s["touchdown_time"] for s in steps])
    sim_time = float(context.get_time())
    ticks = station.controller.tick_times_us
    episodes = {
        name: {
            "episodes": sum(e.agent == name for e in plan.episodes),
            "reached_goal": sum(e.agent == name and e.reached_goal for e in plan.episodes),
            "mean_return": _mean([e.episode_return for e in plan.episodes if e.agent == name]),
            "mean_actions": _mean([e.steps for e in plan.episodes if e.agent == name]),
        }
        for name in AGENT_NAMES
    }
    footsteps = plan.footsteps
    return {
        "steps_requested": len(footsteps),
        "steps_completed": len(steps),
        "fell": bool(fallen.max() > 0.5 or pelvis_z.min() < scenario.safety.fall_pelvis_height),
        "distance_m": feet_midpoint_distance(plan.phase_log),
        **pose_errors(plan.phase_log, footsteps),
        "recoveries": len(plan.recoveries),  # swings given up, the foot put down
        "step_lengths_m": lengths,
        "min_step_length_m": min(lengths) if lengths else None,
        "time_per_step_s": durations.tolist(),
        "sim_time_s": sim_time,
        "wall_time_s": wall,
        "realtime_factor": sim_time / wall if wall > 0 else None,
        "pretrain_wall_s": pretrain_wall,
        "min_support_margin_m": float(margin[t_margin <= sim_time].min()),
        "vetoed_actions": int(vetoes[-1]),
        "penalized_actions": int(trace.column("planner_status", "penalties")[1][-1]),
        "max_joint_tracking_error_deg": float(errors.max()),
        "max_com_error_m": max_com_error(trace),
        "rms_joint_tracking_error_deg": float(math.sqrt(np.mean(errors**2))),
        "controller_tick_us_median": float(np.median(ticks)) if ticks else None,
        "controller_feasible_fraction": float(trace.column("diagnostics", "feasible")[1].mean()),
        **estimate_figures(trace),
        "phases": [{"t": e["t"], "phase": e["phase"]} for e in plan.phase_log],
        "agents": episodes,
        "action_map": scenario.gait.action_map,
        "controller": scenario.controller.mode,
        "seed": scenario.random_seed,
        "scenario": scenario_dict(scenario),
    }


def max_com_error(trace) -> float | None:
    """The largest |p_WCm_d - p_WCm| [m] the whole-body QP reported over the walk (its
    ``com_error`` diagnostic: the CoM task's reference against the estimated CoM; the
    push exam's peak CoM error); None for a controller that does not report it."""
    if "com_error" not in trace.signals["diagnostics"].names:
        return None
    _, error = trace.column("diagnostics", "com_error")
    return float(np.nanmax(error)) if len(error) else None


def estimate_figures(trace) -> dict:
    """The state estimator's pelvis errors against the truth over the walk (noisy
    sensors; none with ``sensors: {mode: perfect}``): the largest and the final position
    error [m] and the largest orientation error [deg]."""
    if "estimated_state" not in trace.signals:
        return {}
    _, dp, angle = estimate_errors(trace)
    distance = np.linalg.norm(dp, axis=1)
    return {
        "estimate_position_error_max_m": float(distance.max()),
        "estimate_position_error_final_m": float(distance[-1]),
        "estimate_orientation_error_max_deg": float(angle.max()),
    }


def footsteps_dict(footsteps) -> dict:
    """A FootstepPlan as plain data (trace meta): start, steps, goal, strategy."""
    if footsteps is None:
        return {}
    return {
        "start": [[h.side, h.x, h.y, h.yaw] for h in footsteps.start],
        "steps": [[h.side, h.x, h.y, h.yaw] for h in footsteps.steps],
        "goal": list(footsteps.goal) if footsteps.goal is not None else None,
        "follow": footsteps.follow,
        "strategy": footsteps.strategy,
    }


def pose_errors(phase_log, footsteps) -> dict:
    """The feet midpoint's final pose (the last phase change) against the planned one
    (the goal; the straight walk's planned footholds)."""
    if not phase_log or footsteps is None or not footsteps.start:
        return {}
    last = phase_log[-1]
    x, y, yaw = midpoint(last["left"], last["right"])
    gx, gy, gyaw = footsteps.goal if footsteps.goal is not None else footsteps.final_midpoint()
    return {
        "goal": [gx, gy, math.degrees(gyaw)] if footsteps.goal is not None else None,
        "footstep_strategy": footsteps.strategy,
        "final_pose": [x, y, math.degrees(yaw)],
        "final_position_error_m": math.hypot(x - gx, y - gy),
        "final_yaw_error_deg": abs(math.degrees(wrap(yaw - gyaw))),
    }


#: How long a push's arrow stays in the replay at least (a 0.1 s push would show in
#: three frames of the 32 fps recording) [s].
ARROW_MIN_SHOWN = 0.5


def draw_disturbances(station, context, disturbances) -> None:
    """Each push as a red arrow in the recorded replay (``disturbances/<i>``): its tip on
    the pushed point, along the force, 0.2 m per 100 N (0.15 to 0.6 m), shown from the
    push's start for its duration or ``ARROW_MIN_SHOWN``, whichever is longer, following
    the body (its pose from the logged state at each frame)."""
    meshcat, recording = station.meshcat, station.visualizer.get_mutable_recording()
    plant = station.plant
    times, states = station.log("state", context)
    if not len(times):
        return
    plant_context = plant.CreateDefaultContext()
    red = Rgba(0.85, 0.1, 0.1, 0.9)
    for i, d in enumerate(disturbances):
        force = np.asarray(d.force, dtype=float)
        magnitude = float(np.linalg.norm(force))
        if magnitude == 0.0:
            continue
        length = float(np.clip(0.2 * magnitude / 100.0, 0.15, 0.6))
        path = f"disturbances/{i}"
        # Arrow frame A: tip at Ao, the arrow along -z_A (the cone opens along +z_A).
        meshcat.SetObject(f"{path}/head", MeshcatCone(0.25 * length, 0.035, 0.035), red)
        meshcat.SetObject(f"{path}/shaft", Cylinder(0.012, 0.75 * length), red)
        meshcat.SetTransform(f"{path}/shaft", RigidTransform([0.0, 0.0, 0.625 * length]))
        R_WA = RotationMatrix.MakeFromOneVector(-force / magnitude, 2)
        body = plant.GetBodyByName(d.body)
        recording.SetProperty(0, path, "visible", False)
        end = d.time + max(d.duration, ARROW_MIN_SHOWN)
        shown = np.flatnonzero((times >= d.time) & (times <= end))
        for k in shown:
            plant.SetPositionsAndVelocities(plant_context, states[k])
            p_WBq = body.EvalPoseInWorld(plant_context) @ np.asarray(d.point, dtype=float)
            frame = recording.frame(float(times[k]))
            recording.SetTransform(frame, path, RigidTransform(R_WA, p_WBq))
            recording.SetProperty(frame, path, "visible", True)
        if len(shown):
            recording.SetProperty(
                recording.frame(float(times[shown[-1]]) + 0.05), path, "visible", False
            )


def draw_footsteps(meshcat, footsteps, z: float = 0.001) -> None:
    """The planned footholds as thin outlines on the floor (Meshcat, in the replay)."""
    if footsteps is None:
        return
    for i, h in enumerate(footsteps.steps):
        path = f"footsteps/{i:03d}_{h.side}"
        colour = Rgba(0.1, 0.4, 0.9, 0.5) if h.side == "left" else Rgba(0.9, 0.3, 0.1, 0.5)
        meshcat.SetObject(path, Box(SOLE.length, SOLE.width, 0.002), colour)
        # The box is centred on So, the contact rectangle's centre.
        X = RigidTransform(RotationMatrix.MakeZRotation(h.yaw), [h.x, h.y, z])
        meshcat.SetTransform(path, X)


def _partial_summary(scenario, plan, wall, problem: str) -> dict:
    """The summary's essentials when the full one could not be computed."""
    return {
        "steps_requested": (
            len(plan.footsteps) if plan.footsteps is not None else scenario.gait.steps
        ),
        "steps_completed": len(plan.steps_log),
        "fell": False,
        "wall_time_s": wall,
        "summary_error": problem,
        "seed": scenario.random_seed,
        "scenario": scenario_dict(scenario),
    }


def scenario_dict(scenario: Scenario) -> dict:
    """The scenario as plain data (via its YAML)."""
    import yaml

    return yaml.safe_load(dump_scenario(scenario))


def _mean(values) -> float | None:
    return float(np.mean(values)) if values else None


def trace_from_station(station, context, column_names: dict, meta: dict) -> Trace:
    """A Trace of every logger of a ``sim.station.Station`` in a simulated ``context``.

    ``column_names`` maps a logger name to its column names (missing ones get
    ``c0, c1, ...``).
    """
    signals = {}
    for name in station.loggers:
        times, data = station.log(name, context)
        names = tuple(column_names.get(name, [f"c{i}" for i in range(data.shape[1])]))
        signals[name] = Signal(times, data, names)
    return Trace(signals, meta)

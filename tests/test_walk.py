"""One short walk end to end: two steps, the whole diagram, the run folder."""

import json

import numpy as np
import pytest

from atlas_drake.analysis.traces import Trace
from atlas_drake.planning.agents import load_agents
from atlas_drake.sim.disturbances import Disturbance
from atlas_drake.sim.scenario import Scenario
from atlas_drake.sim.walk import walk

#: Every test walks (the two-step walk about 20 s, each interrupted one 3-20 s).
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def two_steps(tmp_path_factory):
    scenario = Scenario()
    scenario.gait.steps = 2
    # A light tap (1 N s, sideways) in the first shift: drawn in the replay and plots.
    scenario.disturbances = [Disturbance(time=1.0, duration=0.1, body="utorso", force=[0, 10, 0])]
    folder = tmp_path_factory.mktemp("walk")
    return walk(scenario, folder, replay=True, plots=True, progress=False), folder


def test_two_steps_walked_safely(two_steps):
    result, _ = two_steps
    s = result.summary
    print("two-step walk:", {k: v for k, v in s.items() if k != "scenario"})
    assert result.exit_status == 0
    assert s["steps_completed"] == 2 and not s["fell"]
    assert s["min_step_length_m"] >= 0.10
    assert s["min_support_margin_m"] > 0.0  # the CoM never left the support polygon
    assert s["distance_m"] > 0.15
    # One distance: the feet midpoint's travel, as the footprints figure says.
    from atlas_drake.analysis.traces import feet_midpoint_distance

    assert s["distance_m"] == feet_midpoint_distance(result.trace.meta["sole_poses"])
    # Measured: 2.03 deg (the 10 ms cycle's held torques let the light arm links wander
    # further on the weak posture task: tests/test_exams.py, the stand); the legs'
    # largest is the swing knee's near touch-down, 1.65 deg (0.85 with a 5 ms cycle).
    assert s["max_joint_tracking_error_deg"] < 2.5
    from atlas_drake.analysis.plots import tracking_errors
    from atlas_drake.robot.joints import gain_group_indices

    _, names, errors = tracking_errors(result.trace)
    legs = gain_group_indices(names)["legs"]
    assert len(legs) == 12
    legs_error = np.degrees(np.abs(errors[:, legs]).max())
    assert legs_error < 2.0, legs_error
    # The diagnostics judge the applied torques at each logged instant's estimate (with
    # the defaults the one they were solved from); a just-landed sole may take a CoP a
    # fraction of a mm outside (exams.run_load_transfer counts such ticks).
    assert s["controller_feasible_fraction"] >= 0.99
    # The estimator (noisy sensors, the default) against the truth, from the trace.
    from atlas_drake.analysis.plots import estimate_errors

    _, dp, angle = estimate_errors(result.trace)
    assert s["estimate_position_error_final_m"] == pytest.approx(np.linalg.norm(dp[-1]))
    assert s["estimate_position_error_max_m"] == pytest.approx(np.linalg.norm(dp, axis=1).max())
    assert 0.0 < s["estimate_position_error_max_m"] < 0.02
    assert s["estimate_orientation_error_max_deg"] == pytest.approx(angle.max())
    assert 0.0 < s["estimate_orientation_error_max_deg"] < 0.5


def test_the_torques_are_always_solved_for_the_current_support_mode(two_steps):
    """At every logged instant of the walk the controller's torques come from a solve for
    the support mode the planner commands then: the stance feet the controller reports
    are the mode's, through every change (double, single, double, ...): each decision
    reaches the solve of its own cycle (robot.cycle; Scenario.validate keeps the planner's
    period a whole multiple of the solve period)."""
    from atlas_drake.robot.contact import STANCE_SIDES, SupportMode

    result, _ = two_steps
    t_mode, mode = result.trace.column("support_mode", "support_mode")
    t, left = result.trace.column("diagnostics", "left_in_stance")
    _, right = result.trace.column("diagnostics", "right_in_stance")
    np.testing.assert_array_equal(t, t_mode)
    stance = [STANCE_SIDES[SupportMode(int(m))] for m in mode]
    np.testing.assert_array_equal(left > 0.5, ["left" in s for s in stance])
    np.testing.assert_array_equal(right > 0.5, ["right" in s for s in stance])
    assert np.count_nonzero(np.diff(mode)) >= 4  # two swings: 4 changes at least


def test_run_folder_contents(two_steps):
    result, folder = two_steps
    summary = json.loads((folder / "summary.json").read_text())
    for key in (
        "steps_completed",
        "fell",
        "distance_m",
        "sim_time_s",
        "wall_time_s",
        "realtime_factor",
        "min_support_margin_m",
        "vetoed_actions",
        "max_joint_tracking_error_deg",
        "controller_tick_us_median",
        "scenario",
        "seed",
    ):
        assert key in summary, key
    trace = Trace.load(folder / "traces.npz")
    for signal in ("state", "actuation", "targets", "safety_status", "planner_status"):
        assert signal in trace.signals and len(trace.signals[signal].times) > 100
    t, margin = trace.column("safety_status", "margin")
    assert np.all(np.diff(t) > 0) and margin.min() == pytest.approx(summary["min_support_margin_m"])
    assert len(trace.meta["steps"]) == 2
    pngs = sorted(p.name for p in (folder / "plots").glob("*.png"))
    assert len(pngs) >= 6, pngs
    html = (folder / "replay.html").read_text()
    assert "<html" in html.lower() and len(html) > 100_000
    # The push: an arrow in the replay, in the trace's meta for the plots' markers.
    meshcat = result.station.meshcat
    assert meshcat.HasPath("disturbances/0/head") and meshcat.HasPath("disturbances/0/shaft")
    assert trace.meta["disturbances"][0]["force"] == [0, 10, 0]
    assert summary["recoveries"] == 0 and trace.meta["recoveries"] == []
    # The agents after the walk load back.
    agents = load_agents(folder / "weights.json", np.random.SeedSequence(0))
    assert set(agents) == {"double", "single_left", "single_right"}


def _interrupted_walk(tmp_path, monkeypatch, target, attribute, calls: int):
    """A walk whose ``target.attribute`` raises KeyboardInterrupt at its ``calls``-th call."""
    original = getattr(target, attribute)
    count = {"n": 0}

    def interrupting(self, *args):
        count["n"] += 1
        if count["n"] == calls:
            raise KeyboardInterrupt
        return original(self, *args)

    monkeypatch.setattr(target, attribute, interrupting)
    scenario = Scenario()
    scenario.gait.steps = 1
    scenario.gait.pretrain = False
    folder = tmp_path / f"{attribute}_{calls}"
    result = walk(scenario, folder, replay=False, plots=True, progress=False)
    monkeypatch.setattr(target, attribute, original)
    return result, folder


@pytest.mark.parametrize(
    "attribute, calls",
    # An output the loggers read while they publish (an interrupt then lands between two
    # loggers' samples), the QP solve (a discrete update) and the smoother's output it
    # reads, and the Simulator's monitor, at instants drawn once with seed 0.
    [("_calc_status", int(c)) for c in np.random.default_rng(0).integers(2, 400, 2)]
    # (a QP solve each 10 ms cycle, each reading the smoother's targets once: about 800
    # of each in the 1-step walk)
    + [("_solve", int(c)) for c in np.random.default_rng(1).integers(2, 700, 4)]
    + [("_calc_now", int(c)) for c in np.random.default_rng(2).integers(2, 700, 2)]
    + [("monitor", 233)],
)
def test_an_interrupt_at_any_instant_still_writes_the_run_folder(
    tmp_path, monkeypatch, attribute, calls
):
    from atlas_drake.control.smoother import TargetSmoother
    from atlas_drake.control.whole_body_qp import WholeBodyQpController
    from atlas_drake.planning.planner import GaitPlanner
    from atlas_drake.sim import walk as walk_module

    if attribute == "monitor":
        target, attribute = walk_module._Monitor, "__call__"
    else:
        target = {"_solve": WholeBodyQpController, "_calc_now": TargetSmoother}.get(
            attribute, GaitPlanner
        )
    result, folder = _interrupted_walk(tmp_path, monkeypatch, target, attribute, calls)
    assert result.exit_status == 130
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["interrupted"] and summary["end_reason"] == "interrupted"
    trace = Trace.load(folder / "traces.npz")
    assert len(trace.signals["state"].times) >= 1
    assert (folder / "weights.json").is_file() and (folder / "plots").is_dir()

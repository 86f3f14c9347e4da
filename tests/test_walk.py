"""One short walk end to end: two steps, the whole diagram, the run folder."""

import json

import numpy as np
import pytest

from atlas_drake.analysis.traces import Trace
from atlas_drake.planning.agents import load_agents
from atlas_drake.sim.scenario import Scenario
from atlas_drake.sim.walk import walk


@pytest.fixture(scope="module")
def two_steps(tmp_path_factory):
    scenario = Scenario()
    scenario.gait.steps = 2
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
    assert s["max_joint_tracking_error_deg"] < 2.0
    assert s["controller_feasible_fraction"] == 1.0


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
    # The agents after the walk load back.
    agents = load_agents(folder / "weights.json", np.random.SeedSequence(0))
    assert set(agents) == {"double", "single_left", "single_right"}

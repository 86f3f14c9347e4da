"""analysis.gait_timing: a phase log split into the gait's parts (no Drake)."""

import pytest

from atlas_drake.analysis.gait_timing import step_time_split, walk_timing

#: A two-step walk's phase log (times [s]), as the planner records it.
PHASES = [
    {"t": 0.0, "phase": "SETTLE"},
    {"t": 0.5, "phase": "SHIFT"},
    {"t": 1.5, "phase": "CONVERGE"},
    {"t": 1.7, "phase": "SWING"},
    {"t": 4.0, "phase": "REANCHOR"},  # 2.3 s of swing: 2.0 path, 0.3 probe
    {"t": 5.0, "phase": "SHIFT"},
    {"t": 7.0, "phase": "CONVERGE"},
    {"t": 7.5, "phase": "SWING"},
    {"t": 9.4, "phase": "REANCHOR"},  # 1.9 s: the touch-down came before the path's end
    {"t": 10.4, "phase": "FINAL_SHIFT"},
    {"t": 11.4, "phase": "CONVERGE"},
    {"t": 11.6, "phase": "STAND"},
]
STEPS = [
    {"touchdown_time": 4.0, "step_length_m": 0.12},
    {"touchdown_time": 9.4, "step_length_m": 0.14},
]


def test_each_part_gets_its_phases_time():
    split = step_time_split(PHASES, end_time=12.0, swing_duration=2.0)
    assert split["start_settle"] == pytest.approx(0.5)
    assert split["shift"] == pytest.approx(1.0 + 2.0)
    assert split["settle"] == pytest.approx(0.2 + 0.5)
    assert split["swing"] == pytest.approx(2.0 + 1.9)
    assert split["touchdown"] == pytest.approx(0.3)
    assert split["reanchor"] == pytest.approx(2.0)
    assert split["final_shift"] == pytest.approx(1.0)
    assert split["final_settle"] == pytest.approx(0.2)  # the CONVERGE after FINAL_SHIFT
    # Every instant from the start to the end is counted once (STAND aside).
    assert sum(split.values()) == pytest.approx(11.6)


def test_walk_figures_average_over_the_steps():
    t = walk_timing(PHASES, STEPS, distance=0.2, end_time=12.0, swing_duration=2.0)
    assert t["steps"] == 2
    assert t["mean_step_length_m"] == pytest.approx(0.13)
    assert t["walking_time_s"] == pytest.approx(11.5)  # from the first shift
    assert t["speed_m_s"] == pytest.approx(0.2 / 11.5)
    assert t["time_per_step_s"] == pytest.approx((9.4 - 0.5) / 2)
    assert t["time_per_step_by_part_s"]["shift"] == pytest.approx(1.5)
    assert t["time_per_step_by_part_s"]["touchdown"] == pytest.approx(0.15)


def test_a_walk_with_no_step_reports_no_speed():
    t = walk_timing(PHASES[:2], [], distance=0.0, end_time=3.0, swing_duration=2.0)
    assert t["steps"] == 0 and t["time_per_step_s"] is None
    assert t["mean_step_length_m"] == 0.0 and t["speed_m_s"] == 0.0

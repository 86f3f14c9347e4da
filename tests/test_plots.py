"""plots.save_all on a small synthetic walk; the Trace save/load round trip."""

import warnings

import numpy as np
import pytest
from matplotlib.image import imread

from atlas_drake.analysis import plots
from atlas_drake.analysis.traces import Signal, Trace, TraceError, state_names
from atlas_drake.control.wrench import DIAGNOSTIC_NAMES
from atlas_drake.planning.plan import AGENT_NAMES, PLANNER_STATUS_NAMES, GaitPhase
from atlas_drake.robot.contact import SOLE, SupportMode
from atlas_drake.safety.status import SAFETY_STATUS_NAMES

DT = 0.02
#: (phase, duration [s], stance during SWING) of a 2-step walk.
SCHEDULE = (
    (GaitPhase.SETTLE, 0.4, None),
    (GaitPhase.SHIFT, 1.0, None),
    (GaitPhase.CONVERGE, 0.4, None),
    (GaitPhase.SWING, 1.0, "right"),
    (GaitPhase.REANCHOR, 0.4, None),
    (GaitPhase.SHIFT, 1.0, None),
    (GaitPhase.CONVERGE, 0.4, None),
    (GaitPhase.SWING, 1.0, "left"),
    (GaitPhase.REANCHOR, 0.4, None),
    (GaitPhase.FINAL_SHIFT, 1.0, None),
    (GaitPhase.STAND, 0.6, None),
)
STEP = 0.12
DPI = 60  # small PNGs keep the tests fast


def synthetic_trace(joint_names, effort_limits, plant_state_names, seed=0) -> Trace:
    """A plausible 2-step walk (8 s at 50 Hz): every signal and meta key plots.py reads."""
    rng = np.random.default_rng(seed)
    feet = {"left": [0.0, 0.1, 0.0], "right": [0.0, -0.1, 0.0]}
    com = np.zeros(2)
    t_now, phases, poses, steps = 0.0, [], [], []
    rows = []  # (t, phase, mode, commanded com, goal, steps done)
    goal = com.copy()
    for phase, duration, stance in SCHEDULE:
        poses.append({"t": t_now, **{s: list(p) for s, p in feet.items()}})
        ahead = "left" if feet["left"][0] > feet["right"][0] else "right"
        if phase == GaitPhase.SHIFT:
            goal = np.array(feet[ahead][:2])
        elif phase == GaitPhase.FINAL_SHIFT:
            goal = 0.5 * (np.array(feet["left"][:2]) + np.array(feet["right"][:2]))
        phases.append(
            {"t": t_now, "phase": phase.name, "goal_kind": "sole_centre", "goal_xy": goal.tolist()}
        )
        n = int(round(duration / DT))
        start = com.copy()
        mode = SupportMode.DOUBLE if stance is None else SupportMode[stance.upper()]
        for k in range(n):
            if phase in (GaitPhase.SHIFT, GaitPhase.FINAL_SHIFT):
                com = start + (goal - start) * min(1.0, (k + 1) / (0.8 * n))
            rows.append((t_now + k * DT, phase, mode, com.copy(), goal.copy(), len(steps)))
        t_now += n * DT
        if phase == GaitPhase.SWING:
            swing = "left" if stance == "right" else "right"
            feet[swing] = [feet[stance][0] + STEP, feet[swing][1], 0.0]
            steps.append(
                {
                    "index": len(steps),
                    "swing": swing,
                    "stance": stance,
                    "touchdown_time": t_now,
                    "step_length_m": STEP,
                    "landing_xy": feet[swing][:2],
                    "stance_xy": feet[stance][:2],
                    "landing_yaw": 0.0,
                    "planned": [feet[swing][0] + 0.005, feet[swing][1], 0.02],
                }
            )
    poses.append({"t": t_now, **{s: list(p) for s, p in feet.items()}})

    t = np.array([r[0] for r in rows])
    n = len(t)
    commanded = np.array([r[3] for r in rows]) + 0.002 * np.sign(rng.normal(size=(n, 2)))
    measured = np.array([r[3] for r in rows])
    measured = np.vstack([measured[:5], measured[:-5]]) + 0.001 * rng.normal(size=(n, 2))
    planner = np.zeros((n, len(PLANNER_STATUS_NAMES)))
    safety = np.zeros((n, len(SAFETY_STATUS_NAMES)))
    p_idx = {c: i for i, c in enumerate(PLANNER_STATUS_NAMES)}
    s_idx = {c: i for i, c in enumerate(SAFETY_STATUS_NAMES)}
    planner[:, p_idx["phase"]] = [r[1] for r in rows]
    planner[:, p_idx["support_mode"]] = [r[2] for r in rows]
    planner[:, p_idx["steps_completed"]] = [r[5] for r in rows]
    planner[:, [p_idx["commanded_com_x"], p_idx["commanded_com_y"]]] = commanded
    planner[:, [p_idx["goal_x"], p_idx["goal_y"]]] = [r[4] for r in rows]
    safety[:, [s_idx["com_x"], s_idx["com_y"]]] = measured
    safety[:, s_idx["margin"]] = 0.05 + 0.03 * np.sin(t)
    safety[:, s_idx["predicted_margin"]] = 0.05 + 0.03 * np.sin(t + 0.1)
    safety[::50, s_idx["vetoed"]] = 1.0

    nj = len(joint_names)
    state = np.zeros((n, len(plant_state_names)))
    s_cols = {c: i for i, c in enumerate(plant_state_names)}
    q = 0.3 * np.sin(np.outer(t, rng.uniform(0.2, 1.0, nj)))
    for j, name in enumerate(joint_names):
        state[:, s_cols[f"{name}_q"]] = q[:, j]
    state[:, s_cols["pelvis_qw"]] = 1.0
    targets = np.hstack([q + np.radians(0.5) * rng.normal(size=(n, nj)), np.zeros((n, nj))])
    limits = np.asarray(effort_limits, dtype=float)
    tau = 0.4 * limits * np.sin(np.outer(t, rng.uniform(0.5, 2.0, nj)))
    target_names = [f"{j}_q_d" for j in joint_names] + [f"{j}_v_d" for j in joint_names]
    signals = {
        "state": Signal(t, state, tuple(plant_state_names)),
        "estimated_state": Signal(
            t, state + 1e-4 * rng.normal(size=state.shape), tuple(plant_state_names)
        ),
        "actuation": Signal(t, tau, tuple(joint_names)),
        "targets": Signal(t, targets, tuple(target_names)),
        "diagnostics": Signal(t, rng.normal(size=(n, len(DIAGNOSTIC_NAMES))), DIAGNOSTIC_NAMES),
        "support_mode": Signal(t, planner[:, [p_idx["support_mode"]]], ("support_mode",)),
        "planner_status": Signal(t, planner, PLANNER_STATUS_NAMES),
        "safety_status": Signal(t, safety, SAFETY_STATUS_NAMES),
        "proposed_joint_targets": Signal(t, targets, tuple(target_names)),
        "approved_joint_targets": Signal(t, targets, tuple(target_names)),
    }
    episodes = [
        {
            "agent": AGENT_NAMES[i % 3],
            "start_time": 0.5 * i,
            "end_time": 0.5 * i + 0.4,
            "steps": 5 + i,
            "episode_return": 20.0 - 0.001 * (5 + i) - (10.0 if i == 4 else 0.0),
            "reached_goal": i != 4,
        }
        for i in range(7)
    ]
    meta = {
        "joint_names": list(joint_names),
        "effort_limits": limits.tolist(),
        "sole": {k: getattr(SOLE, k) for k in ("x_min", "x_max", "y_outer", "y_inner", "z_sole")},
        "sole_poses": poses,
        "steps": steps,
        "episodes": episodes,
        "phases": phases,
        "penalty_band_width": 0.03,
        "footsteps": {
            "start": [[side, *poses[0][side]] for side in ("left", "right")],
            "steps": [[st["swing"], *st["planned"]] for st in steps],
            "goal": [feet["left"][0], 0.0, 0.0],
            "strategy": "omnidirectional",
        },
    }
    return Trace(signals, meta)


@pytest.fixture(scope="module")
def trace(atlas) -> Trace:
    return synthetic_trace(
        atlas.model.joint_names, atlas.model.effort_limits, state_names(atlas.plant)
    )


def _check_pngs(paths, names):
    assert sorted(p.name for p in paths) == sorted(names)
    for p in paths:
        assert p.is_file() and p.stat().st_size > 0
        image = imread(p)
        assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100


def test_save_all_writes_every_figure(trace, tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a complete trace draws everything, no warning
        paths = plots.save_all(trace, tmp_path / "figures", dpi=DPI)
    _check_pngs(paths, plots.FIGURES)
    assert all(p.parent == tmp_path / "figures" for p in paths)


def test_missing_episodes_skips_only_that_figure(trace, tmp_path):
    partial = Trace(trace.signals, {k: v for k, v in trace.meta.items() if k != "episodes"})
    with pytest.warns(UserWarning, match="agent_returns.png"):
        paths = plots.save_all(partial, tmp_path, dpi=DPI)
    _check_pngs(paths, set(plots.FIGURES) - {"agent_returns.png"})


@pytest.mark.parametrize(
    "key, figures",
    [
        ("sole_poses", (plots.plot_footprints, plots.plot_shift_paths)),
        ("phases", (plots.plot_shift_paths,)),
        ("effort_limits", (plots.plot_torques,)),
        ("episodes", (plots.plot_returns,)),
        ("footsteps", (plots.plot_footsteps,)),
    ],
)
def test_figures_raise_missing_trace_data(trace, key, figures):
    partial = Trace(trace.signals, {k: v for k, v in trace.meta.items() if k != key})
    for plot in figures:
        with pytest.raises(plots.MissingTraceData, match=key):
            plot(partial)


def test_without_planner_status_phases_come_from_meta(trace):
    signals = {k: v for k, v in trace.signals.items() if k != "planner_status"}
    partial = Trace(signals, trace.meta)
    spans = plots._phase_spans(partial)
    assert [p for _, _, p in spans] == [p for p, _, _ in SCHEDULE]
    assert spans[0][0] == 0.0 and spans[-1][1] == pytest.approx(signals["state"].times[-1])
    for plot in (plots.plot_footprints, plots.plot_shift_paths, plots.plot_margin):
        assert plot(partial).axes


def test_malformed_meta_is_skipped_with_a_warning(trace, tmp_path, monkeypatch):
    monkeypatch.setattr(
        plots, "FIGURES", {k: plots.FIGURES[k] for k in ("agent_returns.png", "support_margin.png")}
    )
    meta = dict(trace.meta, episodes=[{"start_time": 0.0}])  # no "agent"
    with pytest.warns(UserWarning, match="agent_returns.png skipped: malformed"):
        paths = plots.save_all(Trace(trace.signals, meta), tmp_path, dpi=DPI)
    assert [p.name for p in paths] == ["support_margin.png"]


def test_shift_paths_use_first_and_last_shift(trace):
    windows = plots._shift_windows(trace)
    assert len(windows) == 2
    np.testing.assert_allclose(windows[0]["goal"], [0.0, -0.1])  # the right sole centre
    np.testing.assert_allclose(windows[1]["goal"], [STEP, 0.1])  # the landed left sole
    assert windows[0]["start"] < windows[0]["end"] < windows[0]["converged"]
    fig = plots.plot_shift_paths(trace)
    assert len(fig.axes) == 2 and all("path length / straight" in a.get_title() for a in fig.axes)


def test_tracking_errors_pair_targets_with_state_columns(trace):
    t, names, err = plots.tracking_errors(trace)
    assert err.shape == (len(t), len(names)) == (len(t), 30)
    assert np.degrees(np.abs(err)).max() < 5.0  # the synthetic error is 0.5 deg rms


def test_sole_rectangle_matches_sole_geometry():
    corners = plots.sole_rectangle((1.0, 2.0, np.pi / 2))
    np.testing.assert_allclose(corners.mean(axis=0), [1.0, 2.0], atol=1e-12)
    extent = corners.max(axis=0) - corners.min(axis=0)
    np.testing.assert_allclose(extent, [SOLE.width, SOLE.length], atol=1e-12)


def test_trace_round_trip(trace, tmp_path):
    path = tmp_path / "traces.npz"
    trace.save(path)
    loaded = Trace.load(path)
    assert loaded.meta == trace.meta
    assert loaded.signals.keys() == trace.signals.keys()
    for name, s in trace.signals.items():
        np.testing.assert_array_equal(loaded.signals[name].times, s.times)
        np.testing.assert_array_equal(loaded.signals[name].data, s.data)
        assert loaded.signals[name].names == tuple(s.names)


def test_trace_load_errors(tmp_path):
    with pytest.raises(TraceError, match="not found"):
        Trace.load(tmp_path / "missing.npz")
    corrupt = tmp_path / "corrupt.npz"
    corrupt.write_bytes(b"not a zip file")
    with pytest.raises(TraceError, match="not a readable"):
        Trace.load(corrupt)
    other = tmp_path / "other.npz"
    np.savez(other, format_version=np.array(99), meta=np.array("{}"))
    with pytest.raises(TraceError, match="format version"):
        Trace.load(other)


def test_path_straightness_is_one_for_a_straight_path_and_more_for_a_detour():
    straight = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0]])
    assert plots.path_straightness(straight) == pytest.approx(1.0)
    detour = np.array([[0.0, 0.0], [0.5, 0.5], [1.0, 0.0]])
    assert plots.path_straightness(detour) == pytest.approx(np.sqrt(2.0))
    short = np.array([[0.0, 0.0], [0.3, 0.0]])  # stopped short of a goal: still 1
    assert plots.path_straightness(short) == pytest.approx(1.0)


def test_returns_one_panel_per_agent_on_the_whole_reward_scale(trace):
    fig = plots.plot_returns(trace)
    agents = {e["agent"] for e in trace.meta["episodes"]}
    bars = [ax for ax in fig.axes if ax.get_ylabel().startswith("actions")]
    returns = [ax for ax in fig.axes if ax.get_ylabel().startswith("episode return")]
    assert len(bars) == len(returns) == len(agents)
    fig.canvas.draw()
    for ax in returns:
        assert ax.yaxis.get_offset_text().get_text() == ""  # no "+1.999e1"
        low, high = ax.get_ylim()
        assert low <= -1.0 and high >= 20.0


def test_tracking_draws_every_group_with_its_own_style(trace):
    fig = plots.plot_tracking(trace)
    lines = fig.axes[0].get_lines()
    labels = [line.get_label() for line in lines]
    assert not any(label.startswith("all joints") for label in labels)
    assert any(label.startswith("legs") for label in labels)
    assert len({line.get_linestyle() for line in lines}) == len(lines)

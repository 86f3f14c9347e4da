"""The user's side: the plots, traces and compare commands, weights from train, one
distance, the Meshcat line, typo hints (each a defect a new user met)."""

import json
import logging
import subprocess
import sys

import numpy as np
import pytest
from test_plots import synthetic_trace

from atlas_drake.analysis import plots
from atlas_drake.analysis.traces import Trace, column_unit, feet_midpoint_distance, state_names
from atlas_drake.learning import ApproximateQAgent
from atlas_drake.planning.agents import WeightsFileError, load_agents


def _tool(*args):
    return subprocess.run(
        [sys.executable, "-m", *args], capture_output=True, text=True, timeout=120
    )


@pytest.fixture(scope="module")
def run_folder(atlas, tmp_path_factory):
    """A run folder of a synthetic walk: traces.npz and summary.json."""
    folder = tmp_path_factory.mktemp("run")
    trace = synthetic_trace(
        atlas.model.joint_names, atlas.model.effort_limits, state_names(atlas.plant)
    )
    trace.save(folder / "traces.npz")
    summary = {
        "steps_completed": 2,
        "steps_requested": 2,
        "fell": False,
        "distance_m": feet_midpoint_distance(trace.meta["sole_poses"]),
        "sim_time_s": 8.0,
        "min_support_margin_m": 0.05,
    }
    (folder / "summary.json").write_text(json.dumps(summary))
    return folder


def test_plots_takes_a_run_folder_and_writes_into_plots(run_folder):
    result = _tool("atlas_drake", "plots", str(run_folder), "--format", "svg", "--dpi", "60")
    assert result.returncode == 0, result.stderr
    written = result.stdout.split()
    assert written and all(p.startswith(str(run_folder / "plots")) for p in written)
    assert all(p.endswith(".svg") for p in written)


@pytest.mark.parametrize("args", [("/nonexistent/run",), ("/nonexistent/traces.npz",)])
def test_plots_bad_input_is_one_line(args):
    result = _tool("atlas_drake", "plots", *args)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr


def test_plots_usage_names_the_module():
    assert "atlas-drake plots" in _tool("atlas_drake", "plots", "--help").stdout


def test_traces_export_writes_a_csv_a_signal_with_units(run_folder, tmp_path):
    result = _tool(
        "atlas_drake", "traces", "export", str(run_folder), "--csv", "--out", str(tmp_path)
    )
    assert result.returncode == 0, result.stderr
    trace = Trace.load(run_folder / "traces.npz")
    assert sorted(p.stem for p in tmp_path.glob("*.csv")) == sorted(trace.signals)
    lines = (tmp_path / "safety_status.csv").read_text().splitlines()
    assert lines[0].startswith("time [s],com_x [m],com_y [m]")
    assert len(lines) == 1 + len(trace.signals["safety_status"].times)
    table = np.loadtxt(tmp_path / "safety_status.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 1:], trace.signals["safety_status"].data, rtol=1e-8)
    bad = _tool("atlas_drake", "traces", "export", "/nonexistent", "--csv")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


def test_column_units():
    assert column_unit("state", "pelvis_z") == "m"
    assert column_unit("state", "pelvis_qw") == "-"
    assert column_unit("state", "l_leg_kny_q") == "rad"
    assert column_unit("state", "l_leg_kny_w") == "rad/s"
    assert column_unit("diagnostics", "left_f_z") == "N"
    assert column_unit("targets", "back_bky_v_d") == "rad/s"


def test_compare_prints_the_table_and_writes_overlays(run_folder, tmp_path):
    out = tmp_path / "cmp"
    result = _tool("atlas_drake", "compare", str(run_folder), str(run_folder), "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "least support margin [mm]" in result.stdout and "50.0" in result.stdout
    assert sorted(p.name for p in out.iterdir()) == [
        "com_paths.png",
        "support_margins.png",
        "tracking.png",
    ]
    bad = _tool("atlas_drake", "compare", str(tmp_path))
    assert bad.returncode == 2 and "no summary.json" in bad.stderr


def test_compare_reads_a_sweeps_results(tmp_path):
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    rows = [{"case": "a", "steps_completed": 3, "steps_requested": 3, "fell": False}]
    (sweep / "results.json").write_text(json.dumps({"rows": rows}))
    result = _tool("atlas_drake", "compare", str(sweep), "--out", str(tmp_path / "cmp"))
    assert result.returncode == 0 and "sweep[a]" in result.stdout


def test_weights_file_of_one_agent_from_train_starts_all_three(tmp_path):
    agent = ApproximateQAgent(rng=np.random.default_rng(0))
    agent.weights = (1.0, 2.0, 3.0, 4.0, -5.0)
    agent.save(tmp_path / "direct_rep00.json")
    agents = load_agents(tmp_path / "direct_rep00.json", np.random.SeedSequence(0))
    assert sorted(agents) == ["double", "single_left", "single_right"]
    assert all(a.weights == (1.0, 2.0, 3.0, 4.0, -5.0) for a in agents.values())
    (tmp_path / "other.json").write_text('{"format": "something"}')
    with pytest.raises(WeightsFileError, match="neither a run's weights.json"):
        load_agents(tmp_path / "other.json", np.random.SeedSequence(0))


def test_one_distance_in_the_summary_and_the_footprints(atlas):
    trace = synthetic_trace(
        atlas.model.joint_names, atlas.model.effort_limits, state_names(atlas.plant)
    )
    distance = feet_midpoint_distance(trace.meta["sole_poses"])
    first, last = trace.meta["sole_poses"][0], trace.meta["sole_poses"][-1]
    mid = [0.5 * (p["left"][0] + p["right"][0]) for p in (first, last)]
    assert distance == pytest.approx(mid[1] - mid[0])
    title = plots.plot_footprints(trace).axes[0].get_title()
    assert f"{distance:.3f} m forward (feet midpoint)" in title


def test_meshcat_line_only_when_watching_live(caplog):
    from atlas_drake.sim.walk import _make_meshcat

    with caplog.at_level(logging.INFO, logger="drake"):
        _make_meshcat(True, live=False)
    assert not any("listening" in r.getMessage() for r in caplog.records)
    with caplog.at_level(logging.INFO, logger="drake"):
        _make_meshcat(True, live=True)
    assert any("listening" in r.getMessage() for r in caplog.records)

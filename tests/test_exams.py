"""Closed-loop simulations of the controller: stand, track a scripted move, one step."""

import json

import pytest

from atlas_drake.cli import exams_command
from atlas_drake.control.whole_body_qp import WRENCH_TOLERANCE
from atlas_drake.sim import controller_exams as exams
from atlas_drake.sim.scenario import Scenario


@pytest.fixture(scope="module")
def tracking():
    return {m: exams.run_tracking(Scenario(), m) for m in ("computed_torque", "pd_gravity")}


@pytest.mark.slow
def test_stand_10_s():
    r = exams.run_stand(Scenario(), duration=10.0)
    print("stand:", r)
    assert not r["fell"] and r["sim_time_s"] == pytest.approx(10.0)
    assert r["pelvis_height_drift_m"] < 5e-3
    # The default: the whole-body QP (joints by a weak posture task: the CoM task leads)
    # reading noisy sensors. Measured: legs 0.10 deg, back 0.07, neck 0.02; the arms 2.04,
    # all of it the lightest link's, the left wrist (l_arm_lwy), which wanders slowly on
    # the weak posture task, the further the longer the torques are held (the 10 ms
    # cycle; 1.27 deg with a 5 ms cycle, 0.68 with a 3 ms one).
    by_group = r["max_joint_error_deg_by_group"]
    assert set(by_group) == {"legs", "back", "arms", "neck"}
    assert by_group["legs"] < 0.5 and by_group["back"] < 0.5 and by_group["neck"] < 0.5
    assert by_group["arms"] < 2.5
    assert r["max_joint_error_deg"] == max(by_group.values())
    assert r["foot_slip_m"] < 1e-3
    assert r["feasible_fraction"] == 1.0


@pytest.mark.slow
def test_computed_torque_tracks_better_than_pd_gravity(tracking):
    ct, pd = tracking["computed_torque"], tracking["pd_gravity"]
    print(
        "tracking RMS [deg]: computed_torque",
        ct["rms_joint_error_deg"],
        "pd_gravity",
        pd["rms_joint_error_deg"],
    )
    assert not ct["fell"] and not pd["fell"]
    assert ct["rms_joint_error_deg"] < pd["rms_joint_error_deg"]


@pytest.mark.slow
def test_load_transfer_one_scripted_step():
    r = exams.run_load_transfer(Scenario())
    print("load transfer:", r)
    assert not r["fell"]
    assert r["final_phase"] == "STAND"
    assert r["touchdown_time_s"] == r["touchdown_time_s"]  # touch-down confirmed (not NaN)
    # The implied contact wrenches are feasible at the estimates the torques were solved
    # from; judged at a later estimate (qp_held: perfect sensors, or logs between
    # sensing instants) a just-landed sole's CoP may lie up to a mm outside the sole
    # (measured with the noisy default, every plant step logged: none of 13001 ticks).
    assert r["infeasible_solved_ticks"] == 0
    assert r["infeasible_ticks"] < 0.01 * r["ticks"]
    # Measured: the left wrist 2.05 deg at most (1.26 with a 5 ms cycle: as standing),
    # the legs 0.69 (the swing knee lagged 2.36 deg at cbb4135, before the cycle's
    # pipeline), the back 0.30.
    assert r["max_joint_error_deg"] < 2.5
    assert r["max_joint_error_deg_by_group"]["legs"] < 1.0
    assert r["max_joint_error_deg_by_group"]["back"] < 1.0
    assert r["step_length_m"] == pytest.approx(Scenario().load_transfer.step_forward, abs=0.01)
    for side, foot in r["feet"].items():
        # Never pulls on the ground, up to the solver's tolerance; and at its solves the QP
        # keeps every stance sole pressed with min_normal_force (the unloading left foot
        # down to 10 N measured, up to its lift-off; -8e-8 N without the floor).
        assert foot["min_normal_force_n"] >= -WRENCH_TOLERANCE[1], side
        floor = Scenario().controller.whole_body_qp.min_normal_force
        assert foot["min_normal_force_solved_n"] >= floor - WRENCH_TOLERANCE[1], side
        # Where it presses (>= exams.LOADED_SOLE_FORCE): the held ticks above.
        assert foot["min_cop_margin_m"] >= -1e-3, side


@pytest.mark.slow
def test_run_push_standing_tells_survival_from_a_fall():
    small = exams.run_push(Scenario(), 0.0, 10.0, "standing")
    assert small["survived"] and small["push_time_s"] == exams.PUSH_STANDING_TIME
    assert small["max_qp_solve_failures"] == 0
    big = exams.run_push(Scenario(), 0.0, 200.0, "standing")  # 2000 N for 0.1 s
    assert not big["survived"]
    with pytest.raises(ValueError, match="moment"):
        exams.run_push(Scenario(), 0.0, 10.0, "jumping")


@pytest.mark.parametrize(
    "argv, message",
    [
        (["push", "--moments", "shift,jumping"], "--moments takes"),
        (["push", "--check", "10", "20"], "--check takes 1 or 3"),
        (["push", "--plot", "polar.gif"], "--plot must end in"),
        (["push", "--plot", "no/such/folder/polar.png"], "--plot: no folder"),
        (["push", "--check", "30", "--plot", "polar.png"], "--check has nothing to draw"),
        (["push", "--directions", "90", "--plot", "polar.png"], "drop --directions"),
    ],
)
def test_push_exam_bad_options_are_one_line_errors(argv, message, capsys):
    assert exams_command.main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_push_exam_polar_draws_one_closed_curve_per_moment():
    from atlas_drake.analysis.sweep_plots import push_exam_polar

    directions = {f"{45 * i:g}": {"survived_n_s": 10.0 + i, "fell_n_s": 12.5 + i} for i in range(8)}
    results = {m: {"directions": directions, "min_survived_n_s": 10.0} for m in ("a", "b")}
    (ax,) = push_exam_polar(results).axes
    assert ax.name == "polar" and len(ax.lines) == 2
    r = ax.lines[0].get_ydata()
    assert len(r) == 9 and r[0] == r[-1] == 10.0 and r[3] == 13.0


def test_push_exam_bisects_only_the_chosen_directions(monkeypatch, capsys):
    """``--directions``: the bisection pushes in those angles only (a fake run_push that
    survives up to 30 N s to the left and 50 N s elsewhere)."""
    pushed = []

    def fake_run_push(scenario, deg, impulse, moment):
        pushed.append(deg)
        return {"survived": impulse <= (30.0 if deg == 90.0 else 50.0)}

    monkeypatch.setattr(exams, "run_push", fake_run_push)
    assert (
        exams_command.main(["push", "--moments", "single", "--directions", "90", "270", "--json"])
        == 0
    )
    out = json.loads(capsys.readouterr().out)["push"]["single"]
    assert set(pushed) == {90.0, 270.0}
    assert list(out["directions"]) == ["90", "270"]
    assert out["directions"]["90"]["survived_n_s"] <= 30.0 < out["directions"]["90"]["fell_n_s"]
    assert out["min_survived_n_s"] == out["directions"]["90"]["survived_n_s"]
    assert exams.push_directions(4) == [0.0, 90.0, 180.0, 270.0]


def test_push_exam_reports_a_moment_the_walk_never_reaches(tmp_path, monkeypatch, capsys):
    """A controller whose undisturbed walk never lifts a foot (pd_gravity falls in its
    first shift): the single-support moment is ``reached: false`` with the reason, the
    other moments are examined and drawn, and the exit status is 0 (a finding, not an
    error), where this was a traceback."""

    def fake_run_push(scenario, deg, impulse, moment):
        if moment == "single":
            raise exams.MomentNotReached("no SWING phase")
        return {"survived": impulse <= 30.0}

    monkeypatch.setattr(exams, "run_push", fake_run_push)
    plot = tmp_path / "polar.png"
    assert (
        exams_command.main(["push", "--moments", "standing,single", "--json", "--plot", str(plot)])
        == 0
    )
    out = json.loads(capsys.readouterr().out)["push"]
    assert out["standing"]["reached"] and 27.5 <= out["standing"]["min_survived_n_s"] <= 30.0
    assert out["single"] == {"moment": "single", "reached": False, "reason": "no SWING phase"}
    assert plot.stat().st_size > 0


@pytest.mark.slow
def test_push_moments_of_a_walk_that_never_lifts_a_foot():
    """pd_gravity's undisturbed walk (the real one), sensing every 5 ms, has a shift but
    no swing: the single moment is the reason, a sentence, not a time. (With the default
    10 ms sensing it falls in its first shift, at 4.7 s: no shift moment either.)"""
    from atlas_drake.sim.scenario import dump_scenario

    scenario = Scenario()
    scenario.controller.mode = "pd_gravity"
    moments = exams._walk_moments(dump_scenario(scenario))
    for moment, phase in (("shift", "SHIFT"), ("single", "SWING")):
        assert moments[moment].startswith(f"the undisturbed walk has no complete {phase} phase")
    scenario.sensors.period = 0.005
    moments = exams._walk_moments(dump_scenario(scenario))
    assert isinstance(moments["shift"], float)
    assert moments["single"].startswith("the undisturbed walk has no complete SWING phase")

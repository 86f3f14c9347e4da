"""Sensor faults and latency (README "Sensor faults and latency"): the scenario's
``faults:`` entries, the instruments' readings under each fault and with latency (the
Instruments system alone: FixValue inputs, a Simulator over it), the fault detectors on
synthetic sequences, and one short walk with a stuck encoder."""

import json
import subprocess
import sys

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from atlas_drake.sensing.config import SensorsConfig
from atlas_drake.sensing.sensors import NOISE_SIZE, Instruments
from atlas_drake.sim.scenario import ScenarioError, load_scenario
from tests.test_sensing import _fix_inputs, _x0

DT = 1e-3  # the plant step [s]
PERIOD = SensorsConfig().period  # the sensing cycle [s]

GOOD = [
    "{kind: gyro_bias, time: 2.0, rate_deg_s: [0.5, 0, 0]}",
    "{kind: gyro_drift, time: 1.0, drift_deg_s2: [0, 0, 0.1]}",
    "{kind: encoder_stuck, time: 2.0, joint: l_leg_kny}",
    "{kind: encoder_dropout, time: 2.0, joint: r_leg_hpy, duration: 0.5}",
    "{kind: ft_dropout, time: 3.0, side: left, duration: 0.5}",
]


@pytest.mark.parametrize("entry", GOOD)
def test_each_kind_of_fault_loads(entry):
    scenario = load_scenario(data=f"faults: [{entry}]")
    (fault,) = scenario.faults
    assert fault.kind in entry and fault.time >= 1.0


@pytest.mark.parametrize(
    "entry, fragment",
    [
        ("{kind: gyro_bais, time: 1, rate_deg_s: [1, 0, 0]}", "faults[0].kind must be one of"),
        ("{kind: gyro_bias, tme: 1, rate_deg_s: [1, 0, 0]}", "unknown field 'faults[0].tme'"),
        ("{kind: gyro_bias, time: 1}", "faults[0].rate_deg_s is needed by kind gyro_bias"),
        ("{kind: gyro_bias, time: 1, rate_deg_s: [1, 0]}", "faults[0].rate_deg_s must have 3"),
        ("{kind: gyro_bias, time: 1, rate_deg_s: [1e3, 0, 0]}", "faults[0].rate_deg_s[0] must"),
        ("{kind: gyro_drift, time: -1, drift_deg_s2: [0, 0, 1]}", "faults[0].time must be in"),
        ("{kind: encoder_stuck, time: 1}", "faults[0].joint is needed by kind encoder_stuck"),
        ("{kind: encoder_stuck, time: 1, joint: l_leg_kny, side: left}", "faults[0].side is not"),
        ("{kind: encoder_dropout, time: 1, joint: l_leg_kny}", "faults[0].duration is needed"),
        (
            "{kind: encoder_dropout, time: 1, joint: l_leg_kny, duration: -0.1}",
            "faults[0].duration must be in",
        ),
        ("{kind: ft_dropout, time: 1, side: middle, duration: 1}", "faults[0].side must be one"),
        ("{kind: ft_dropout, time: 1, side: left, duration: 0}", "faults[0].duration must be"),
    ],
)
def test_bad_fault_entries_are_one_line_errors(entry, fragment):
    with pytest.raises(ScenarioError) as error:
        load_scenario(data=f"faults: [{GOOD[0]}, {entry}]".replace("faults[0]", "x"))
    message = str(error.value).replace("faults[1]", "faults[0]")
    assert fragment in message and "\n" not in message, message


def test_latency_is_checked_against_its_range_and_the_plant_step():
    assert load_scenario(data="sensors: {latency: 0.005}").sensors.latency == 0.005
    for value, fragment in (
        (0.03, "sensors.latency must be in"),
        (-0.001, "must be in"),
        (0.0015, "whole multiple of plant_config.time_step"),
    ):
        with pytest.raises(ScenarioError, match=fragment):
            load_scenario(data=f"sensors: {{latency: {value}}}")
    with pytest.raises(ScenarioError, match="need the instruments"):
        load_scenario(data="sensors: {mode: perfect, latency: 0.01}")


def _run(text: str, out, *args: str, timeout: float) -> subprocess.CompletedProcess:
    """``python -m atlas_drake.run`` with scenario text ``text`` into ``out`` (quiet,
    no replay, no plots), then ``args``."""
    command = [sys.executable, "-m", "atlas_drake.run", *args, "--scenario-text", text]
    command += ["--out", str(out), "--quiet", "--no-replay", "--no-plots"]
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize(
    "text, line",
    [
        (
            "faults: [{kind: encoder_stuck, time: 1.0, joint: l_leg_knee}]",
            "error: faults[0].joint: the model has no joint 'l_leg_knee': did you mean l_leg_kny?",
        ),
        (
            "faults: [{kind: ft_dropout, time: 1.0, side: left}]",
            "error: faults[0].duration is needed by kind ft_dropout",
        ),
        (
            "faults: [{kind: imu_stuck, time: 1.0}]",
            "error: faults[0].kind must be one of ('gyro_bias', 'gyro_drift', "
            "'encoder_stuck', 'encoder_dropout', 'ft_dropout'), got 'imu_stuck'",
        ),
    ],
)
def test_a_bad_fault_is_one_line_exit_2_from_the_run_command(text, line, tmp_path):
    result = _run(text, tmp_path / "r", timeout=300)
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip().splitlines() == [line]


# ---------------------------------------------------------------- the instruments
def _faulted(atlas, entries: str, **config):
    """A Simulator over the Instruments alone (exact readings unless ``config`` says
    otherwise), its inputs fixed, initialised; the fault entries' YAML."""
    faults = load_scenario(data=f"faults: [{entries}]").faults if entries else []
    config = SensorsConfig(**{"noise_scale": 0.0, "encoder_resolution": 0.0, **config})
    dut = Instruments(atlas.plant, atlas.model, config, DT, faults=faults)
    simulator = Simulator(dut)
    ctx = simulator.get_mutable_context()
    _fix_inputs(atlas, dut, ctx, np.zeros(NOISE_SIZE))
    simulator.Initialize()
    return dut, simulator, ctx


def _move_joint(atlas, dut, ctx, joint: int, delta: float):
    x = _x0(atlas)
    x[atlas.model.q_index[joint]] += delta
    x[atlas.plant.num_positions() + atlas.model.v_index[joint]] = 1.0
    dut.GetInputPort("true_state").FixValue(ctx, x)


def _at_cycle(simulator, k):
    """Advances past the k-th sensing instant (before the next)."""
    simulator.AdvanceTo(k * PERIOD)


def test_a_gyro_bias_and_a_drift_are_added_from_their_time_on(atlas):
    entries = (
        "{kind: gyro_bias, time: 0.03, rate_deg_s: [1, 0, 0]}, "
        "{kind: gyro_drift, time: 0.05, drift_deg_s2: [0, 0, 10]}"
    )
    dut, simulator, ctx = _faulted(atlas, entries)
    gyro = dut.GetOutputPort("imu_angular_velocity")
    true = np.array([0.1, -0.2, 0.3])  # _fix_inputs
    _at_cycle(simulator, 2)
    np.testing.assert_allclose(gyro.Eval(ctx), true)
    _at_cycle(simulator, 4)
    np.testing.assert_allclose(gyro.Eval(ctx), true + [np.radians(1), 0, 0])
    _at_cycle(simulator, 9)
    t = 9 * PERIOD - 0.75 * DT  # the sample's instant
    np.testing.assert_allclose(
        gyro.Eval(ctx), true + np.radians([1, 0, 10 * (t - 0.05)]), rtol=1e-12
    )


def test_a_stuck_encoder_holds_its_last_reading_and_reads_no_velocity(atlas):
    joint = atlas.model.joint_names.index("l_leg_kny")
    dut, simulator, ctx = _faulted(atlas, "{kind: encoder_stuck, time: 0.025, joint: l_leg_kny}")
    q_port, v_port = dut.GetOutputPort("joint_positions"), dut.GetOutputPort("joint_velocities")
    _move_joint(atlas, dut, ctx, joint, 0.1)
    _at_cycle(simulator, 2)  # 0.02: read
    held = q_port.Eval(ctx)[joint]
    assert held == pytest.approx(atlas.q_nominal[atlas.model.q_index[joint]] + 0.1)
    assert v_port.Eval(ctx)[joint] == 1.0
    _move_joint(atlas, dut, ctx, joint, 0.3)
    _at_cycle(simulator, 6)
    assert q_port.Eval(ctx)[joint] == held and v_port.Eval(ctx)[joint] == 0.0
    others = np.delete(q_port.Eval(ctx), joint)  # the other joints read on
    np.testing.assert_allclose(others, np.delete(atlas.q_nominal[atlas.model.q_index], joint))


def test_an_encoder_dropout_reads_nan_for_its_duration(atlas):
    joint = atlas.model.joint_names.index("r_leg_hpy")
    entry = "{kind: encoder_dropout, time: 0.025, joint: r_leg_hpy, duration: 0.03}"
    dut, simulator, ctx = _faulted(atlas, entry)
    q_port, v_port = dut.GetOutputPort("joint_positions"), dut.GetOutputPort("joint_velocities")
    _at_cycle(simulator, 2)
    assert np.isfinite(q_port.Eval(ctx)).all()
    for k in (3, 4, 5):  # samples at 0.029, 0.039, 0.049 s
        _at_cycle(simulator, k)
        assert np.isnan(q_port.Eval(ctx)[joint]) and np.isnan(v_port.Eval(ctx)[joint])
        assert np.isnan(q_port.Eval(ctx)).sum() == 1
    _at_cycle(simulator, 6)  # 0.059 >= 0.055: reads again
    assert np.isfinite(q_port.Eval(ctx)).all() and np.isfinite(v_port.Eval(ctx)).all()


def test_an_ft_dropout_reads_nan_on_that_foot_only(atlas):
    dut, simulator, ctx = _faulted(
        atlas, "{kind: ft_dropout, time: 0.015, side: right, duration: 1}"
    )
    wrenches, normal = dut.GetOutputPort("foot_wrenches"), dut.GetOutputPort("foot_normal_forces")
    _at_cycle(simulator, 1)
    assert np.isfinite(wrenches.Eval(ctx)).all()
    _at_cycle(simulator, 2)
    assert np.isfinite(wrenches.Eval(ctx)[:6]).all() and np.isnan(wrenches.Eval(ctx)[6:]).all()
    assert np.isfinite(normal.Eval(ctx)[0]) and np.isnan(normal.Eval(ctx)[1])


@pytest.mark.parametrize("latency", [0.0, 0.003, 0.01, 0.017])
def test_latency_delays_the_readings_by_its_plant_steps(atlas, latency):
    """The first joint's true position is the plant step's index (set before each step):
    the reading published at a sensing instant is the state ``latency`` before it."""
    joint = 0
    dut, simulator, ctx = _faulted(atlas, "", latency=latency)
    q_port = dut.GetOutputPort("joint_positions")
    q_true0 = atlas.q_nominal[atlas.model.q_index[joint]]
    read = {}
    for m in range(1, 61):  # plant steps 1 ms apart: the state after step m is m
        _move_joint(atlas, dut, ctx, joint, float(m))
        simulator.AdvanceTo(m * DT + 0.5 * DT)
        if (m + 1) % round(PERIOD / DT) == 0:  # the sensing instant (m + 0.25) ms passed
            read[m + 1] = q_port.Eval(ctx)[joint] - q_true0  # cycle tick (m + 1) ms
    lag = round(latency / DT)
    for tick, value in read.items():
        expected = tick - 1 - lag  # the state the last step before the tick gave, lag ago
        assert value == pytest.approx(max(expected, 0.0) if expected >= 1 else 0.0), (tick, read)


# ---------------------------------------------------------------- the detectors
RESOLUTION, ENCODER_NOISE, VELOCITY_NOISE = 2 * np.pi / 2**16, 5e-5, 0.01
N_JOINTS, WEIGHT = 30, 1500.0  # [-], [N]


def _walk_like_readings(rng, cycles=300, period=PERIOD):
    """Synthetic readings of a moving robot: each joint a slow sinusoid (some still),
    read with the instruments' noise and quantisation; the command is the truth."""
    t = np.arange(cycles) * period
    amplitude = np.where(np.arange(N_JOINTS) % 3 == 0, 0.0, 0.2)  # every third joint still
    q_true = amplitude * np.sin(2 * np.pi * 0.5 * t[:, None] + np.arange(N_JOINTS))
    v_true = (
        amplitude * 2 * np.pi * 0.5 * np.cos(2 * np.pi * 0.5 * t[:, None] + np.arange(N_JOINTS))
    )
    q_read = RESOLUTION * np.rint(
        (q_true + ENCODER_NOISE * rng.standard_normal(q_true.shape)) / RESOLUTION
    )
    v_read = v_true + VELOCITY_NOISE * rng.standard_normal(v_true.shape)
    return t, q_read, q_true.copy(), v_read


def _scan(t, q_read, q_cmd, forces, stance, v_read, config=None):
    """The first fault of each growing window (as the monitor asks, cycle by cycle)."""
    from atlas_drake.sensing.fault_monitor import DetectorConfig, first_fault

    config = config or DetectorConfig()
    for k in range(1, len(t) + 1):
        lo = max(0, k - 40)
        found = first_fault(
            t[lo:k],
            q_read[lo:k],
            q_cmd[lo:k],
            forces[lo:k],
            stance[lo:k],
            WEIGHT,
            None if v_read is None else v_read[lo:k],
            config,
        )
        if found is not None:
            return k - 1, found
    return None, None


def _standing_forces(cycles, rng):
    forces = np.full((cycles, 2), WEIGHT / 2) + 0.5 * rng.standard_normal((cycles, 2))
    return forces, np.ones((cycles, 2), bool)


@pytest.mark.parametrize("seed", range(5))
def test_the_detectors_stay_quiet_on_normal_noisy_readings(seed):
    rng = np.random.default_rng(seed)
    t, q_read, q_cmd, v_read = _walk_like_readings(rng)
    forces, stance = _standing_forces(len(t), rng)
    # single support on the left for a while: the right foot reads noise around 0
    forces[100:200] = [WEIGHT, 0.0] + 0.5 * rng.standard_normal((100, 2))
    stance[100:200] = [True, False]
    # double support with the CoM over the left foot (about to lift the right)
    forces[200:250] = [WEIGHT - 3.0, 3.0] + 0.5 * rng.standard_normal((50, 2))
    assert _scan(t, q_read, q_cmd, forces, stance, v_read) == (None, None)


def test_the_detectors_stay_quiet_on_noise_free_readings_of_a_still_robot():
    rng = np.random.default_rng(0)
    cycles = 200
    t = np.arange(cycles) * PERIOD
    q = np.tile(rng.uniform(-1, 1, N_JOINTS), (cycles, 1))  # frozen: noise-free, still
    v = 1e-9 * rng.standard_normal((cycles, N_JOINTS))  # a simulated joint's last digits
    q_cmd = q + 0.01  # standing a little off its command, as a held joint does
    forces, stance = _standing_forces(cycles, rng)
    assert _scan(t, q, q_cmd, forces, stance, v) == (None, None)


def test_a_still_joint_far_off_its_command_is_not_stuck():
    """The rear ankle of a long stance stands 0.11 rad off its command, still; its
    quantised counts repeat (examples/fast_gait.yaml, seed 0, flagged at error 0.1)."""
    rng = np.random.default_rng(3)
    cycles = 200
    t = np.arange(cycles) * PERIOD
    q = np.tile(rng.uniform(-1, 1, N_JOINTS), (cycles, 1))
    v = 1e-3 * rng.standard_normal((cycles, N_JOINTS))  # a live joint's velocity reading
    q_cmd = q - 0.11
    forces, stance = _standing_forces(cycles, rng)
    assert _scan(t, q, q_cmd, forces, stance, v) == (None, None)


def test_a_stuck_encoder_is_found_by_its_frozen_counts_within_the_frozen_window():
    from atlas_drake.sensing.fault_monitor import ENCODER_STUCK, message

    rng = np.random.default_rng(1)
    t, q_read, q_cmd, v_read = _walk_like_readings(rng)
    forces, stance = _standing_forces(len(t), rng)
    joint = 3  # a still joint: only the frozen counts can tell
    q_read[120:, joint] = q_read[119, joint]
    v_read[120:, joint] = 0.0
    k, found = _scan(t, q_read, q_cmd, forces, stance, v_read)
    assert found.code == ENCODER_STUCK and found.index == joint
    # since: the first repeat of the frozen count (a still joint's count may repeat
    # by itself a few cycles before)
    assert 120 <= k <= 124 and t[110] <= found.since <= t[120]
    names = [f"j{i}" for i in range(N_JOINTS)]
    assert message(found.code, found.index, 1.2, names) == (
        "sensor fault: encoder j3 stuck since 1.20 s"
    )


def test_a_stuck_encoder_of_a_commanded_joint_is_found_without_its_velocity():
    rng = np.random.default_rng(2)
    t, q_read, q_cmd, v_read = _walk_like_readings(rng)
    forces, stance = _standing_forces(len(t), rng)
    joint = 4  # moving 0.2 rad at 0.5 Hz: 0.06 rad in a window
    q_read[150:, joint] = q_read[149, joint]
    k, found = _scan(t, q_read, q_cmd, forces, stance, None)
    assert found.index == joint and 150 <= k <= 160


def test_a_lost_encoder_and_a_lost_or_flat_force_sensor_are_found():
    from atlas_drake.sensing.fault_monitor import ENCODER_LOST, FT_DEAD, FT_LOST

    rng = np.random.default_rng(3)
    t, q_read, q_cmd, v_read = _walk_like_readings(rng, cycles=100)
    forces, stance = _standing_forces(len(t), rng)
    q_nan = q_read.copy()
    q_nan[50:, 7] = np.nan
    k, found = _scan(t, q_nan, q_cmd, forces, stance, v_read)
    assert (found.code, found.index, k, found.since) == (ENCODER_LOST, 7, 52, t[50])
    f_nan = forces.copy()
    f_nan[60:, 1] = np.nan
    k, found = _scan(t, q_read, q_cmd, f_nan, stance, v_read)
    assert (found.code, found.index, k) == (FT_LOST, 1, 62)
    # single support on the left from cycle 40; its sensor reads flat zero from 70
    f_flat, s_single = forces.copy(), stance.copy()
    f_flat[40:] = [WEIGHT, 0.0]
    s_single[40:] = [True, False]
    f_flat[70:, 0] = 0.0
    k, found = _scan(t, q_read, q_cmd, f_flat, s_single, v_read)
    assert (found.code, found.index) == (FT_DEAD, 0) and 70 <= k <= 80
    # in double support a flat foot whose weight the other carries is not a fault
    f_other = forces.copy()
    f_other[30:] = [0.0, WEIGHT]
    assert _scan(t, q_read, q_cmd, f_other, stance, v_read) == (None, None)
    # ... but a flat foot while the weight is missing is
    f_missing = forces.copy()
    f_missing[30:, 0] = 0.0
    k, found = _scan(t, q_read, q_cmd, f_missing, stance, v_read)
    assert (found.code, found.index) == (FT_DEAD, 0)


# ---------------------------------------------------------------- the estimator
def test_the_estimator_keeps_its_last_estimate_of_a_joint_that_reads_nothing(atlas):
    from tests.test_sensing import _estimator, _steps

    dut, ctx = _estimator(atlas)
    before = _steps(dut, ctx, 3).copy()
    q = atlas.q_nominal[atlas.model.q_index].copy()
    q[5] = np.nan
    v = np.zeros(30)
    v[5] = np.nan
    dut.GetInputPort("joint_positions").FixValue(ctx, q)
    dut.GetInputPort("joint_velocities").FixValue(ctx, v)
    wrenches = np.zeros(12)
    wrenches[5], wrenches[11] = np.nan, 860.0  # the left F/T sensor reads nothing
    dut.GetInputPort("foot_wrenches").FixValue(ctx, wrenches)
    after = _steps(dut, ctx, 3)
    assert np.isfinite(after).all()
    np.testing.assert_allclose(after, before, atol=1e-6)  # still standing where it was
    np.testing.assert_array_equal(ctx.get_discrete_state(0).get_value()[12:14], [1.0, 1.0])


# ---------------------------------------------------------------- a walk
@pytest.mark.slow
def test_a_walk_with_an_encoder_stuck_early_stops_standing_and_names_it(tmp_path):
    """The stance knee sticks in the first swing (1.77 to 4.2 s): the robot stops on
    one foot, that knee estimated from its level sole, and stands."""
    text = "faults: [{kind: encoder_stuck, time: 2.0, joint: r_leg_kny}]"
    result = _run(text, tmp_path / "r", "--steps", "2", "--seed", "0", timeout=600)
    assert result.returncode in (0, 1), result.stderr
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert not summary["fell"], summary["end_reason"]
    assert summary["end_reason"].startswith(
        "planner stopped: sensor fault: encoder r_leg_kny stuck since 2.0"
    ), summary["end_reason"]
    assert summary["end_reason"].endswith("stood 1 s")
    stopped = [p for p in summary["phases"] if p["phase"] == "STOPPED"]
    assert stopped and summary["sim_time_s"] >= stopped[0]["t"] + 1.0  # it stood that long
    assert summary["estimate_position_error_max_m"] < 0.01  # the knee found from the sole


def test_the_estimator_predicts_across_the_latency(atlas):
    """With ``latency`` the estimate is carried on at its velocities by that much: a
    joint read at q moving at v is estimated at q + latency v."""
    from atlas_drake.sensing.estimator import StateEstimator
    from tests.test_sensing import _steps

    latency = 0.01
    dut = StateEstimator(atlas.plant, atlas.model, SensorsConfig(latency=latency), _x0(atlas), DT)
    ctx = dut.CreateDefaultContext()
    qi = atlas.model.q_index
    v = np.zeros(30)
    v[2] = 0.5  # [rad/s]
    for name, value in (
        ("joint_positions", atlas.q_nominal[qi]),
        ("joint_velocities", v),
        ("imu_angular_velocity", np.zeros(3)),
        ("imu_linear_acceleration", [0.0, 0.0, 9.81]),
        ("imu_orientation", atlas.q_nominal[:4]),
        ("foot_wrenches", np.r_[np.zeros(5), 860.0, np.zeros(5), 860.0]),
    ):
        dut.GetInputPort(name).FixValue(ctx, value)
    x = _steps(dut, ctx, 200)  # the velocity filter settled
    q_est = x[qi]
    assert q_est[2] == pytest.approx(atlas.q_nominal[qi[2]] + latency * 0.5, rel=1e-9)
    np.testing.assert_allclose(np.delete(q_est, 2), np.delete(atlas.q_nominal[qi], 2))


def test_the_fault_monitor_latches_the_first_fault_and_flags_its_encoder():
    """The FaultMonitor system alone (FixValue inputs, its periodic update by hand)."""
    from atlas_drake.sensing.fault_monitor import ENCODER_STUCK
    from atlas_drake.sensing.monitor import FaultMonitor

    dut = FaultMonitor(N_JOINTS, WEIGHT, PERIOD, DT)
    ctx = dut.CreateDefaultContext()
    rng = np.random.default_rng(4)
    dut.GetInputPort("foot_normal_forces").FixValue(ctx, [WEIGHT / 2, WEIGHT / 2])
    dut.GetInputPort("support_mode").FixValue(ctx, [0.0])
    dut.GetInputPort("desired_state").FixValue(ctx, np.zeros(2 * N_JOINTS))
    fault, flags = dut.GetOutputPort("sensor_fault"), dut.GetOutputPort("encoder_faults")
    q = rng.standard_normal(N_JOINTS)
    for k in range(30):
        q_read = q + (1e-4 * rng.standard_normal(N_JOINTS) if k < 10 else 0.0)
        v_read = 0.01 * rng.standard_normal(N_JOINTS)
        if k >= 10:
            q_read = q.copy()
            q_read[np.arange(N_JOINTS) != 6] += 1e-4 * rng.standard_normal(N_JOINTS - 1)
            v_read[6] = 0.0  # joint 6 frozen from cycle 10
        dut.GetInputPort("joint_positions").FixValue(ctx, q_read)
        dut.GetInputPort("joint_velocities").FixValue(ctx, v_read)
        ctx.SetTime((k + 1) * PERIOD - 0.75 * DT)
        ctx.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(ctx).Clone())
        if k < 14:
            assert fault.Eval(ctx)[0] == 0.0, k
    code, index, since = fault.Eval(ctx)
    assert (code, index) == (ENCODER_STUCK, 6)
    # since: the first repeat (cycle 11 repeats cycle 10's value; in the instruments
    # the first stuck sample repeats the last good one)
    assert since == pytest.approx(12 * PERIOD - 0.75 * DT)
    np.testing.assert_array_equal(flags.Eval(ctx), np.eye(N_JOINTS)[6])
    for k in range(30, 45):  # joint 6 reads again, joint 2 freezes: the first is kept
        q_read = q + 1e-4 * rng.standard_normal(N_JOINTS)
        q_read[2] = q[2]
        v_read = 0.01 * rng.standard_normal(N_JOINTS)
        v_read[2] = 0.0
        dut.GetInputPort("joint_positions").FixValue(ctx, q_read)
        dut.GetInputPort("joint_velocities").FixValue(ctx, v_read)
        ctx.SetTime((k + 1) * PERIOD - 0.75 * DT)
        ctx.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(ctx).Clone())
    assert tuple(fault.Eval(ctx)[:2]) == (ENCODER_STUCK, 6)


def test_an_untracked_joint_off_its_command_is_not_stuck():
    """An arm joint wanders from its command (weak posture task; a 20 kg payload takes
    it past ``error``) while its quantised counts repeat: only tracked joints (legs,
    back) are judged by their commands; a frozen count with zero velocity still counts."""
    from atlas_drake.sensing.fault_monitor import DetectorConfig, stuck_encoders

    cycles, joints = 12, 3
    q = np.tile([0.1, 0.2, 0.3], (cycles, 1))
    q_cmd = q + 0.4  # every joint far off its command, all frozen
    v = 1e-4 * np.ones((cycles, joints))  # live velocity readings
    tracked = np.array([True, False, False])
    assert list(stuck_encoders(q, q_cmd, v, DetectorConfig(), tracked)) == [0]
    assert list(stuck_encoders(q, q_cmd, v, DetectorConfig())) == [0, 1, 2]
    v[:, 2] = 0.0  # a stuck encoder's velocity reads 0: found, tracked or not
    assert list(stuck_encoders(q, q_cmd, v, DetectorConfig(), tracked)) == [0, 2]

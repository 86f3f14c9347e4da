"""Sensor faults and latency (README "Sensor faults and latency"): the scenario's
``faults:`` entries, the instruments' readings under each fault and with latency (the
Instruments system alone: FixValue inputs, a Simulator over it), the fault detectors on
synthetic sequences, and one short walk with a stuck encoder."""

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


def test_a_fault_on_a_joint_the_model_lacks_is_one_line_exit_2(tmp_path):
    text = "faults: [{kind: encoder_stuck, time: 1.0, joint: l_leg_knee}]"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "atlas_drake.run",
            "--scenario-text",
            text,
            "--out",
            str(tmp_path / "r"),
            "--quiet",
            "--no-replay",
            "--no-plots",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip().splitlines() == [
        "error: faults[0].joint: the model has no joint 'l_leg_knee': did you mean l_leg_kny?"
    ]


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

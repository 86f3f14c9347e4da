"""TargetSmoother: closed-form critically damped filter of the approved targets."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from atlas_drake.control.smoother import TargetSmoother


@pytest.fixture
def dut(atlas):
    return TargetSmoother(
        atlas.model,
        natural_frequency=10.0,
        period=0.005,
        nq=atlas.plant.num_positions(),
        time_step=atlas.plant.time_step(),
    )


def _run(dut, atlas, target_q, duration, x=None):
    sim = Simulator(dut)
    ctx = sim.get_mutable_context()
    x = (
        np.concatenate([atlas.q_nominal, np.zeros(atlas.plant.num_velocities())])
        if x is None
        else x
    )
    dut.GetInputPort("estimated_state").FixValue(ctx, x)
    dut.GetInputPort("approved_joint_targets").FixValue(
        ctx, np.concatenate([target_q, np.zeros(30)])
    )
    sim.Initialize()
    sim.AdvanceTo(duration)
    return sim, ctx


def test_starts_at_the_measured_posture_at_rest(dut, atlas):
    q0 = atlas.q_nominal[atlas.model.q_index]
    sim, ctx = _run(dut, atlas, q0 + 0.1, 0.0)
    out = dut.GetOutputPort("desired_state").Eval(ctx)
    np.testing.assert_allclose(out[:30], q0)
    np.testing.assert_allclose(out[30:], 0.0)


def test_step_response_matches_the_ode_and_is_smooth(dut, atlas):
    q0 = atlas.q_nominal[atlas.model.q_index]
    step = 0.05
    sim, ctx = _run(dut, atlas, q0 + step, 0.0)
    w, times, values = 10.0, np.linspace(0.0, 0.6, 121), []
    for t in times:
        sim.AdvanceTo(t)
        q = dut.GetOutputPort("desired_state").Eval(ctx)
        a = dut.GetOutputPort("desired_acceleration").Eval(ctx)
        values.append((q[0] - q0[0], q[30], a[0]))
    e, v, a = np.array(values).T
    # Critically damped step response from rest, the input sampled at the first update
    # (t0 = period - dt / 4, the CONTROL phase of robot.cycle):
    # x(t) = step (1 - (1 + w tau) exp(-w tau)), tau = t - t0.
    t0 = 0.005 - 0.25 * atlas.plant.time_step()
    tau = np.maximum(times - t0, 0.0)
    expected = step * (1 - (1 + w * tau) * np.exp(-w * tau))
    np.testing.assert_allclose(e, expected, atol=1e-9)
    # (The central differences from t = 0.01 s on: the one at 0.005 s straddles t0.)
    np.testing.assert_allclose(v[2:-1], np.gradient(e, times)[2:-1], atol=2e-3)
    assert np.max(np.abs(a)) <= w * w * step + 1e-9  # peak acceleration w^2 d
    assert e[-1] == pytest.approx(step * (1 - (1 + w * tau[-1]) * np.exp(-w * tau[-1])))


def test_ramp_is_followed_with_lag_2v_over_w(dut, atlas):
    # Feed a ramp by updating the input before each period.
    q0 = atlas.q_nominal[atlas.model.q_index]
    sim, ctx = _run(dut, atlas, q0, 0.0)
    port = dut.GetInputPort("approved_joint_targets")
    speed, t = 0.1, 0.0
    while t < 2.0:
        t += 0.005
        port.FixValue(ctx, np.concatenate([q0 + speed * t, np.zeros(30)]))
        sim.AdvanceTo(t)
    q = dut.GetOutputPort("desired_state").Eval(ctx)
    lag = (q0[0] + speed * t) - q[0]
    assert lag == pytest.approx(2 * speed / 10.0 + speed * 0.005, rel=0.05)
    assert q[30] == pytest.approx(speed, rel=1e-3)


@pytest.mark.parametrize(
    "mode, solve_period", [("whole_body_qp", 0.005), ("computed_torque", None)]
)
def test_in_the_walk_the_smoother_updates_at_the_solves_instants(mode, solve_period):
    """The smoother takes the approval at the whole-body QP's own instants (its period and
    offset, so they are equal in floating point and it is applied first), also when the
    QP solves twice a planner tick; for a baseline (torques at every plant step), once a
    planner tick, a quarter plant step before it."""
    from atlas_drake.sim.controller_exams import walk_station
    from atlas_drake.sim.scenario import Scenario
    from atlas_drake.sim.station import make_simulator

    scenario = Scenario()
    scenario.gait.steps = 1
    scenario.controller.mode = mode
    if solve_period is not None:
        scenario.controller.whole_body_qp.solve_period = solve_period
        scenario.sensors.period = solve_period
    station = walk_station(scenario)
    simulator = make_simulator(station)
    smoother = station.targets.GetSubsystemByName("smoother")
    dt = station.plant.time_step()
    simulator.AdvanceTo(0.016)  # past 15 ms: a QP instant of the 5 ms cycle, not a planner one
    root = simulator.get_context()
    updated = smoother.GetMyContextFromRoot(root).get_discrete_state(0).get_value()[-1]
    if mode == "whole_body_qp":
        solved = station.controller.last_solve(station.controller.GetMyContextFromRoot(root))
        assert updated == solved["solve_time"] == pytest.approx(0.015 - 0.25 * dt)
    else:
        assert updated == pytest.approx(0.01 - 0.25 * dt, abs=1e-12)

"""The streaming controller cpg.transitions.live.LiveNetwork: real integration, real classifier."""

import numpy as np
import pytest

from cpg.analysis.classify import classify
from cpg.paper.constants import GAITS, Couplings, LayerDrive, initial_state
from cpg.transitions.live import MAX_EVENTS, LiveNetwork
from cpg.model.network import gait_params
from cpg.model.stream import Stepper
from cpg.transitions.plans import in_window, plan_for
from cpg.transitions.trace import run_transition

DT = 1e-4


def label_of(t, x, last_s=2.0):
    keep = t >= t[-1] - last_s
    return classify(t[keep], x[keep]).label


def test_idle_network_streams_like_the_stepper():
    net = LiveNetwork("trot")
    ref = Stepper("trot")
    t, x = net.advance(0.2, record_every=7)
    t_ref, x_ref = ref.advance(0.2, record_every=7)
    np.testing.assert_array_equal(t, t_ref)
    np.testing.assert_allclose(x, x_ref, rtol=0, atol=1e-13)
    assert net.status == "idle" and net.status_text() == "idle" and net.window is None
    assert net.t_s == pytest.approx(0.2)


def test_wait_executes_at_the_first_step_inside_the_window_and_reaches_the_target():
    net = LiveNetwork("walk")
    net.advance(8.1, record_every=10)
    assert net.f_x1 > 1.70  # outside [1.52, 1.70]: the command must wait
    net.command("trot")
    assert net.status == "waiting" and net.window == (1.52, 1.70)
    assert net.status_text() == "waiting for F(x1) in [1.52, 1.70]"
    t, x = net.advance(4.5, record_every=10)
    kinds = [e.kind for e in net.events]
    assert kinds == ["command", "execute"]
    t_exec = net.events[-1].t_s
    assert net.gait == "trot" and net.status == "idle"
    assert net.status_text() == f"executed at t = {t_exec:.3f} s"
    # the recording grid is not disturbed by the per-step checks
    np.testing.assert_allclose(np.diff(t), 10 * DT)
    # an independent network, stepped one step at a time, finds the same first step
    probe = LiveNetwork("walk")
    probe.advance(8.1, record_every=1000)
    predicted = probe.stepper.steps_until_window((1.52, 1.70), 10_000)  # compiled search, state kept
    steps = 0
    while not in_window(probe.f_x1, (1.52, 1.70)):
        probe.advance(DT, record_every=1000)
        steps += 1
    assert steps > 0 and predicted == steps
    assert probe.t_s == pytest.approx(t_exec, abs=1e-9)
    # and the batched runner agrees
    assert run_transition("walk", "trot", 8.1, record_every=100).execution_time_s == pytest.approx(t_exec, abs=1e-9)
    assert label_of(t, x) == "trot"
    # the clock restarted at the execution
    assert net.stepper.params.clock_origin_s[0] == pytest.approx(t_exec)


def test_power_pair_runs_its_pulse_then_takes_the_target():
    net = LiveNetwork("pronk")
    net.advance(8.0, record_every=100)
    net.command("walk")  # paper: Power Pair [2.0, 0.1, 0.1, 0.1] on neurons 1 and 3
    assert net.status == "pulse" and net.status_text() == "Power Pair pulse"
    assert net.gait == "pronk"  # source parameters stay in effect during the pulse
    net.advance(0.05)
    assert net.status == "pulse"
    t, x = net.advance(4.2, record_every=10)
    kinds = [e.kind for e in net.events]
    assert kinds == ["command", "execute", "pulse_end"]
    assert net.events[2].t_s - net.events[1].t_s == pytest.approx(0.1)
    assert net.gait == "walk" and net.hip == GAITS["walk"].hip
    assert net.stepper.params.clock_origin_s[0] == pytest.approx(net.events[2].t_s)
    assert label_of(t, x) == "walk"
    # the same schedule as the single-run runner, sample for sample
    single = run_transition("pronk", "walk", 8.0, record_every=10, duration_s=12.25)
    assert single.execution_time_s == pytest.approx(net.events[1].t_s, abs=1e-9)
    assert single.switch_time_s == pytest.approx(net.events[2].t_s, abs=1e-9)
    keep = single.t_s > 8.05 + 1e-9
    np.testing.assert_array_equal(single.t_s[keep].round(9), t.round(9))
    np.testing.assert_allclose(single.x[keep][:500], x[:500], atol=1e-8)
    assert single.outcome == "walk"


def test_literal_clock_keeps_absolute_time():
    net = LiveNetwork("walk", clock_restart=False)
    net.advance(1.0, record_every=1000)
    net.command("bound")
    assert net.gait == "bound"
    assert net.stepper.params.clock_origin_s[0] == 0.0


def test_new_command_replaces_a_pending_one_and_same_gait_is_a_noop():
    net = LiveNetwork("walk")
    net.advance(8.1, record_every=1000)
    net.command("walk")
    assert list(net.events) == [] and net.status == "idle"
    net.command("trot")
    assert net.status == "waiting"
    net.command("pace", plan_for("walk", "pace", "wait_switch", window=(0.0, 0.0)))
    assert [e.kind for e in net.events] == ["command", "cancel", "command"]
    assert net.plan.target == "pace" and net.window == (0.0, 0.0)
    # walk's F(x1) never reaches 0: the wait gives up after two cycles and stays in walk
    net.advance(0.6, record_every=1000)
    assert net.status == "idle" and net.gait == "walk" and net.events[-1].kind == "cancel"
    # at the first step past the deadline (command + two paper periods), as a step-by-step check gives
    deadline_s = net.events[-2].t_s + 2 * GAITS["walk"].paper_period_s
    assert net.events[-1].t_s == pytest.approx(deadline_s + DT, abs=1e-9)
    for _ in range(80):  # bounded event log
        net.command("trot")
        net.command("walk")
    assert len(net.events) == MAX_EVENTS


def test_set_layers_couplings_and_reset():
    net = LiveNetwork("walk")
    net.advance(0.5, record_every=1000)
    faster = LayerDrive(12.0, 40.0, 0.0, 0.0)
    net.set_layers(hip=faster)
    assert net.hip == faster and net.knee == GAITS["walk"].knee
    np.testing.assert_array_equal(net.stepper.params.rate_per_s[0, :4], 12.0)
    np.testing.assert_array_equal(net.stepper.params.rate_per_s[0, 4:], 10.0)
    net.set_couplings(Couplings(gamma=-0.3))
    w = net.stepper.params.weights[0]
    assert w[0, 4] == -0.3 and w[4, 0] == -0.1  # hip 1 -> knee 5 is gamma, knee 5 -> hip 1 is delta
    net.advance(0.1)
    net.reset("bound")
    assert net.t_s == 0.0 and net.gait == "bound" and net.status == "idle" and net.plan is None
    np.testing.assert_array_equal(net.stepper.state[0], initial_state())
    np.testing.assert_array_equal(net.stepper.params.weights, gait_params("bound", couplings=Couplings(gamma=-0.3)).weights)


def test_bad_inputs_give_one_line_errors():
    cases = [
        (lambda: LiveNetwork("gallop"), "gallop"),
        (lambda: LiveNetwork("walk", dt_s=0.01), "0.01"),
        (lambda: LiveNetwork("walk").command("gallop"), "gallop"),
        (lambda: LiveNetwork("walk").command("pace", plan_for("trot", "pace")), "walk"),
        (lambda: LiveNetwork("walk").set_layers(hip=LayerDrive(10.0, -5.0, 0.0, 0.0)), "drive = -5.0"),
        (lambda: LiveNetwork("walk").set_layers(hip="fast"), "fast"),
        (lambda: LiveNetwork("walk").advance(-1.0), "-1.0"),
        (lambda: LiveNetwork("walk").advance(float("nan")), "nan"),
        (lambda: LiveNetwork("walk").reset("gallop"), "gallop"),
        (lambda: plan_for("walk", "trot", window=(-0.1, 0.5)), "-0.1"),
    ]
    for call, word in cases:
        with pytest.raises(ValueError) as e:
            call()
        assert "\n" not in str(e.value) and word in str(e.value), str(e.value)


def test_kick_hip_moves_only_the_hip_neurons_x():
    from cpg.model.network import kick_hip

    net = LiveNetwork("walk")
    net.advance(0.5)
    before = net.stepper.state.copy()
    net.kick_hip(np.array([0.1, -0.2, 0.0, 0.05]))
    after = net.stepper.state
    assert np.allclose(after[0, 0, :4] - before[0, 0, :4], [0.1, -0.2, 0.0, 0.05], rtol=0, atol=1e-15)
    assert np.array_equal(after[0, 0, 4:], before[0, 0, 4:]) and np.array_equal(after[0, 1:], before[0, 1:])
    batch = np.repeat(before, 3, axis=0)
    kicked = kick_hip(batch, 0.1)
    assert np.array_equal(batch, np.repeat(before, 3, axis=0))  # pure: the input is not changed
    assert np.allclose(kicked[:, 0, :4], batch[:, 0, :4] + 0.1)


def test_recorded_f_x1_is_the_exact_rule_at_each_sample_and_leaves_x_unchanged():
    """advance(record_f_x1=True): x as without it, bit for bit, and a ninth column equal to
    F(x1) of the state there (Appendix C, eq. Function_neuron1; dx1/dt from the vector field),
    through a Power Pair pulse (bound -> trot) as well."""
    from cpg.paper.constants import DEFAULT_DT_S
    from cpg.transitions.plans import f_of_state

    with_f, plain, probe = LiveNetwork("bound"), LiveNetwork("bound"), LiveNetwork("bound")
    for net in (with_f, plain, probe):
        net.advance(8.0, record_every=100)
        net.command("trot")
    t, xf = with_f.advance(0.6, record_every=10, record_f_x1=True)
    _, x = plain.advance(0.6, record_every=10)
    assert xf.shape == (len(t), 9) and np.array_equal(xf[:, :8], x)
    expected = []
    for _ in range(len(t)):
        probe.advance(10 * DEFAULT_DT_S, record_every=1000)
        expected.append(f_of_state(probe.stepper.state, probe.stepper.params, probe.t_s)[0])
    mismatch = np.abs(xf[:, 8] - np.array(expected))
    assert np.mean(mismatch < 1e-12) > 0.99  # fastmath may flip the sign only where dx1/dt ~ 0
    assert with_f.status_text() == plain.status_text()


def test_restart_continues_the_papers_run_from_its_initial_state_with_the_time_running_on():
    """restart(gait, settled_s) at any time t, then d more seconds: the state of a fresh run of
    gait at settled_s + d (the MLR clock's origin moved with it), whatever ran before."""
    fresh = LiveNetwork("walk")
    fresh.advance(1.5)
    busy = LiveNetwork("bound")
    busy.advance(2.3)
    busy.restart("walk", settled_s=1.0)
    assert busy.gait == "walk" and busy.hip == GAITS["walk"].hip and busy.t_s == pytest.approx(2.3)
    busy.advance(0.5)
    np.testing.assert_allclose(busy.stepper.state, fresh.stepper.state, atol=1e-9)
    with pytest.raises(ValueError, match="settled_s"):
        busy.restart("walk", settled_s=-1.0)

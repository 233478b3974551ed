"""The simulation loop without a browser: commands reach the network, transitions, falls, export."""

from __future__ import annotations

import time
from dataclasses import asdict

import numpy as np
import pytest

from cpg.paper.constants import GAITS, PERTURBATIONS, Couplings
from app.protocol import commands as cmd
from app.protocol.settings import Settings
from app.simulation.record import from_csv



def test_commands_reach_the_network(loop):
    net = loop.sim.network
    q = loop.commands
    loop.advance_for_wall(0.2)
    t0 = loop.sim.t_s
    assert t0 == pytest.approx(0.2, abs=0.011)

    q.put(cmd.SetCouplings({**asdict(Couplings()), "gamma": -0.3}))
    q.put(cmd.SetLayers(asdict(GAITS["walk"].hip) | {"drive": 45.0}, asdict(GAITS["walk"].knee)))
    q.put(cmd.SetSpeed(2.0))
    q.put(cmd.SetMapping("fitted"))
    assert loop.apply_commands() == 4
    assert net.couplings.gamma == -0.3 and net.hip.drive == 45.0
    assert loop.clock.speed == 2.0 and loop.sim.mapping == "fitted"
    logged = list(loop.applied_log)[-4:]
    assert [name for _, _, name in logged] == ["SetCouplings", "SetLayers", "SetSpeed", "SetMapping"]

    q.put(cmd.Pause())
    loop.apply_commands()
    loop.advance_for_wall(0.1)
    assert loop.sim.t_s == pytest.approx(t0, abs=1e-9)
    q.put(cmd.Step(0.02))
    loop.apply_commands()
    loop.advance_for_wall(0.1)
    assert loop.sim.t_s == pytest.approx(t0 + 0.02, abs=1e-9)

    x_before = np.array(net.x)
    q.put(cmd.Perturb("constant"))
    loop.apply_commands()
    assert np.allclose(np.array(net.x)[:4] - x_before[:4], PERTURBATIONS.constant)
    assert np.allclose(np.array(net.x)[4:], x_before[4:])

    q.put(cmd.Play())
    q.put(cmd.Transition("pronk", "switch"))
    loop.apply_commands()
    assert net.gait == "pronk" and loop.readout.gait_command == "pronk"
    assert net.hip == GAITS["pronk"].hip  # the switch took the target's Table 4 column

    # A Wait strategy for a pair without a paper window: refused with a message, no change.
    q.put(cmd.Transition("walk", "wait_switch"))
    loop.apply_commands()
    assert net.gait == "pronk" and "window" in loop.readout.message

    q.put(cmd.Reset("trot"))
    loop.apply_commands()
    assert loop.sim.t_s == 0.0 and net.gait == "trot" and len(loop.network_rows) == 0


def test_wait_transition_marks_command_and_execution(loop):
    loop.advance_for_wall(0.25)
    for _ in range(8):
        loop.advance_for_wall(0.25)
    loop.commands.put(cmd.Transition("trot"))  # walk -> trot: Wait & Switch, F(x1) in [1.52, 1.70]
    loop.apply_commands()
    assert loop.marks.window == (1.52, 1.70)
    for _ in range(4):
        loop.advance_for_wall(0.25)
    assert loop.marks.execute_s is not None and loop.marks.execute_s >= loop.marks.command_s
    assert loop.sim.network.gait == "trot"
    rows = loop.network_rows.snapshot()
    at = np.argmin(np.abs(rows[:, 0] - loop.marks.execute_s))
    assert 1.50 <= rows[at, 9] <= 1.72  # F(x1) recorded at the execution lies in the window
    assert [k for k, _ in loop.recording.events] == ["command", "execution"]
    assert "(commanded at t = " in loop._update_readout().transition
    columns, exported = from_csv(loop.recording.export_csv(5.0))
    for kind, when in loop.recording.events:  # one mark each, in the first row at or after it
        marked = exported[exported[:, columns.index(kind)] == 1.0, 0]
        assert len(marked) == 1 and 0.0 <= marked[0] - when < 0.0021
    assert not np.isnan(exported).any()  # no neuron row before the first robot row


def test_a_waiting_transition_and_a_pulse_can_be_cancelled_from_the_page(loop):
    net = loop.sim.network
    for _ in range(4):
        loop.advance_for_wall(0.25)
    loop.commands.put(cmd.CancelTransition())
    loop.apply_commands()
    assert loop.readout.message == "no transition to cancel"
    loop.commands.put(cmd.Transition("trot", "wait_switch", window=(1.99, 2.0)))  # F(x1) hardly gets there
    loop.apply_commands()
    assert net.status == "waiting" and loop.readout.gait_command == "trot"
    loop.commands.put(cmd.CancelTransition())
    loop.apply_commands()
    assert net.status == "idle" and net.gait == "walk" and loop.readout.gait_command == "walk"
    assert loop._update_readout().transition.startswith("cancelled at t = ")
    loop.commands.put(cmd.Transition("trot", "power_pair"))  # a pulse of 0.1 s (Appendix C's T_P) starts now
    loop.apply_commands()
    assert net.status == "pulse" and loop.marks.pulse is not None
    loop.commands.put(cmd.CancelTransition())
    loop.apply_commands()
    assert net.status == "idle" and net.gait == "walk" and net.hip == GAITS["walk"].hip
    assert net.stepper.params.pulse_duration_s[0] == 0.0  # the stimulated f^h are back to walk's


def test_transition_reports_its_early_and_late_outcome_and_the_pulse_curve_reaches_the_network():
    from app.simulation.loop import SimulationLoop

    loop = SimulationLoop(Settings(gait="bound", pulse_curve="paper_text").with_gait_defaults("bound"),
                          cmd.Commands())
    try:
        net = loop.sim.network
        assert net.pulse_curve == "paper_text"  # from the settings
        loop.commands.put(cmd.SetPulseCurve("authors"))
        loop.clock.speed = 4.0
        for _ in range(4):
            loop.advance_for_wall(0.25)  # 4 s of bound
        loop.commands.put(cmd.Transition("trot"))  # bound -> trot: Wait & Power Pair
        loop.apply_commands()
        assert net.pulse_curve == "authors" and net.plan.pulse.curve == "authors"
        for _ in range(16):
            loop.advance_for_wall(0.25)
            if loop.marks.late is not None:
                break
        m = loop.marks
        assert m.switch_s == pytest.approx(net.switch_time_s) and m.switch_s > m.command_s
        assert (m.early, m.late) == ("trot", "trot")
        assert loop.sim.t_s >= m.switch_s + 10.0
        assert "at 4 s: trot, at 10 s: trot (success)" in loop._update_readout().transition
        assert Settings.from_json(loop.current_settings(Settings()).to_json()).pulse_curve == "authors"
        with pytest.raises(ValueError, match="pulse curve = 'log10': allowed are authors, paper_text"):
            cmd.SetPulseCurve("log10")
    finally:
        loop.stop()


def test_loop_survives_nonfinite_state_and_keeps_data():
    from app.simulation.loop import SimulationLoop

    loop = SimulationLoop(Settings(), cmd.Commands())
    loop.start()
    try:
        deadline = time.time() + 10
        while loop.sim.t_s < 0.5 and time.time() < deadline:
            time.sleep(0.05)
        loop.sim.network.stepper.state[0, 0, 2] = np.nan
        deadline = time.time() + 10
        while "error" not in loop.readout.message and time.time() < deadline:
            time.sleep(0.05)
        assert "error" in loop.readout.message and "robot reset" in loop.readout.message
        time.sleep(0.5)
        assert loop.alive and np.all(np.isfinite(loop.sim.network.x))
        assert loop.sim.t_s < 5.0
        header = cmd.ask(loop.commands, cmd.ExportRun(5.0)).splitlines()[0]  # what the page's button does
        assert header.startswith("t_s,x1")
        # The run that ended in the error is still there to export.
        columns, rows = from_csv(cmd.ask(loop.commands, cmd.ExportRun(5.0, previous=True)))
        assert columns[0] == "t_s" and len(rows) > 100 and rows[-1, 0] >= 0.45
        assert np.all(np.isfinite(rows[:-1, 1:9]))
    finally:
        loop.stop()
    assert not loop.alive


def test_fall_is_reported_and_reset_automatically(loop):
    for _ in range(4):
        loop.advance_for_wall(0.25)
    # Tip the trunk onto its side (roll 90 degrees): the metrics call that a fall.
    loop.sim.world.set_base_pose([0, 0, 0.15], [0.7071068, 0, 0, 0.7071068])
    loop.advance_for_wall(0.1)
    loop._check_fall()
    assert loop.readout.fallen and "the robot fell at t = " in loop.readout.message
    assert loop.sim.t_s > 1.0
    loop._fall_seen_wall -= 2.0  # a second later the option (on by default) resets the robot
    loop._check_fall()
    assert loop.sim.t_s == 0.0 and not loop.sim.fallen() and "robot was reset" in loop.readout.message
    assert loop.recording.previous_run is not None and loop.recording.previous_run[0][-1, 0] > 1.0  # still exportable


def test_export_round_trip(loop, tmp_path):
    from app.__main__ import load_settings, parse_args

    for _ in range(6):
        loop.advance_for_wall(0.25)
    columns, rows = from_csv(loop.recording.export_csv(1.0))
    assert columns[:10] == ("t_s",) + tuple(f"x{i}" for i in range(1, 9)) + ("F_x1",)
    assert "base_x_m" in columns and "foot_LH_x_m" in columns and "contact_LF" in columns
    assert 450 <= len(rows) <= 502  # 1 s at 500 Hz
    assert np.all(np.diff(rows[:, 0]) > 0)
    assert np.allclose(rows[-1, 1:9], loop.sim.network.x, atol=1e-5)

    settings = Settings(gait="bound", speed=0.5, couplings={**asdict(Couplings()), "delta": -0.2},
                            strategy="power_pair", window=[0.5, 1.0],
                            pulse={"gain_ratio": 2.0, "duration_s": 0.1, "rise_fraction": 0.1,
                                   "fall_fraction": 0.1, "neurons": [1, 2]}).with_gait_defaults("bound")
    current = loop.current_settings(settings)
    assert current.gait == "walk" and current.couplings == loop.sim.network.couplings
    path = tmp_path / "settings.json"
    path.write_text(settings.to_json())
    loaded = load_settings(parse_args(["--config", str(path)]))
    assert loaded == settings.validate()
    assert Settings.from_json(current.to_json()) == current


def test_export_span_is_validated(loop):
    with pytest.raises(ValueError, match=r"export span = 1000"):
        cmd.ExportRun(1000)
    with pytest.raises(ValueError, match=r"export span = 1000"):
        loop.recording.export_csv(1000)


def test_csv_keeps_every_sample_time_of_a_long_run():
    """500 Hz samples after 20 minutes of simulated time stay distinct in the CSV."""
    from app.simulation.record import to_csv

    t = 1200.0 + 0.002 * np.arange(10)
    rows = np.column_stack([t, np.full(10, 0.123456789)])
    columns, back = from_csv(to_csv(("t_s", "x1"), rows))
    assert columns == ("t_s", "x1") or list(columns) == ["t_s", "x1"]
    assert len(np.unique(back[:, 0])) == 10 and np.allclose(back[:, 0], t, atol=1e-6)
    assert np.allclose(back[:, 1], 0.123457, atol=1e-6)
    _, speeds = from_csv(to_csv(("t_s", "forward_speed_m_per_s"), np.array([[1.0, 1.2e-8]])))
    assert speeds[0, 1] == pytest.approx(1.2e-8)  # 6 significant digits, not 6 decimals


def test_every_command_type_has_its_handler():
    from app.simulation.handlers import apply

    handled = set(apply.registry)
    assert set(cmd.COMMAND_TYPES) <= handled, set(cmd.COMMAND_TYPES) - handled


def test_recorded_f_x1_is_the_networks_exact_value(loop):
    """The recording's F(x1) column comes from the network's vector field (no finite
    differences): at the newest row it equals LiveNetwork.f_x1 of the state there."""
    for _ in range(4):
        loop.advance_for_wall(0.25)
    t, x, f = loop.sim.neuron_trace()
    assert t[-1] == pytest.approx(loop.sim.network.t_s) and np.array_equal(x[-1], loop.sim.network.x)
    assert f[-1] == loop.sim.network.f_x1
    rows = loop.network_rows.snapshot()
    assert set(np.round(rows[:, 9], 12)) <= set(np.round(f, 12))  # decimated from the trace, not recomputed


def test_probe_log_keeps_each_commanded_transition_and_reads_back_as_a_store(loop, tmp_path):
    """A transition commanded from the page is one probe row: pair, strategy, window, F at
    command and at execution, execution time, early and late outcome, verdict; its CSV and
    its store export read back (cpg.edge.store.read_store gives the same rows)."""
    import csv
    import io

    from app.simulation.probes import ProbeLog
    from cpg.edge.store import read_store

    loop.clock.speed = 4.0
    for _ in range(3):
        loop.advance_for_wall(0.25)
    loop.commands.put(cmd.Transition("trot"))  # walk -> trot: Wait & Switch, F(x1) in [1.52, 1.70]
    loop.apply_commands()
    for _ in range(20):
        loop.advance_for_wall(0.25)
        if loop.marks.late is not None:
            break
    (row,) = loop.probes.rows()
    assert (row["source"], row["target"], row["strategy"], row["window"]) == ("walk", "trot", "wait_switch", [1.52, 1.7])
    assert 0.0 <= row["f_at_command"] <= 2.0 and row["execution_time_s"] >= row["command_time_s"]
    assert 1.52 - 0.02 <= row["f_at_execution"] <= 1.70 + 0.02  # F at the physics step nearest the execution
    assert (row["early_outcome"], row["late_outcome"], row["verdict"]) == ("trot", "trot", "success")
    assert row["couplings"]["gamma"] == -0.6 and not row["fell"]
    (back,) = list(csv.DictReader(io.StringIO(loop.probes.to_csv())))
    assert back["key"] == row["key"] and float(back["f_at_execution"]) == row["f_at_execution"]
    path = tmp_path / "probes.jsonl"
    path.write_text(loop.probes.to_store(Settings().to_json()))
    header, rows, _ = read_store(str(path))
    assert header["params"]["kind"] == "dashboard probe log" and header["params"]["settings"]["gait"] == "walk"
    assert {k: {f: v for f, v in r.items() if f != "code"} for k, r in rows.items()} == {row["key"]: row}
    small = ProbeLog(max_rows=1)
    for _ in range(2):
        small.command(loop.sim.network, loop.sim.network.plan, 1.0)
    assert [r["key"] for r in small.rows()] == ["probe-2"]  # bounded: the oldest goes


def test_paper_values_restore_the_network_state_not_only_its_parameters(loop):
    """Bound's layers with the gait still walk: the network runs a bound. Walk's parameters
    alone leave that rhythm running (on the page: bound-like for 30 s after "Reset to paper
    values"); the PaperNetwork command, which the button sends, also puts the network where the
    paper's walk from Table "initial state" stands PAPER_SETTLED_S in, and the classifier reads
    walk once its window (CLASSIFY_SPAN_S) lies after the command (3 s); the clock runs on."""
    from cpg.analysis.classify import classify
    from app.simulation.reading import CLASSIFY_SPAN_S

    def reading() -> str:
        rows = loop.network_rows.last(CLASSIFY_SPAN_S)
        return classify(rows[:, 0], rows[:, 1:5]).label

    def advance(span_s: float) -> None:  # advance_for_wall pays at most a little time per call
        end = loop.sim.t_s + span_s
        while loop.sim.t_s < end - 1e-9:
            loop.advance_for_wall(0.5)

    net = loop.sim.network
    loop.commands.put(cmd.SetLayers(GAITS["bound"].hip, GAITS["bound"].knee))
    loop.apply_commands()
    for _ in range(40):
        loop.advance_for_wall(0.5)
        if reading() == "bound":
            break
    assert reading() == "bound" and net.gait == "walk"
    loop.commands.put(cmd.SetLayers(GAITS["walk"].hip, GAITS["walk"].knee))
    loop.commands.put(cmd.SetCouplings(Couplings()))
    loop.apply_commands()
    advance(10.0)
    assert reading() != "walk"  # the parameters alone: 10 s on, still not walk
    t_before = loop.sim.t_s
    loop.commands.put(cmd.PaperNetwork("walk"))
    assert loop.apply_commands() == 1
    assert net.hip == GAITS["walk"].hip and net.knee == GAITS["walk"].knee and net.couplings == Couplings()
    assert loop.sim.t_s == pytest.approx(t_before)
    advance(CLASSIFY_SPAN_S + 0.5)
    assert reading() == "walk"
    assert "paper values" in loop.readout.message
    with pytest.raises(ValueError, match="gait"):
        cmd.PaperNetwork("gallop")

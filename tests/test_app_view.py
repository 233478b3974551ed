"""The page as the server builds it: lighting, the network cube, messages, the symmetry readout."""

from __future__ import annotations

import time

import numpy as np
import pytest

from app.protocol import commands as cmd
from app.protocol.settings import Settings



def _scene_messages(server, kind):
    """Messages of one type that a browser connecting now would receive (viser's buffer)."""
    buffer = server._websock_server.get_message_buffer()
    deadline = time.time() + 10
    found = []
    while not found and time.time() < deadline:
        found = [m for m in list(buffer.message_from_id.values()) if isinstance(m, kind)]
        time.sleep(0.02)
    return found


def test_lighting_defaults_to_fill_light_and_follows_the_settings(urdf):
    """Environment map off by default (software WebGL draws about twice as fast without it,
    docs/app-performance.md) with a hemisphere fill light; on: the map, no fill light.
    The setting survives the settings JSON and a bad value is one line."""
    import viser
    from viser import _messages

    from app.page.gui import DashboardView
    from app.server import free_port

    for environment in (False, True):
        server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
        try:
            settings = Settings(environment_light=environment)
            view = DashboardView(server, cmd.Commands(), settings, urdf)
            maps = _scene_messages(server, _messages.EnvironmentMapMessage)
            assert maps and (maps[-1].hdri_data is not None) == environment
            fills = [m for m in _scene_messages(server, _messages.HemisphereLightMessage)
                     if m.name == "/lights/fill"]
            assert len(fills) == 1 and fills[0].props.intensity > 0
            visible = [m for m in _scene_messages(server, _messages.SetSceneNodeVisibilityMessage)
                       if m.name == "/lights/fill"]
            # viser sends a visibility message only for a node added hidden
            assert bool(visible and not visible[-1].visible) == environment
            assert view.run_tab.environment.value == environment
            assert Settings.from_json(view.settings_json()).environment_light == environment
        finally:
            server.stop()
    with pytest.raises(ValueError, match="environment_light"):
        Settings(environment_light="yes").validate()


def test_network_cube_follows_the_paper_figure():
    """Fig. "8neuron"(b): hip neurons on the top face, each knee neuron under its hip
    neuron, and both rings (alpha: 1 -> 3 -> 2 -> 4, beta: 5 -> 8 -> 6 -> 7) along the
    cube's edges, never across a face."""
    from cpg.paper.constants import BOTTOM_RING, TOP_RING, VERTICAL_PAIRS
    from app.view.layout import neuron_label, neuron_positions

    size = 0.25
    pos = neuron_positions(size)
    assert np.allclose(pos[:4, 2], size) and np.allclose(pos[4:, 2], 0.0)
    for hip, knee in VERTICAL_PAIRS:
        assert np.allclose(pos[hip - 1, :2], pos[knee - 1, :2])
    assert len({tuple(p) for p in np.round(pos, 9)}) == 8  # eight distinct corners
    for ring in (TOP_RING, BOTTOM_RING):
        for a, b in zip(ring, ring[1:] + ring[:1]):
            assert np.linalg.norm(pos[a - 1] - pos[b - 1]) == pytest.approx(size), (a, b)
    assert neuron_label(1) == "1 LH" and neuron_label(7) == "7 RF"
    with pytest.raises(ValueError, match="neuron = 9: allowed are 1-8"):
        neuron_label(9)


def test_page_messages_stay_until_replaced_or_old_and_bad_choices_are_rejected(urdf):
    """A rejected input stays on the page (the loop's 4 Hz readout used to wipe it within
    0.25 s); a newer loop message replaces it; after MESSAGE_HOLD_S it clears. A strategy
    string the widget does not offer (a client can send any) is one line, not a crash.
    Edited Power Pair values survive the network's parameter changes."""
    import viser

    from app.page.gui import DashboardView
    from app.protocol.readout import MESSAGE_HOLD_S, Readout
    from app.protocol.text import literal
    from app.server import free_port

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        commands = cmd.Commands()
        view = DashboardView(server, commands, Settings(), urdf)
        view.gait_tab.strategy.value = "jump"
        view._put(lambda: view.gait.transition_command("trot"))  # what a click on "trot" does
        assert literal("Input rejected: strategy = 'jump'") in view.message.handle.content and len(commands) == 0
        view.show_readout(Readout())  # the loop's readout, no message of its own
        assert literal("strategy = 'jump'") in view.message.handle.content
        view.show_readout(Readout(message="perturbation: random at t = 1.00 s", message_s=time.perf_counter()))
        assert literal("perturbation: random") in view.message.handle.content
        old = time.perf_counter() - MESSAGE_HOLD_S - 1.0
        view.message.loop, view.message.page = (view.message.loop[0], old), (view.message.page[0], old)
        view.show_readout(Readout())
        from app.view.layout import MESSAGE_HEIGHT_PX, fixed_height

        assert view.message.handle.content == fixed_height(" ", MESSAGE_HEIGHT_PX)  # the empty line, same height

        # Edited pulse values stay while "Use edited parameters" is ticked.
        view.gait_tab.use_edited.value = True
        view.gait_tab.pulse_inputs["gain_ratio"].value = 3.3
        view.gait.fill_pair_defaults()
        assert view.gait_tab.pulse_inputs["gain_ratio"].value == 3.3
        view.gait.fill_pair_defaults(force=True)  # another pair chosen for the fields
        assert view.gait_tab.pulse_inputs["gain_ratio"].value != 3.3
    finally:
        server.stop()


def test_symmetry_readout_uses_the_papers_symbols_and_the_cards_measurement():
    """The page's H/K line in the paper's notation, from the same measurement as the Symmetry
    tab's card and `python -m cpg symmetry` (lags and waveforms): one answer on the page. The
    trot of these couplings keeps only Z2(omega^2) (its lags alone read D2(k, omega^2))."""
    import numpy as np

    from cpg.paper.constants import GAIT_SYMMETRIES
    from cpg.model.integrate import simulate
    from cpg.model.network import gait_params
    from cpg.analysis.symmetry import symmetries_from_lags
    from app.protocol.readout import Readout, symmetry_text
    from app.simulation.reading import classify_into

    run = simulate(gait_params("trot"), 12.0, record_every=20)
    tail = run.t_s > run.t_s[-1] - 2.5
    r = Readout()
    classify_into(r, np.column_stack([run.t_s[tail], run.x[tail, 0, :]]))
    assert r.reading == "trot" and r.measured is not None and r.phases is not None
    assert r.symmetry == symmetry_text(r.measured) == "H = Z₂(ω²), K = 1, H/K = Z₂(ω²)"
    assert symmetries_from_lags(GAIT_SYMMETRIES["trot"].lags).H_name == "D2(k, omega^2)"
    assert symmetry_text(None) == "-"


def test_lags_are_printed_in_zero_to_one_cycles():
    """Bound's lags measured as 0.998, 0.501, 0.499 read "0.00, 0.50, 0.50" (issue 12)."""
    from app.protocol.readout import Readout, lag_text, readout_markdown

    assert [lag_text(v) for v in (0.998, 0.501, 0.499, 1.0, -0.001, 0.25)] == ["0.00", "0.50", "0.50", "0.00", "0.00", "0.25"]
    assert "(lags 0.00, 0.50, 0.50;" in readout_markdown(Readout(lags=(0.998, 0.501, 0.499)))


def test_f_plot_marks_events_and_draws_the_pulse_shape():
    """Command, execution, perturbation and reflex-switch marks at their samples, at the plot's top; the
    pulse's shape from the marks' pulse and execution time; nothing outside the window."""
    from app.view.plots import F_TOP, MARK_COLOURS, mark_series, pulse_series
    from app.protocol.readout import Marks
    from cpg.transitions.plans import plan_for

    t = np.arange(0.0, 2.0, 0.002).astype(np.float32)
    marks = mark_series(t, [("command", 0.5), ("execution", 0.71), ("perturbation", 1.2), ("reflex", 1.5),
                            ("command", 9.0)])
    kinds = tuple(MARK_COLOURS)
    assert [np.flatnonzero(m).tolist() for m in marks] == [[250], [355], [600], [750]]
    assert all(m.max() == F_TOP for m in marks) and kinds == ("command", "execution", "perturbation", "reflex")
    pulse = plan_for("bound", "trot").pulse
    shape = pulse_series(t, Marks(command_s=0.5, execute_s=0.7, pulse=pulse))
    inside = (t >= 0.7) & (t < 0.7 + pulse.duration_s)
    assert shape[~inside].max() == 0.0 and abs(shape[inside].max() - F_TOP) < 1e-6
    assert not pulse_series(t, Marks(command_s=0.5, execute_s=None, pulse=pulse)).any()


def test_a_message_ages_only_while_the_run_plays(server):
    """A loop message given while paused (a perturbation) outlives its hold in wall time until
    the run has played that long; one given while playing clears after its hold."""
    from app.page.messages import MessageLine
    from app.protocol.text import literal

    line = MessageLine(server.gui.add_markdown(" "), hold_s=0.4)
    given_s = time.perf_counter()  # the readout repeats the loop's message with this time
    line.show("perturbation: random at t = 1.00 s", given_s, playing=False)
    time.sleep(0.8)
    line.show("perturbation: random at t = 1.00 s", given_s, playing=False)
    assert literal("perturbation: random") in line.handle.content  # 0.8 s paused: not aged
    line.show("perturbation: random at t = 1.00 s", given_s, playing=True)
    assert literal("perturbation: random") in line.handle.content
    time.sleep(0.6)
    line.show("perturbation: random at t = 1.00 s", given_s, playing=True)
    assert literal("perturbation") not in line.handle.content  # 0.6 s of playing: gone
    line.say("Input rejected: speed")
    time.sleep(0.6)
    line.show(playing=True)
    assert literal("Input rejected") not in line.handle.content

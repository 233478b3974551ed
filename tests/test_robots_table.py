"""Table 6 runner: trials started from a snapshot of the settled source gait (real PyBullet)."""

import math

import numpy as np
import pytest

from conftest import require

require("robots.engine.pybullet")

from robots.experiments.trials import TrialChecks, table_tasks, trials_from_snapshot  # noqa: E402
from robots.experiments.runs import RunSpec, run  # noqa: E402
from robots.sim.simulation import Go1Simulation  # noqa: E402


def test_trial_from_snapshot_is_bit_identical_to_a_run_from_zero():
    # Snapshot at 2 s (Table 6 uses 10 s); trials out of time order and of two targets,
    # so each restore must undo the trial before it.
    # 2 + 2/30 s lies between physics steps: the command goes to the next step (2.067 s).
    jobs = [("pace", 2.45), ("walk", 2.2), ("pace", 2.0 + 2 / 30)]
    checks = TrialChecks("fitted", after_s=0.5, late_after_s=1.0)
    got = trials_from_snapshot("trot", jobs, checks, settle_at_s=2.0, keep_samples=True)
    for (target, command_time_s), (result, samples) in zip(jobs, got):
        ref, ref_samples = run(RunSpec(mapping="fitted", source="trot", target=target, command_time_s=command_time_s,
                                       duration_s=None, after_s=0.5, late_after_s=1.0), keep_samples=True)
        assert result.summary == ref.summary, (target, command_time_s)
        assert result.final_gait == ref.final_gait and result.success == ref.success
        assert (result.early_gait, result.late_gait, result.verdict) == (ref.early_gait, ref.late_gait, ref.verdict)
        assert result.switch_time_s == ref.switch_time_s and result.switch_time_s >= command_time_s
        assert result.events == ref.events and any(e["kind"] == "execute" for e in ref.events)
        assert ref.events[0]["kind"] == "command"
        assert ref.events[0]["t_s"] == pytest.approx(math.ceil(command_time_s * 1000 - 1e-6) / 1000)
        assert samples.keys() == ref_samples.keys()
        for name in samples:
            assert np.array_equal(samples[name], ref_samples[name]), name
        assert samples["t_s"][-1] == pytest.approx(ref.switch_time_s + 1.0, abs=0.01)  # runs to the late check


def test_snapshot_restore_repeats_the_same_future():
    # PyBullet restoreState is exact in this state (linear bound); it is not in every one
    # (robots.experiments.trials.SNAPSHOT_METHODS), which is why the table forks instead.
    with Go1Simulation("bound", "linear") as sim:
        sim.advance(0.6)
        snap = sim.snapshot()
        sim.advance(0.4)
        first = (sim.state(), sim.metrics.forward_speed, sim.neuron_trace()[1])
        sim.restore(snap)
        assert sim.t_s == pytest.approx(0.6) and sim.network.t_s == pytest.approx(0.6)
        assert len(sim.metrics.t) == 61
        sim.advance(0.1)
        sim.advance(0.3)
        second = (sim.state(), sim.metrics.forward_speed, sim.neuron_trace()[1])
        assert np.array_equal(first[0].base_position_m, second[0].base_position_m)
        assert first[0].joint_angles_rad == second[0].joint_angles_rad
        assert np.array_equal(first[1], second[1]) and np.array_equal(first[2], second[2])
        sim.drop(snap)
        other = Go1Simulation("trot")
        with pytest.raises(ValueError, match="another simulation"):
            other.restore(snap)
        other.close()


def test_table_tasks_cover_every_trial_once_in_balanced_chunks():
    pairs = [("bound", "trot"), ("bound", "walk"), ("walk", "pace")]
    times = 10.0 + np.arange(30) / 30
    checks = TrialChecks("fitted", pulse_curve="paper_text")
    tasks = table_tasks(pairs, times, checks, chunk_trials=25)
    jobs = [(task.source, t, c) for task in tasks for t, c in task.jobs]
    assert sorted(jobs) == sorted((s, t, float(c)) for s, t in pairs for c in times)
    sizes = [len(task.jobs) for task in tasks]
    assert max(sizes) <= 25 and max(sizes) - min(sizes) <= 5
    assert {task.source for task in tasks} == {"bound", "walk"}
    assert all({t for t, _ in task.jobs} == {"trot", "walk"} for task in tasks if task.source == "bound")
    assert all(task.checks is checks for task in tasks)
    keys = [k for task in tasks for k in task.keys]
    assert len(set(keys)) == len(keys) == len(jobs) and all(task.forks for task in tasks)


def test_snapshot_needs_command_times_after_it_and_a_known_method():
    with pytest.raises(ValueError, match="command time 1.5 s: must be >= the snapshot time 2.0 s"):
        trials_from_snapshot("trot", [("pace", 1.5)], TrialChecks("linear"), settle_at_s=2.0)
    with pytest.raises(ValueError, match="snapshot method 'copy'"):
        trials_from_snapshot("trot", [("pace", 2.5)], TrialChecks("linear"), settle_at_s=2.0, method="copy")
    with pytest.raises(ValueError, match="late check 3.0 s: must be finite and > the early check 4.0 s"):
        TrialChecks("linear", late_after_s=3.0)
    with pytest.raises(ValueError, match="pulse curve 'text'"):
        TrialChecks("linear", pulse_curve="text")

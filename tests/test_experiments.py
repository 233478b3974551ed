"""cpg.sweeps.experiments: the perturbation test and the gamma sweep of the paper."""

import numpy as np
import pytest

from cpg.paper.constants import GAMMA_SWEEP_CLAIM
from cpg.sweeps.experiments import gamma_sweep, perturbation_test


def test_perturbation_test_on_bound_keeps_phase_relations_and_is_seeded():
    run = perturbation_test(["bound"], seed=3, end_s=19.0)
    r = run.results[0]
    assert r.before.label == "bound" and r.after.label == "bound" and r.kept
    # Seeded: the same seed repeats the run; another seed differs after the random kick at 12 s.
    again = perturbation_test(["bound"], seed=3, end_s=19.0)
    np.testing.assert_array_equal(run.x, again.x)
    other = perturbation_test(["bound"], seed=4, end_s=19.0)
    after = run.t_s > 12.0
    assert np.abs(run.x[after] - other.x[after]).max() > 1e-3
    jump = np.abs(np.diff(run.x[:, 0, :4], axis=0)).max()
    assert jump >= 0.09  # the 0.1 kick at 11 s shows as a step in the samples
    with pytest.raises(ValueError, match="end"):
        perturbation_test(["bound"], end_s=14.0)


def test_gamma_sweep_reproduces_phase_relation_claims():
    """Fig. "phase relation": stable walk at gamma = -0.6, none at -0.01 and -0.53."""
    gammas = [-0.01, -0.1, -0.53, -0.6]
    sweep = gamma_sweep(gammas, duration_s=20.0, analyse_s=5.0)
    stable = dict(zip(gammas, sweep.stable))
    shift = dict(zip(gammas, sweep.shift_5))
    for g in GAMMA_SWEEP_CLAIM.unstable_gammas:
        assert not stable[g], (g, sweep.to_dict())
    assert stable[-0.6] and stable[-0.1]
    lo, hi = GAMMA_SWEEP_CLAIM.stable_phase_range
    assert lo - 0.03 <= shift[-0.6] <= hi and lo <= shift[-0.1] <= hi + 0.03
    np.testing.assert_allclose(sweep.shift_5, (1.0 - sweep.lag_5_behind_1) % 1.0)
    assert sweep.hip_label[3] == "walk"
    with pytest.raises(ValueError, match="gamma"):
        gamma_sweep([-3.0])


def test_gamma_sweep_in_chunks_equals_one_batch_bit_for_bit():
    # the tasks of cpg gamma-sweep (cpg.sweeps.experiments.GammaChunk): trials are independent
    from cpg.sweeps.experiments import gamma_sweep, gamma_tasks, sweep_from_rows

    gammas = [0.0, -0.2, -0.45, -0.6, -0.8, -1.0]
    whole = gamma_sweep(gammas, duration_s=6.0, analyse_s=3.0)
    tasks = gamma_tasks(gammas, chunk=4, duration_s=6.0, analyse_s=3.0)
    assert [len(t.keys) for t in tasks] == [4, 2]
    parts = sweep_from_rows([r for t in tasks for r in t.run()])
    for name in ("gammas", "lag_5_behind_1", "shift_5", "stable", "period_s"):
        assert np.array_equal(getattr(parts, name), getattr(whole, name), equal_nan=True), name
    assert parts.hip_label == whole.hip_label and parts.settings == whole.settings


def test_perturbation_seeds_run_as_tasks_give_the_rows_of_the_test_and_survive_the_store(tmp_path, capsys):
    """`cpg perturb`: one task a seed through the executor; rows equal perturbation_test's, the
    store redraws the same summary, and the summary counts what the rows say."""
    from cpg.edge.cli import main
    from cpg.sweeps.experiments import perturbation_summary, perturbation_tasks
    from cpg.edge.store import read_store

    tasks = perturbation_tasks([3, 4], ["bound", "pace"], end_s=18.0)
    assert [t.keys for t in tasks] == [("perturb|3|bound", "perturb|3|pace"), ("perturb|4|bound", "perturb|4|pace")]
    direct = perturbation_test(["bound", "pace"], seed=4, end_s=18.0)
    rows = tasks[1].run()
    assert [r["lags_after"] for r in rows] == [r.to_dict()["lags_after"] for r in direct.results]
    store = tmp_path / "p.jsonl"
    argv = ["perturb", "--seeds", "3,4", "--gaits", "bound", "pace", "--end", "18", "--workers", "2",
            "--store", str(store)]
    assert main(argv) == 0
    ran = capsys.readouterr().out
    _, by_key, _ = read_store(str(store))
    stored = list(by_key.values())
    assert sorted(by_key) == sorted(k for t in tasks for k in t.keys)
    assert main(["perturb", "--from-store", str(store)]) == 0
    assert capsys.readouterr().out == ran
    summary = perturbation_summary([r for t in tasks for r in t.run()])
    assert summary["bound"]["seeds"] == 2 and summary["bound"]["kept"] == sum(
        r["kept"] for r in stored if r["gait"] == "bound")
    assert f"{summary['pace']['kept']:>4}/2" in ran

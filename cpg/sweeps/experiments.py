"""The paper's two network experiments: perturbations (Fig. "5gaits and perturbations"(f))
and the hip-knee phase against gamma (Fig. "phase relation")."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..analysis.classify import GaitReading, circular_difference, classify_batch
from ..paper.constants import (
    DEFAULT_DT_S,
    GAIT_NAMES,
    GAITS,
    PERTURBATIONS,
    Couplings,
    PerturbationSchedule,
    check_gait,
    initial_state,
)
from ..model.integrate import Progress, check_dt, integrate, integrate_steps, pack_params
from ..model.network import coupling_weights, gait_params, kick_hip, layer_params, stack_params


# ---------------------------------------------------------------------------
# Perturbations, Fig. "5gaits and perturbations"(f)


@dataclass
class PerturbationResult:
    gait: str
    before: GaitReading
    after: GaitReading
    kept: bool
    """Same label before and after, and every lag within ``lag_tolerance`` cycle."""
    lag_change: float
    """Largest circular change of a lag (neurons 2-4 behind 1), cycles."""

    def to_dict(self) -> dict:
        return {
            "gait": self.gait, "before": self.before.label, "after": self.after.label,
            "lags_before": list(self.before.lags), "lags_after": list(self.after.lags),
            "kept": self.kept, "lag_change": self.lag_change,
        }


@dataclass
class PerturbationRun:
    results: list[PerturbationResult]
    t_s: np.ndarray
    x: np.ndarray
    """x of every trial, shape (m, n_gaits, 8), sampled every record_every steps."""
    settings: dict


def check_perturbation_settings(end_s: float, noise_interval_s: float, dt_s: float = DEFAULT_DT_S,
                                schedule: PerturbationSchedule = PERTURBATIONS, analyse_s: float = 3.0) -> float:
    """The run's settings checked (ValueError, one line naming the value and its range); returns dt."""
    dt = check_dt(dt_s)
    last_noise_end = max([schedule.random_time_s] + [e for _, e, _ in schedule.noise])
    if not (math.isfinite(end_s) and end_s >= last_noise_end + analyse_s):
        raise ValueError(f"end = {end_s!r} s: must be >= {last_noise_end + analyse_s} s")
    if not (math.isfinite(noise_interval_s) and noise_interval_s >= dt):
        raise ValueError(f"noise interval = {noise_interval_s!r} s: allowed range is [dt = {dt:g} s, inf)")
    return dt


def perturbation_test(
    gaits: Sequence[str] = GAIT_NAMES,
    seed: int = 0,
    end_s: float = 25.0,
    noise_interval_s: float = 0.01,
    dt_s: float = DEFAULT_DT_S,
    schedule: PerturbationSchedule = PERTURBATIONS,
    analyse_s: float = 3.0,
    lag_tolerance: float = 0.05,
    record_every: int = 10,
) -> PerturbationRun:
    """Fig. "5gaits and perturbations"(f): perturb the hip neurons of each gait, compare rhythms.

    How a perturbation enters (the paper does not say; chosen and documented here):
    every perturbation is an instantaneous kick added to x1..x4 (the hip neurons' x).
    The constant 0.1 is added to all four at 11 s; the random one is one uniform draw
    in [-0.08, 0.08] per neuron at 12 s; each noise is a fresh uniform draw per neuron
    every ``noise_interval_s`` inside its interval (13-14 s, 14-15 s). Draws come from
    ``numpy.random.default_rng(seed)``. The rhythm is read over the ``analyse_s``
    before the first perturbation and over the last ``analyse_s`` of the run.
    """
    gaits = [check_gait(g) for g in gaits]
    dt = check_perturbation_settings(end_s, noise_interval_s, dt_s, schedule, analyse_s)
    rng = np.random.default_rng(seed)
    params = stack_params([gait_params(g) for g in gaits])
    args = pack_params(params)
    n = len(gaits)
    state = np.repeat(initial_state()[None], n, axis=0)
    step = [0]
    times, xs = [np.zeros(1)], [state[None, :, 0, :].copy()]

    def run_to(t_s: float) -> None:
        nonlocal state
        k = int(round(t_s / dt)) - step[0]
        if k <= 0:
            return
        state, steps, rec = integrate_steps(state, params, dt, step[0], k, record_every, kernel_args=args)
        if rec.shape[0]:
            times.append(dt * steps)
            xs.append(rec)
        step[0] += k

    run_to(schedule.constant_time_s)
    state = kick_hip(state, schedule.constant)
    run_to(schedule.random_time_s)
    state = kick_hip(state, rng.uniform(-schedule.random_amplitude, schedule.random_amplitude, (n, 4)))
    for start_s, stop_s, amplitude in schedule.noise:
        run_to(start_s)
        n_kicks = int(round((stop_s - start_s) / noise_interval_s))
        for j in range(n_kicks):
            state = kick_hip(state, rng.uniform(-amplitude, amplitude, (n, 4)))
            run_to(start_s + (j + 1) * noise_interval_s)
    run_to(end_s)
    t = np.concatenate(times)
    x = np.concatenate(xs, axis=0)
    first = schedule.constant_time_s
    sel_before = (t >= first - analyse_s) & (t < first)
    sel_after = t >= t[-1] - analyse_s
    before = classify_batch(t[sel_before], x[sel_before])
    after = classify_batch(t[sel_after], x[sel_after])
    results = []
    for g, b, a in zip(gaits, before, after):
        change = float(np.max(np.abs(circular_difference(a.lags, b.lags))))
        kept = bool(a.label == b.label and math.isfinite(change) and change <= lag_tolerance)
        results.append(PerturbationResult(g, b, a, kept, change))
    settings = {"seed": seed, "end_s": end_s, "noise_interval_s": noise_interval_s, "dt_s": dt,
                "analyse_s": analyse_s, "lag_tolerance": lag_tolerance}
    return PerturbationRun(results, t, x, settings)


# ---------------------------------------------------------------------------
# Gamma sweep, Fig. "phase relation"


@dataclass
class GammaSweep:
    gammas: np.ndarray
    lag_5_behind_1: np.ndarray
    """Phase lag of neuron 5's upward mid-level crossing behind neuron 1's, cycles in [0, 1)."""
    shift_5: np.ndarray
    """phi with x5(t) = x1(t + phi), cycles: Table "subgroup"'s convention, = (1 - lag) mod 1."""
    stable: np.ndarray
    """Neurons 1 and 5 (and the hip layer) on a stable 1:1 limit cycle (classifier's test)."""
    hip_label: list[str]
    period_s: np.ndarray
    settings: dict

    def to_dict(self) -> dict:
        return {
            "settings": self.settings,
            "rows": [
                {"gamma": float(g), "lag_5_behind_1": float(l), "shift_5": float(s),
                 "stable": bool(st), "hip_label": h, "period_s": float(p)}
                for g, l, s, st, h, p in zip(self.gammas, self.lag_5_behind_1, self.shift_5,
                                             self.stable, self.hip_label, self.period_s)
            ],
        }


def gamma_sweep(
    gammas: Sequence[float] | None = None,
    duration_s: float = 20.0,
    analyse_s: float = 5.0,
    dt_s: float = DEFAULT_DT_S,
    gait: str = "walk",
    record_every: int = 10,
    progress: Progress | None = None,
) -> GammaSweep:
    """Fig. "phase relation": sweep gamma (hip-to-knee coupling) with one gait's settings.

    One batched integrate call with per-trial weights. The hip-knee phase is read with the
    classifier's definition (upward mid-level crossings, circular mean) by treating
    neurons (1, 5, 3, 7) as the four columns; the limit cycle counts as stable when that
    reading and the hip layer's are both stable (period, swing and lags within 5 %).
    """
    if gammas is None:
        gammas = np.round(np.linspace(0.0, -1.0, 101), 4)
    g = np.asarray(gammas, float)
    if g.ndim != 1 or g.size == 0 or not np.all(np.isfinite(g)):
        raise ValueError(f"gammas: need a non-empty 1-D array of finite values, got shape {g.shape}")
    dt = check_dt(dt_s)
    if not (math.isfinite(duration_s) and duration_s > analyse_s > 0):
        raise ValueError(f"duration = {duration_s!r} s, analyse = {analyse_s!r} s: need duration > analyse > 0")
    weights = np.stack([coupling_weights(Couplings(gamma=float(v))) for v in g])  # validates range
    spec = GAITS[check_gait(gait)]
    params = layer_params(spec.hip, spec.knee, g.size, couplings=weights)
    n_steps = int(round(duration_s / dt))
    skip = int(round((duration_s - analyse_s) / dt))
    skip -= skip % record_every
    args = pack_params(params)
    state = np.repeat(initial_state()[None], g.size, axis=0)
    chunk = max(1, int(round(1.0 / dt)))  # report progress every simulated second
    done = 0
    while done < skip:
        k = min(chunk, skip - done)
        state, _ = integrate(state, params, done * dt, dt, k, 0, kernel_args=args)
        done += k
        if progress is not None:
            progress(done, n_steps)
    state, rec = integrate(state, params, skip * dt, dt, n_steps - skip, record_every, kernel_args=args)
    if progress is not None:
        progress(n_steps, n_steps)
    t = dt * (skip + record_every * np.arange(1, rec.shape[0] + 1))
    pair = classify_batch(t, rec[:, :, [0, 4, 2, 6]])
    hip = classify_batch(t, rec)
    lag = np.array([r.lags[0] for r in pair])
    stable = np.array([r.stable and h.stable for r, h in zip(pair, hip)])
    return GammaSweep(
        gammas=g, lag_5_behind_1=lag, shift_5=(1.0 - lag) % 1.0, stable=stable,
        hip_label=[h.label for h in hip], period_s=np.array([r.period_s for r in pair]),
        settings={"gait": gait, "duration_s": duration_s, "analyse_s": analyse_s, "dt_s": dt},
    )


@dataclass(frozen=True)
class GammaChunk:
    """A task (cpg.sweeps.tasks): some gamma values of a sweep. The trials of :func:`gamma_sweep` are
    independent, so a chunk's rows equal those of the whole sweep bit for bit (tests/test_experiments.py)."""

    gammas: tuple[float, ...]
    duration_s: float = 20.0
    analyse_s: float = 5.0
    dt_s: float = DEFAULT_DT_S
    gait: str = "walk"
    forks = False

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(f"gamma|{g!r}" for g in self.gammas)

    def run(self) -> list[dict]:
        sweep = gamma_sweep(np.array(self.gammas), self.duration_s, self.analyse_s, self.dt_s, self.gait)
        return [{"key": k, **sweep.settings, **row} for k, row in zip(self.keys, sweep.to_dict()["rows"])]


def gamma_tasks(gammas: Sequence[float], chunk: int = 10, **settings) -> list[GammaChunk]:
    g = [float(v) for v in gammas]
    return [GammaChunk(tuple(g[k:k + chunk]), **settings) for k in range(0, len(g), chunk)]


def sweep_from_rows(rows: list[dict]) -> GammaSweep:
    """The sweep from its rows (:meth:`GammaChunk.run`, or a store)."""
    def col(name, dtype=float):
        return np.array([math.nan if r[name] is None else r[name] for r in rows], dtype)

    settings = {k: rows[0][k] for k in ("gait", "duration_s", "analyse_s", "dt_s")} if rows else {}
    return GammaSweep(gammas=col("gamma"), lag_5_behind_1=col("lag_5_behind_1"), shift_5=col("shift_5"),
                      stable=col("stable", bool), hip_label=[r["hip_label"] for r in rows],
                      period_s=col("period_s"), settings=settings)


@dataclass(frozen=True)
class PerturbationSeed:
    """A task (cpg.sweeps.tasks): the perturbation test of Fig. "5gaits and perturbations"(f) with one
    seed, all its gaits in one batch (their draws share the seed's generator, so a row depends on
    the seed and on the gaits of the task, both kept in the row)."""

    seed: int
    gaits: tuple[str, ...] = tuple(GAIT_NAMES)
    end_s: float = 25.0
    noise_interval_s: float = 0.01
    dt_s: float = DEFAULT_DT_S
    forks = False

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(f"perturb|{self.seed}|{g}" for g in self.gaits)

    def run(self) -> list[dict]:
        run = perturbation_test(self.gaits, self.seed, self.end_s, self.noise_interval_s, self.dt_s)
        return [{"key": k, **run.settings, "gaits": list(self.gaits), **r.to_dict()}
                for k, r in zip(self.keys, run.results)]


def perturbation_tasks(seeds: Sequence[int], gaits: Sequence[str] = GAIT_NAMES, **settings) -> list[PerturbationSeed]:
    gaits = tuple(check_gait(g) for g in gaits)
    return [PerturbationSeed(int(s), gaits, **settings) for s in seeds]


def perturbation_summary(rows: list[dict]) -> dict[str, dict]:
    """Per gait: seeds run, the fraction that kept the rhythm, the largest and the median lag change."""
    out: dict[str, dict] = {}
    for gait in dict.fromkeys(r["gait"] for r in rows):
        mine = [r for r in rows if r["gait"] == gait]
        change = np.array([math.nan if r["lag_change"] is None else r["lag_change"] for r in mine])
        finite = change[np.isfinite(change)]
        out[gait] = {"seeds": len(mine), "kept": sum(bool(r["kept"]) for r in mine),
                     "kept_fraction": sum(bool(r["kept"]) for r in mine) / len(mine),
                     "lag_change_median": float(np.median(finite)) if finite.size else None,
                     "lag_change_max": float(finite.max()) if finite.size else None,
                     "after_labels": sorted({r["after"] for r in mine})}
    return out

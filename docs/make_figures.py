"""Make every PNG in docs/figures/ from the library's own functions.

    python docs/make_figures.py [--out docs/figures] [--table table.json] [--quick]

Figures (paper's figure in brackets):

* gaits.png -- the five gaits' signals and hip-knee phase portraits [Fig. "5gaits and perturbations" (a)-(e)]
* perturbations.png -- the perturbation test [Fig. "5gaits and perturbations" (f)]
* outcome_maps.png -- outcome against command time and F(x1) for transitions with difficulties
  [Fig. "difficulties-in-transitions" (e)-(h)]
* gamma_sweep.png -- hip-knee phase against gamma, walk settings [Fig. "phase relation" (a)]
* power_pair_curve.png -- f^h during a Power Pair pulse, [2.2, 0.2, 0.1, 0.1] [Fig. "driving signals"]
* success_tables.png -- the three 5x5 success tables, if ``--table`` names the JSON of ``cpg table``
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cpg.paper import (  # noqa: E402
    GAIT_NAMES,
    GAITS,
    GAMMA_SWEEP_CLAIM,
    PERTURBATIONS,
)
from cpg.paper import (  # noqa: E402
    LATE_CHECK_S,
    PAPER_TRANSITIONS,
)
from cpg.model import simulate  # noqa: E402
from cpg.model import gait_params  # noqa: E402
from cpg.model import curve_code, pulse_drive  # noqa: E402
from cpg.sweeps import gamma_sweep, perturbation_test  # noqa: E402
from cpg.model import stack_params  # noqa: E402
from cpg.sweeps import MapGrid, outcome_map  # noqa: E402
from cpg.transitions import plan_for  # noqa: E402
from cpg.transitions import TransitionRun  # noqa: E402

HIP_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red")


def fig_gaits(out: str) -> None:
    params = stack_params([gait_params(g) for g in GAIT_NAMES])
    run = simulate(params, 10.0, 1e-4, record_every=10)
    fig, axes = plt.subplots(5, 2, figsize=(11, 11), gridspec_kw={"width_ratios": [3, 1]})
    sel = run.t_s >= 9.0
    t = run.t_s[sel]
    for k, gait in enumerate(GAIT_NAMES):
        ax, ph = axes[k]
        x = run.x[sel, k, :]
        for i in range(4):
            ax.plot(t, x[:, i], color=HIP_COLORS[i], lw=1.2, label=f"x{i + 1}")
            ax.plot(t, x[:, i + 4], color=HIP_COLORS[i], lw=0.8, ls="--", label=f"x{i + 5}")
        ax.set_ylabel(gait)
        ax.set_xlim(t[0], t[-1])
        for i in range(4):
            ph.plot(x[:, i], x[:, i + 4], color=HIP_COLORS[i], lw=0.8)
        ph.set_xlabel("hip x_i") if k == 4 else None
        ph.set_ylabel("knee x_{i+4}")
    axes[0, 0].legend(ncol=8, fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("t (s), after 9 s from Table 'initial state'")
    fig.suptitle("Five gaits: hip neurons 1-4 (solid) and knee neurons 5-8 (dashed); right: hip-knee phase portraits")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "gaits.png"), dpi=110)
    plt.close(fig)


def fig_perturbations(out: str) -> dict:
    run = perturbation_test(seed=0)
    sel = (run.t_s >= 10.0) & (run.t_s <= 18.0)
    fig, axes = plt.subplots(5, 1, figsize=(11, 10), sharex=True)
    for k, res in enumerate(run.results):
        ax = axes[k]
        for i in range(4):
            ax.plot(run.t_s[sel], run.x[sel, k, i], color=HIP_COLORS[i], lw=0.8, label=f"x{i + 1}")
        ax.axvline(PERTURBATIONS.constant_time_s, color="k", ls=":")
        ax.axvline(PERTURBATIONS.random_time_s, color="k", ls=":")
        for a, b, _ in PERTURBATIONS.noise:
            ax.axvspan(a, b, color="0.9")
        ax.set_ylabel(res.gait)
        ax.set_title(f"{res.gait}: before {res.before.label}, after {res.after.label} "
                     f"({'kept' if res.kept else 'changed'})", fontsize=9, loc="left")
    axes[0].legend(ncol=4, fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t (s): +0.1 at 11 s, U(+-0.08) at 12 s, noise U(+-0.008) 13-14 s, U(+-0.005) 14-15 s (every 10 ms)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "perturbations.png"), dpi=110)
    plt.close(fig)
    return {r.gait: r.to_dict() for r in run.results}


MAPS = (
    ("walk", "trot", "switch", "(e) walk->trot, Switch"),
    ("bound", "walk", "power_pair", "(f) bound->walk, Power Pair"),
    ("bound", "pace", "power_pair", "(g) bound->pace, Power Pair"),
    ("pronk", "trot", "power_pair", "(h) pronk->trot, Power Pair"),
)


def _label_colors(labels):
    order = list(GAIT_NAMES) + ["unstable", "no rhythm"]
    others = sorted({lab for lab in labels if lab not in order})
    palette = plt.get_cmap("tab10").colors + plt.get_cmap("Dark2").colors
    names = [lab for lab in order + others if lab in set(labels)]
    return {lab: palette[i % len(palette)] for i, lab in enumerate(names)}


def fig_outcome_maps(out: str, n: int) -> dict:
    fig, axes = plt.subplots(2, len(MAPS), figsize=(16, 7))
    found = {}
    for col, (s, t, strategy, title) in enumerate(MAPS):
        paper = PAPER_TRANSITIONS[(s, t)]
        m = outcome_map(plan_for(s, t, strategy, pulse=paper.pulse), MapGrid(n),
                        TransitionRun(late_after_s=LATE_CHECK_S))
        colors = _label_colors(m.outcome)
        ivs = m.intervals()
        late_rate = float(m.late_success.mean())
        found[f"{s}->{t}"] = {"strategy": strategy, "success_rate": m.success_rate, "late_success_rate": late_rate,
                              "counts": m.counts(), "late_counts": m.counts(late=True),
                              "intervals": [iv.to_dict() for iv in ivs], "paper_window": paper.window}
        y = np.array([list(colors).index(o) for o in m.outcome])
        for lab, c in colors.items():
            sel = np.array([o == lab for o in m.outcome])
            axes[0, col].scatter(m.command_times_s[sel], y[sel], s=6, color=c, label=lab)
            axes[1, col].scatter(m.f_at_command[sel], y[sel], s=6, color=c)
        for ax in axes[:, col]:
            ax.set_yticks(range(len(colors)))
            ax.set_yticklabels(list(colors), fontsize=7)
        if paper.window:
            axes[1, col].axvspan(*paper.window, color="tab:green", alpha=0.15, label="paper window")
        for iv in ivs[:3]:
            if iv.wraps:
                axes[1, col].axvspan(iv.low, 2.0, color="k", alpha=0.08)
                axes[1, col].axvspan(0.0, iv.high, color="k", alpha=0.08)
            else:
                axes[1, col].axvspan(iv.low, iv.high, color="k", alpha=0.08)
        axes[0, col].set_title(f"{title}: {100 * m.success_rate:.0f}% {t} at 4 s, {100 * late_rate:.0f}% at 10 s",
                               fontsize=9)
        axes[0, col].set_xlabel("command time (s)")
        axes[1, col].set_xlabel("F(x1) at command; green paper, grey found", fontsize=8)
        axes[1, col].set_xlim(0, 2)
    fig.suptitle(f"Outcome 4 s after the switch (colours; the late 10 s rate in the titles), {n} command times over "
                 f">= 4 cycles after 10 s of the source gait; authors' Power Pair edges")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "outcome_maps.png"), dpi=110)
    plt.close(fig)
    return found


def perturbation_seeds(n_seeds: int) -> dict:
    """How often each gait keeps its phase relations, over seeds and two noise sampling intervals."""
    out = {}
    for interval in (0.01, 0.001):
        kept = {g: 0 for g in GAIT_NAMES}
        after = {g: {} for g in GAIT_NAMES}
        for seed in range(n_seeds):
            for r in perturbation_test(seed=seed, noise_interval_s=interval).results:
                kept[r.gait] += int(r.kept)
                after[r.gait][r.after.label] = after[r.gait].get(r.after.label, 0) + 1
        out[f"noise every {interval:g} s"] = {"n_seeds": n_seeds, "kept": kept, "after": after}
    return out


def fig_gamma(out: str, n: int) -> dict:
    lo, hi = GAMMA_SWEEP_CLAIM.gamma_range
    sweep = gamma_sweep(np.round(np.linspace(lo, hi, n), 4), duration_s=20.0)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    st = sweep.stable
    ax.axhspan(*GAMMA_SWEEP_CLAIM.stable_phase_range, color="tab:green", alpha=0.12, label="paper: 0.25-0.62 where stable")
    ax.plot(sweep.gammas[st], sweep.shift_5[st], "o", ms=4, color="tab:blue", label="measured, stable limit cycle")
    ax.plot(sweep.gammas[~st], sweep.shift_5[~st], "x", ms=6, color="tab:red", label="measured, not stable")
    for g in GAMMA_SWEEP_CLAIM.unstable_gammas:
        ax.axvline(g, color="tab:red", ls=":", lw=1)
    ax.set_xlabel("gamma (hip-to-knee coupling), walk settings; dotted: paper's unstable -0.01, -0.53")
    ax.set_ylabel("phi, x5(t) = x1(t + phi T) (cycles)")
    ax.set_ylim(0, 1)
    ax.invert_xaxis()
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "gamma_sweep.png"), dpi=110)
    plt.close(fig)
    return sweep.to_dict()


def fig_pulse(out: str) -> None:
    """Fig. "driving signals": f^h of the stimulated neurons with both edge curves, for the
    paper's example (bound->walk) and for bound->trot, whose outcome depends on the edges."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
    for ax, pair in zip(axes, (("bound", "walk"), ("bound", "trot"))):
        p = PAPER_TRANSITIONS[pair].pulse
        start, end = GAITS[pair[0]].hip.drive, GAITS[pair[1]].hip.drive
        tau = np.linspace(-0.05, p.duration_s + 0.05, 2001)
        inside = (tau >= 0) & (tau < p.duration_s)
        for curve, colour in (("authors", "tab:blue"), ("paper_text", "tab:orange")):
            f = pulse_drive(np.clip(tau, 0, None), p.duration_s, p.rise_fraction, p.fall_fraction,
                            start, p.gain_ratio * start, end, curve_code(curve))
            f = np.where(inside, f, np.where(tau < 0, start, end))
            ax.plot(tau, f, color=colour, label=curve)
        ax.axhline(p.gain_ratio * start, color="0.6", ls=":", lw=1)
        ax.set_xlabel("time from execution (s)")
        ax.set_ylabel("f^h of stimulated neurons " + ", ".join(map(str, p.neurons)))
        ax.set_title(f"{pair[0]}->{pair[1]} [R_P, T_P, eta_R, eta_F] = "
                     f"[{p.gain_ratio}, {p.duration_s}, {p.rise_fraction}, {p.fall_fraction}]", fontsize=9)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "power_pair_curve.png"), dpi=110)
    plt.close(fig)


def fig_tables(out: str, table_json: str) -> None:
    """The three 5x5 tables, early (4 s) in the top row and late (10 s) below."""
    with open(table_json) as fh:
        data = json.load(fh)
    rows = [("early", data["matrices"])]
    if "late_matrices" in data:
        rows.append(("late", data["late_matrices"]))
    titles = {"paper": "(a) paper's strategy and windows", "switch": "(b) plain Switch",
              "found": "(c) paper's strategy, windows found"}
    st = data["settings"]
    when = {"early": f"{st['after_s']:g} s", "late": f"{st.get('late_after_s', float('nan')):g} s"}
    n_cols = len(rows[0][1])
    fig, axes = plt.subplots(len(rows), n_cols, figsize=(5 * n_cols, 4.5 * len(rows)), squeeze=False)
    for r, (kind, mats) in enumerate(rows):
        for ax, (variant, m) in zip(axes[r], mats.items()):
            arr = np.array([[np.nan if v is None else v for v in row] for row in m], float)
            ax.imshow(arr, vmin=0, vmax=1, cmap="RdYlGn")
            for i in range(5):
                for j in range(5):
                    if not np.isnan(arr[i, j]):
                        ax.text(j, i, f"{100 * arr[i, j]:.0f}", ha="center", va="center", fontsize=9)
            ax.set_xticks(range(5), GAIT_NAMES)
            ax.set_yticks(range(5), GAIT_NAMES)
            ax.set_xlabel("to")
            ax.set_ylabel("from")
            ax.set_title(f"{titles.get(variant, variant)}, {kind} ({when[kind]})", fontsize=10)
    fig.suptitle(f"Success rate (%) of the 20 transitions, {st['n_trials']} command times each, Power Pair edges "
                 f"{st.get('pulse_curve', '?')} (paper: 100% with its strategies)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "success_tables.png"), dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="Make the figures of docs/reproduction.md")
    parser.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
    parser.add_argument("--table", help="JSON written by `python -m cpg table --json`")
    parser.add_argument("--quick", action="store_true", help="fewer command times and gammas")
    parser.add_argument("--numbers", help="write the measured numbers behind the figures to this JSON file")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    numbers = {}
    fig_gaits(args.out)
    fig_pulse(args.out)
    numbers["perturbations"] = fig_perturbations(args.out)
    numbers["perturbation_seeds"] = perturbation_seeds(3 if args.quick else 10)
    numbers["gamma_sweep"] = fig_gamma(args.out, 21 if args.quick else 101)
    numbers["outcome_maps"] = fig_outcome_maps(args.out, 100 if args.quick else 500)
    if args.table:
        fig_tables(args.out, args.table)
    if args.numbers:
        with open(args.numbers, "w") as fh:
            json.dump(numbers, fh, indent=1, default=lambda v: None if v != v else float(v))
    print(f"figures written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

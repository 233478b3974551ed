"""Markdown tables for docs/robots-reproduction.md, section "Issue 13", measured here.

    python docs/measure_feedback.py phases     # the network: hip-knee phase and hip pattern, forward and backward
    python docs/measure_feedback.py torques    # the reflex's window mean by part of the slope, trot and walk

``phases``: each gait's MLR settings with the forward and the backward couplings
(cpg.paper.constants.NETWORK_SETTINGS), 40 s from Table "initial state", read over 35-40 s with the
classifier: the lag of neuron 5 behind neuron 1 (the hip-knee phase, as the gamma sweep reads
it) and the hip layer's lags and label.

``torques``: the fitted trot and walk on the slope terrain with heading hold and the reflex
reading but never switching (both of its gaits the one running), 24 s and 45 s; the window mean
of the summed thigh torques by part of the slope (the base's x), over samples whose whole
window lies on that part: median and 5th-95th percentiles.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from cpg.analysis import classify  # noqa: E402
from cpg.paper import GAIT_NAMES, NETWORK_SETTINGS  # noqa: E402
from cpg.model import simulate  # noqa: E402
from cpg.model import gait_params  # noqa: E402


def phases() -> None:
    print("| gait | setting | lag of 5 behind 1 (cycles) | hip lags of 2, 3, 4 behind 1 | hip label | period (s) |")
    print("|---|---|---|---|---|---|")
    for gait in GAIT_NAMES:
        for name, couplings in NETWORK_SETTINGS.items():
            trace = simulate(gait_params(gait, 1, couplings), 40.0, record_every=10)
            keep = trace.t_s >= 35.0
            t, x = trace.t_s[keep], trace.x[keep][:, 0]
            pair, hip = classify(t, x[:, [0, 4, 2, 6]]), classify(t, x)
            lags = ", ".join(f"{v:.2f}" for v in hip.lags)
            print(f"| {gait} | {name} | {pair.lags[0]:.3f} | {lags} | {hip.label} | {hip.period_s:.3f} |")


def torques() -> None:
    from robots.experiments import Guidance, GuidedLoop, make_simulation
    from robots.features import MEASURED_REFLEX, REFLEX_SAMPLE_HZ, SlopeReflex
    from robots.model import SLOPE

    window_s = MEASURED_REFLEX.window_samples / REFLEX_SAMPLE_HZ
    print(f"slope {SLOPE.angle_deg:g} deg, parts {SLOPE.parts_m}; window {window_s:g} s")
    print("| gait | part | samples | median (N m) | 5th-95th percentile |")
    print("|---|---|---|---|---|")
    for gait, duration_s in (("trot", 24.0), ("walk", 45.0)):
        guidance = Guidance(terrain="slope", hold_heading=True)
        sim = make_simulation(gait, "fitted", guidance)
        loop = GuidedLoop(sim, guidance)
        reflex = SlopeReflex(MEASURED_REFLEX, flat_gait=gait, slope_gait=gait)  # reads, never switches
        reflex.attach(sim)
        while sim.t_s < duration_s - 1e-9 and not sim.fallen():
            loop.advance(0.05)
            reflex.update(sim)
        history = reflex.signal_history()
        t, x = sim.metrics.t, sim.metrics.array("base_x_m")
        sim.close()
        ts, mean = history["t_s"], history["mean_torque_nm"]
        part_now = np.array([SLOPE.part_at(v) for v in np.interp(ts, t, x)])
        part_before = np.array([SLOPE.part_at(v) for v in np.interp(ts - window_s, t, x)])
        first_flat = np.array([v < SLOPE.start_m for v in np.interp(ts, t, x)])
        for part in ("flat before", "up", "plateau", "down", "flat after"):
            name = "flat" if part.startswith("flat") else part
            use = (part_now == name) & (part_before == name) & np.isfinite(mean)
            if part.startswith("flat"):
                use &= first_flat if part == "flat before" else ~first_flat
            if use.sum() < 10:
                continue
            lo, mid, hi = np.percentile(mean[use], [5, 50, 95])
            print(f"| {gait} | {part} | {use.sum()} | {mid:.2f} | {lo:.2f}-{hi:.2f} |")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("what", choices=("phases", "torques"))
    args = ap.parse_args()
    phases() if args.what == "phases" else torques()


if __name__ == "__main__":
    main()

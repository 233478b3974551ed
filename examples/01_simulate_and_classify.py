"""Simulate each of the five gaits from the paper's initial state and classify its rhythm.

    python examples/01_simulate_and_classify.py [--duration 12]
"""

import argparse

from cpg.analysis import classify
from cpg.paper import GAIT_NAMES, GAITS
from cpg.model import simulate
from cpg.model import gait_params

parser = argparse.ArgumentParser()
parser.add_argument("--duration", type=float, default=12.0, help="simulated seconds per gait")
args = parser.parse_args()

for gait in GAIT_NAMES:
    run = simulate(gait_params(gait), args.duration, record_every=10)  # Table "gait parameter"
    last = run.t_s >= run.t_s[-1] - 2.0  # read the rhythm over the last two seconds
    reading = classify(run.t_s[last], run.x[last, 0, :])
    print(f"{gait:6} period {reading.period_s:.4f} s (paper {GAITS[gait].paper_period_s} s), "
          f"lags of neurons 2-4 {tuple(round(v, 3) for v in reading.lags)}, label {reading.label}")

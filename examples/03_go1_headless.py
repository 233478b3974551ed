"""The Go1 in PyBullet (no window) trotting with the eight neurons, then asked to pace.

    python examples/03_go1_headless.py [--duration 12]
"""

import argparse

from robots.experiments import RunSpec, run

parser = argparse.ArgumentParser()
parser.add_argument("--duration", type=float, default=12.0)
args = parser.parse_args()

result, _ = run(RunSpec(gait="trot", mapping="fitted", duration_s=args.duration))
s = result.summary
print(f"trot: {s['mean_speed_m_per_s']:.2f} m/s forward, fell: {s['fallen']}, network reads {result.final_gait}")

# duration None: the run goes on until the late check, 10 s after the pace parameters take effect
result, _ = run(RunSpec(mapping="fitted", source="trot", target="pace", command_time_s=args.duration / 2, duration_s=None))
print(f"trot -> pace: switch at {result.switch_time_s:.3f} s, early {result.early_gait}, "
      f"late {result.late_gait}, verdict {result.verdict}")

"""One transition, bound -> trot, commanded at the same moment with each of the four strategies.

    python examples/02_transition_strategies.py [--command-time 10.0]

The paper's strategy for this pair is Wait & Power Pair (Appendix C). Switch and Wait & Switch
leave the network in bound: only the Power Pair's pulse moves it out of that attractor.
"""

import argparse

from cpg.paper import PAPER_TRANSITIONS, STRATEGIES
from cpg.transitions import plan_for
from cpg.transitions import TransitionRun
from cpg.transitions import run_transition

parser = argparse.ArgumentParser()
parser.add_argument("--command-time", type=float, default=10.0)
parser.add_argument("--pulse-curve", choices=("authors", "paper_text"), default="authors")
args = parser.parse_args()

for strategy in STRATEGIES.values():
    paper_window = PAPER_TRANSITIONS[("bound", "trot")].window  # Appendix C: F(x1) in [0.58, 1.375]
    window = paper_window if strategy.waits else None
    plan = plan_for("bound", "trot", strategy.name, window=window, pulse_curve=args.pulse_curve)
    result = run_transition("bound", "trot", args.command_time, plan=plan, run=TransitionRun(late_after_s=10.0))
    print(f"{strategy.label:18} executed at {result.execution_time_s:.4f} s "
          f"(F(x1) = {result.f_at_execution:.3f}); 4 s after: {result.early_outcome}, "
          f"10 s after: {result.late_outcome} -> {result.verdict}")

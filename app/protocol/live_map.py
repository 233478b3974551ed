"""Any thread: the live map's request and progress, values handed from the worker's client
(app.simulation.intervals, on its own thread) to the simulation thread, the publisher thread
(app.view.strip_plot) and the page (app.page.gait_controls), each replaced whole, never changed."""

from __future__ import annotations

from dataclasses import dataclass

from cpg.paper import DEFAULT_DT_S, Couplings, PowerPairPulse
from cpg.sweeps import FInterval, OutcomeMap
from cpg.transitions import SourceStart


@dataclass(frozen=True)
class MapRequest:
    """What the map is computed for: a snapshot of the live network and the pair in force."""

    start: SourceStart
    source: str
    target: str
    strategy: str
    """The plan's strategy; the map runs it without its wait."""
    window: tuple[float, float] | None
    pulse: PowerPairPulse | None
    pulse_curve: str
    couplings: Couplings
    hip_drive: float
    """f^h of neuron 1 in force (with the couplings: what the page says it computed for)."""
    params_hash: str = ""
    """app.simulation.probes.params_hash of the network's parameters: the probes run with these."""
    dt_s: float = DEFAULT_DT_S
    """The live network's RK4 step (``start.step`` counts it): the exact stages run with it."""

    def describe(self) -> str:
        c = self.couplings
        return (f"{self.source} -> {self.target}, {self.strategy}, f^h {self.hip_drive:g}, alpha {c.alpha:g}, "
                f"beta {c.beta:g}, gamma {c.gamma:g}, delta {c.delta:g}, pulse edges {self.pulse_curve}"
                + (f", parameters #{self.params_hash}" if self.params_hash else ""))


@dataclass(frozen=True)
class MapProgress:
    """Where the computation stands: ``done`` of ``total`` command times at the live step;
    ``outcome_map`` is the map shown (the finished one with the most command times, at equal
    counts the exact one), computed with the step ``map_dt_s``."""

    request: MapRequest
    done: int
    total: int
    outcome_map: OutcomeMap | None = None
    intervals: tuple[FInterval, ...] = ()
    best: FInterval | None = None
    error: str = ""
    finished: bool = False
    wall_s: float = 0.0
    """Wall time since the request started running."""
    map_dt_s: float = DEFAULT_DT_S

    @property
    def preview(self) -> bool:
        """The map shown is the quick preview (another step than the live network's)."""
        return self.outcome_map is not None and self.map_dt_s != self.request.dt_s

    def text(self) -> str:
        if self.error:
            return f"successful intervals: failed ({self.error})"
        found = ", ".join(f"[{iv.low:.2f}, {iv.high:.2f}]" for iv in self.intervals) or "none"
        shown = (f" (shown: a preview of {self.outcome_map.n_trials} commands at dt {self.map_dt_s * 1000:g} ms)"
                 if self.preview else "")
        return (f"successful intervals: {self.done} of {self.total} commands{shown}; found {found} "
                f"(for {self.request.describe()})")



def predicted_outcome(progress: MapProgress | None, f_x1: float) -> str | None:
    """The map's outcome for a command executed at F(x1) = f_x1 (cpg.sweeps.outcome_maps.OutcomeMap.outcome_at;
    None without a map)."""
    if progress is None or progress.outcome_map is None:
        return None
    return progress.outcome_map.outcome_at(f_x1)

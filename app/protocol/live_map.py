"""Any thread: the live map's request and progress, values handed from the worker's client
(app.simulation.intervals, on its own thread) to the simulation thread, the publisher thread
(app.view.strip_plot) and the page (app.page.gait_controls), each replaced whole, never changed."""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass

from cpg.edge import json_ready
from cpg.paper import DEFAULT_DT_S, STRATEGIES, Couplings, LayerDrive, PowerPairPulse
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
    """:func:`params_hash` of the network's parameters (app.simulation.probes.network_settings): the probes run with these."""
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


HASH_HEX_DIGITS = 12


def params_hash(settings: dict) -> str:
    """A short key of a network's parameters (app.simulation.probes.network_settings, or
    :func:`parameters_in_force`): sha256 of its canonical JSON. Probe rows, the live map's request
    and the page's settings with equal hashes ran with equal network parameters."""
    text = json.dumps(json_ready(settings), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:HASH_HEX_DIGITS]


def parameters_in_force(hip: LayerDrive, knee: LayerDrive, couplings: Couplings, pulse_curve: str) -> dict:
    """The network parameters a probe row keeps (app.simulation.probes.network_settings), from
    values (a readout's): the MLR layers, the couplings and the pulse edges."""
    return {"hip": asdict(hip), "knee": asdict(knee), "couplings": asdict(couplings),
            "network_pulse_curve": pulse_curve}


def found_interval(progress: MapProgress | None, source: str, target: str, strategy: str,
                   pulse: PowerPairPulse | None, parameters_hash: str) -> tuple[FInterval | None, str]:
    """The best interval of the live map's shown map (a finished stage, or the preview until the
    first stage at the live step is done: MapProgress.outcome_map) if it was computed for the pair
    ``source`` -> ``target``, the strategy ``strategy`` (the one its map runs: the strategy without
    its wait), the Power Pair ``pulse`` and the network parameters of ``parameters_hash``
    (:func:`params_hash`), which the page has in force now; else None and why (issue 26, defect 3:
    a stale map of another pair gave its interval)."""
    if progress is None:
        return None, "no live map for the pair in force yet"
    r = progress.request
    if progress.error:
        return None, f"the live map failed ({progress.error})"
    kind = STRATEGIES.get(strategy)
    mine = STRATEGIES.get(r.strategy)
    if kind is None or mine is None:
        return None, f"no live map for strategy {strategy!r}"
    wanted = f"{source} -> {target}, {kind.label}"
    computed = f"{r.source} -> {r.target}, {mine.label}"
    if (r.source, r.target) != (source, target) or mine.without_wait != kind.without_wait:
        return None, f"the live map is for {computed}, not {wanted} (set now); its map comes once the run is idle"
    if kind.pulses and r.pulse != pulse:
        return None, f"the live map of {wanted} was computed for another Power Pair pulse"
    if r.params_hash != parameters_hash:
        return None, (f"the live map of {wanted} was computed for other network parameters "
                      f"(#{r.params_hash}, now #{parameters_hash})")
    m = progress.outcome_map
    if m is None:
        return None, f"the live map of {wanted} is computing ({progress.done} of {progress.total} command times)"
    shown = (f"its preview of {m.n_trials} command times at dt {progress.map_dt_s * 1000:g} ms"
             if progress.preview else f"its map of {m.n_trials} command times")
    if progress.best is None:
        return None, f"the live map of {wanted}: {shown} has no successful interval"
    return progress.best, (f"the live map of {wanted}: {shown} found "
                           f"[{progress.best.low:.2f}, {progress.best.high:.2f}]")

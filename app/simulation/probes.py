"""Simulation thread (writes; any thread reads, under its lock): the probe log (issue 11): every transition commanded from the page or by the slope reflex
(issue 13), one row each, kept on the server (a reload or a second page sees the same log),
bounded, exported as CSV and as a trial store (cpg.edge.store's format, so the batch tools read it back)."""

from __future__ import annotations

import collections
import csv
import io
import json
import threading
import time
from dataclasses import asdict

from cpg.transitions import LiveNetwork
from cpg.paper import TransitionPlan
from cpg.transitions import verdict
from cpg.edge import json_ready, store_text

from ..protocol.live_map import HASH_HEX_DIGITS, params_hash, parameters_in_force  # noqa: F401 (re-exported)

MAX_PROBES = 500
ORIGINS = ("page", "reflex")
"""Who commanded a transition: the page's buttons or the slope reflex (app.simulation.features, issue 13)."""
PROBE_COLUMNS = (
    "key", "origin", "wall_time", "command_time_s", "source", "target", "strategy", "pulse", "pulse_curve", "window",
    "f_at_command", "execution_time_s", "f_at_execution", "early_outcome", "late_outcome", "verdict", "fell",
    "params_hash", "hip", "knee", "couplings", "network_pulse_curve",
)
"""A row's fields; pulse, window, hip, knee and couplings are JSON in the CSV."""


def network_settings(network: LiveNetwork) -> dict:
    """The parameters of ``network`` (cpg.transitions.live.LiveNetwork) a probe row keeps: the MLR layers
    (eq. driving signals), the couplings (Table "network parameter") and the pulse edges
    (app.protocol.live_map.parameters_in_force, the page's one definition)."""
    return parameters_in_force(network.hip, network.knee, network.couplings, network.pulse_curve)


PAGE_ROWS = 200
"""Rows the page gets (the table shows the last app.protocol.readout.SHOWN_ROWS, the strip plot all of its pair)."""


class ProbeLog:
    """Rows by key, oldest first; written by the physics thread, read by any."""

    def __init__(self, max_rows: int = MAX_PROBES):
        self.max_rows = int(max_rows)
        self._rows: collections.OrderedDict[str, dict] = collections.OrderedDict()
        self._lock = threading.Lock()
        self._count = 0

    def command(self, network: LiveNetwork, plan: TransitionPlan, f_at_command: float, origin: str = "page",
                command_time_s: float | None = None) -> str:
        """A transition commanded on ``network`` (cpg.transitions.live.LiveNetwork) with ``plan`` by ``origin``
        (ORIGINS) at ``command_time_s`` (None: now): its row."""
        if origin not in ORIGINS:
            raise ValueError(f"probe origin {origin!r}: allowed are {', '.join(ORIGINS)}")
        settings = network_settings(network)
        with self._lock:
            self._count += 1
            key = f"probe-{self._count}"
            pulse = None if plan.pulse is None else {**asdict(plan.pulse), "neurons": list(plan.pulse.neurons)}
            self._rows[key] = json_ready({
                "key": key, "origin": origin, "wall_time": time.strftime("%Y-%m-%d %H:%M:%S"),
                "command_time_s": network.t_s if command_time_s is None else command_time_s,
                "source": plan.source, "target": plan.target, "strategy": plan.strategy, "pulse": pulse,
                "pulse_curve": None if plan.pulse is None else plan.pulse.curve,
                "window": None if plan.window is None else list(plan.window), "f_at_command": f_at_command,
                "execution_time_s": None, "f_at_execution": None, "early_outcome": None, "late_outcome": None,
                "verdict": None, "fell": False, "params_hash": params_hash(settings), **settings,
            })
            while len(self._rows) > self.max_rows:
                self._rows.popitem(last=False)
            return key

    def update(self, key: str | None, **fields) -> None:
        """Fill in what is known now (execution, outcomes, a fall); the verdict once late is in."""
        with self._lock:
            row = self._rows.get(key) if key is not None else None
            if row is None:
                return
            row.update(json_ready(fields))
            if row["late_outcome"] is not None:
                row["verdict"] = verdict(row["early_outcome"], row["late_outcome"], row["target"])

    def rows(self) -> list[dict]:
        with self._lock:
            return [dict(r) for r in self._rows.values()]

    def last(self, n: int = PAGE_ROWS) -> tuple[dict, ...]:
        with self._lock:
            return tuple(dict(r) for r in list(self._rows.values())[-n:])

    def to_csv(self) -> str:
        out = io.StringIO()
        writer = csv.writer(out)
        writer.writerow(PROBE_COLUMNS)
        for row in self.rows():
            writer.writerow([json.dumps(row[c]) if isinstance(row[c], (dict, list)) else ("" if row[c] is None else row[c])
                             for c in PROBE_COLUMNS])
        return out.getvalue()

    def to_store(self, settings_json: str) -> str:
        """The log as a trial store; its parameters are the page's settings when exported."""
        return store_text({"kind": "dashboard probe log", "settings": json.loads(settings_json)}, self.rows())

"""Publisher thread (built on the main thread): the strip plot beside F(x1) (issue 11): the live map's outcome against F(x1) at the command,
one row per outcome, coloured by outcome (as Fig. "difficulties-in-transitions" (e)-(h)); the
current F(x1) as a vertical line moving along it; each probe of the log (app.simulation.probes) for the
map's pair and parameters as a ringed dot, green where it came out as the map predicted. A
point of a study store loaded on the page (app.page.study_view) is drawn in the live map's place.

uPlot in viser takes one shared x array: each series has a value at every x, and a point of
another series sits off the plot (``OFF``), where uPlot clips it. Points-only series have a
transparent line; the legend is a markdown line below (a transparent series has no swatch).
"""

from __future__ import annotations

import time

import numpy as np
import viser

from cpg.paper import GAIT_NAMES, check_covers
from cpg.analysis import NO_RHYTHM, UNSTABLE
from cpg.sweeps import OutcomeMap
from cpg.transitions import SETTLING

from ..protocol.commands import ShowStudy
from ..protocol.live_map import MapProgress, predicted_outcome
from ..protocol.text import literal

INVALID = "invalid rhythm"
SETTLING_ROW = "settling"
"""The row of a branch unstable at the early check and the target at the late one."""
ROWS = (*GAIT_NAMES, INVALID, SETTLING_ROW, UNSTABLE, NO_RHYTHM)
"""The strip's rows, top to bottom: the classifier's labels at the early check, partitions such
as "(123)(4)" together as the paper's "invalid rhythm"; a branch unstable early and the target
at the late check on a row of its own (the paper's "unstable transition process", Fig.
"difficulties-in-transitions" (f))."""
ROW_COLOURS = check_covers({"walk": "#1f77b4", "trot": "#2ca02c", "pace": "#ff7f0e", "bound": "#9467bd",
                            "pronk": "#8c564b", INVALID: "#d62728", SETTLING_ROW: "#17becf", UNSTABLE: "#7f7f7f",
                            NO_RHYTHM: "#bcbd22"}, ROWS, "strip plot colours")
PROBE_COLOURS = {"as predicted": "#00a050", "not as predicted": "#e0007a"}
NOW_COLOUR = "#333333"
OFF = -10.0
"""y of a point that is not there (below the plot's fixed y range)."""
TOP = 20.0
"""y of the current-F line's top end (above the range)."""
F_RANGE = (0.0, 2.0)
"""F(x1) lies in [0, 2] (eq. Function_neuron1)."""
MIN_PUSH_S = 0.2
"""The strip is pushed at most 5 times a second when only the current F(x1) moved."""


def row_of(label: str | None) -> int | None:
    """The strip row (0 at the top) of a classifier label; None for no label (pending, no data)."""
    if label is None:
        return None
    if label.startswith("("):
        return ROWS.index(INVALID)
    return ROWS.index(label) if label in ROWS else None


def _y(row: int) -> float:
    return float(len(ROWS) - 1 - row)


def pair_probes(rows, progress: MapProgress | None) -> list[dict]:
    """The probe rows (app.simulation.probes) the map speaks for: its pair, strategy and parameters."""
    if progress is None:
        return []
    r = progress.request
    return [p for p in rows if (p["source"], p["target"], p["strategy"]) == (r.source, r.target, r.strategy)
            and p.get("params_hash") == r.params_hash]


def probe_points(rows, progress: MapProgress | None) -> list[tuple[float, int, bool]]:
    """(F, strip row, as predicted) of each probe with an early outcome: F at the execution
    (where the switch or pulse began: the map's F for a strategy without a wait); a settling
    probe on the settling row, as the map's branches."""
    out = []
    for p in pair_probes(rows, progress):
        f = p["f_at_execution"] if p["f_at_execution"] is not None else p["f_at_command"]
        row = ROWS.index(SETTLING_ROW) if p.get("verdict") == SETTLING else row_of(p["early_outcome"])
        if f is None or row is None:
            continue
        out.append((float(f), row, predicted_outcome(progress, float(f)) == p["early_outcome"]))
    return out


def strip_data(m: OutcomeMap | None, points, f_now: float) -> tuple[np.ndarray, ...]:
    """x (F), then one y per series of :func:`strip_series`: the map ``m``'s trials on their rows,
    the probe ``points`` (two kinds), the line at F now."""
    f_map = np.asarray(m.f_at_command, float) if m is not None else np.zeros(0)
    labels = list(m.outcome) if m is not None else []
    settling = [v == SETTLING for v in m.verdicts] if m is not None else []
    rows = [ROWS.index(SETTLING_ROW) if late_ok else row_of(lab) for lab, late_ok in zip(labels, settling)]
    keep = [k for k in range(f_map.size) if np.isfinite(f_map[k]) and rows[k] is not None]
    now = float(np.clip(f_now, *F_RANGE)) if np.isfinite(f_now) else None
    xs = ([now] * 3 if now is not None else []) + [float(f_map[k]) for k in keep] + [p[0] for p in points]
    n_now = 3 if now is not None else 0
    series = np.full((len(ROWS) + 3, len(xs)), OFF)
    if n_now:
        series[-1, :3] = (OFF, TOP, OFF)  # a vertical line at F now
    for j, k in enumerate(keep):
        series[rows[k], n_now + j] = _y(rows[k])
    for j, (_, row, agreed) in enumerate(points):
        series[len(ROWS) + (0 if agreed else 1), n_now + len(keep) + j] = _y(row)
    x = np.asarray(xs, float)
    order = np.argsort(x, kind="stable")
    if x.size < 2:  # uPlot needs two points: both off the plot
        return (np.array(F_RANGE, np.float32),) + tuple(np.full(2, OFF, np.float32) for _ in range(len(ROWS) + 3))
    return (x[order].astype(np.float32),) + tuple(s[order].astype(np.float32) for s in series)


def _points(label: str, colour: str, size: float, ring: str | None = None) -> dict:
    return {"label": label, "stroke": "rgba(0,0,0,0)", "width": 1,
            "points": {"show": True, "size": size, "fill": colour, "stroke": ring or colour, "width": 2 if ring else 1}}


def strip_series() -> tuple[dict, ...]:
    return ({"label": "F(x1) at the command"},
            *(_points(row, ROW_COLOURS[row], 5) for row in ROWS),
            *(_points(f"probe, {kind}", colour, 11, "#000000") for kind, colour in PROBE_COLOURS.items()),
            {"label": "F(x1) now", "stroke": NOW_COLOUR, "width": 1.5, "points": {"show": False}})


def legend_markdown(progress: MapProgress | None) -> str:
    """The colours, and how many of the map's trials read each label (the exact labels)."""
    swatches = " ".join(f'<span style="color:{ROW_COLOURS[r]}">●</span> {r}' for r in ROWS)
    probes = " ".join(f'<span style="color:{c}">⬤</span> probe {k}' for k, c in PROBE_COLOURS.items())
    m = progress.outcome_map if progress is not None else None
    if m is None:
        return f"<small>{swatches} {probes} │ now: F(x1) line<br>no map yet</small>"
    r = progress.request
    counts = ", ".join(f"{label} {n}" for label, n in m.counts().items())
    late = "" if m.late_outcome is None else (
        f"; {m.late_after_s:g} s after: " + ", ".join(f"{label} {n}" for label, n in m.counts(late=True).items())
        + f" ({SETTLING_ROW}: unstable at {m.after_s:g} s, the target at {m.late_after_s:g} s)")
    return (f"<small>{swatches} {probes} │ now: F(x1) line<br>map of {r.source} → {r.target}, {r.strategy}, "
            f"parameters #{r.params_hash}, {m.n_trials} commands, outcome {m.after_s:g} s after the switch: "
            f"{counts}{late}</small>")


def study_legend(study: ShowStudy) -> str:
    """The colours, and what the strip and the F(x1) plot's band show: a point of the study store
    loaded on the page (its pair and grid point, literally: they come from the file)."""
    swatches = " ".join(f'<span style="color:{ROW_COLOURS[r]}">●</span> {r}' for r in ROWS)
    p = study.point
    m = p.outcome_map
    counts = ", ".join(f"{literal(label)} {n}" for label, n in m.counts().items())
    band = "none" if p.best is None else f"[{p.best.low:.3f}, {p.best.high:.3f}]"
    return (f"<small>{swatches} │ now: F(x1) line<br>map of the loaded study {literal(study.name)}: "
            f"{p.pair[0]} → {p.pair[1]} at {literal(p.label)}, {m.n_trials} commands, outcome {m.after_s:g} s after "
            f"the target takes effect: {counts}; the blue band on the F(x1) plot is this study's best interval "
            f"{band}</small>")


KEPT_MAPS = 8
"""Finished maps the strip keeps, by pair, strategy and parameters: after a probe the network
runs the target, the live map is of another pair, and the probe's own map still shows."""


def map_key(request) -> tuple:
    return request.source, request.target, request.strategy, request.params_hash


def probe_key(row: dict) -> tuple:
    return row["source"], row["target"], row["strategy"], row.get("params_hash")


class StripPlot:
    """The uPlot handle and its legend, added to the current GUI container."""

    def __init__(self, gui: viser.GuiApi):
        self.plot = gui.add_uplot(
            strip_data(None, [], float("nan")), strip_series(),
            scales={"x": {"time": False, "auto": False, "range": F_RANGE},
                    "y": {"auto": False, "range": (-0.6, len(ROWS) - 0.4)}},
            axes=({}, {"splits": [_y(k) for k in range(len(ROWS))], "values": list(ROWS), "size": 96}),
            legend={"show": False}, title="outcome against F(x1) at the command (live map, probes)",
            aspect=1.8, padding=(12, 24, 0, 0),
        )
        self.legend = gui.add_markdown(legend_markdown(None))
        self.points: list[tuple[float, int, bool]] = []
        """The probe dots last pushed (F, row, as predicted): the published values."""
        self._pushed: tuple | None = None
        self._pushed_s = -np.inf
        self.maps: dict[tuple, MapProgress] = {}
        """The last KEPT_MAPS maps computed, by :func:`map_key`."""
        self.shown: MapProgress | None = None
        """The map last drawn (the live one, or the last probe's)."""
        self.study: ShowStudy | None = None
        """The loaded study's point last drawn in its place (None: the live map is drawn)."""

    def choose(self, progress: MapProgress | None, probe_rows) -> MapProgress | None:
        """The live map once it has one, else the map of the newest probe's pair (if kept)."""
        if progress is not None and progress.outcome_map is not None:
            key = map_key(progress.request)
            self.maps.pop(key, None)
            self.maps[key] = progress
            while len(self.maps) > KEPT_MAPS:
                self.maps.pop(next(iter(self.maps)))
            return progress
        return self.maps.get(probe_key(probe_rows[-1])) if probe_rows else None

    def show(self, progress: MapProgress | None, probe_rows, f_now: float, study: ShowStudy | None = None) -> None:
        """The live map (or the newest probe's) with its probes; a loaded ``study``'s point instead
        when one is chosen (no probes: they ran with the page's parameters, not the study's)."""
        if study is not None:
            m, points = study.point.outcome_map, []
        else:
            progress = self.choose(progress, probe_rows)
            points = probe_points(probe_rows, progress)
            m = progress.outcome_map if progress is not None else None
        key = (id(m), id(study), tuple(points))
        now_s = time.perf_counter()
        if key == self._pushed and now_s - self._pushed_s < MIN_PUSH_S:
            return
        if key != self._pushed:
            text = legend_markdown(progress) if study is None else study_legend(study)
            if text != self.legend.content:
                self.legend.content = text
        self.plot.data = strip_data(m, points, f_now)
        self.points, self.study = points, study
        if study is None:
            self.shown = progress
        self._pushed, self._pushed_s = key, now_s

"""viser's threads (the upload, the table) and the publisher thread (StudyView.follow): A ``cpg study`` store loaded on the Gait tab (issue 10): the upload, the table of its grid
points (early and late success, best F(x1) interval) and the choice of a point, whose outcome
map the strip plot draws and whose best interval is the F(x1) plot's blue band, in the live
map's place (:class:`app.protocol.commands.ShowStudy`, handed to the plots by the loop's publisher as
the live map is).

Wiring only: the store is parsed by :func:`cpg.edge.store.parse_store` and summed up by
:func:`cpg.sweeps.study_results.stored_study` (the summary ``cpg study`` prints); only parsed as JSON,
nothing in it becomes a path or code. A bad file is one line on the message line. Text from
the file (its name, grid points) is shown literally (app.protocol.text).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Callable

import viser

from cpg.edge import parse_store
from cpg.sweeps import StudyPoint, interval_text, stored_study

from ..protocol import commands as cmd
from .controls import Sender
from .roles import Gate
from ..protocol.text import literal

MAX_STUDY_BYTES = 16 * 2 ** 20
"""Largest study store the page may upload (a ``cpg study`` trial is about 0.9 kB: some 18 000 trials)."""
MAX_STUDY_TRIALS = 20_000
"""Most trials (pairs x grid points x command times) a loaded study's parameters may lay out."""
MAX_NAME_CHARS = 80
"""An uploaded file's name is cut to this many characters on the page."""
LIVE_CHOICE = "none: the live map"
"""The point dropdown's first option: the strip and the band show the live map."""
NO_STUDY = "No study loaded. `python -m cpg study ... --store FILE` writes one."


@dataclass(frozen=True, eq=False)
class LoadedStudy:
    """A study store read from the page: its file name and its grid points, summed up (compared
    by identity: one upload, one study)."""

    name: str
    points: tuple[StudyPoint, ...]

    def size_text(self) -> str:
        pairs = len({tuple(p.pair) for p in self.points})
        return f"{pairs} pair(s) x {len(self.points) // pairs} grid point(s)"

    def choices(self) -> tuple[str, ...]:
        """The dropdown's options: the live map, then one per point (numbered: labels may repeat)."""
        return (LIVE_CHOICE, *(f"{k + 1}: {pair_text(p.pair)}, {p.label}" for k, p in enumerate(self.points)))


def pair_text(pair) -> str:
    return f"{pair[0]} → {pair[1]}"


def read_study(name: str, content: bytes) -> LoadedStudy:
    """A ``cpg study`` store's bytes (an upload) as its points; ValueError, one line, for a file
    too large, not a store, a store of another command or one with no grid point."""
    name = str(name)[:MAX_NAME_CHARS] or "upload"
    if len(content) > MAX_STUDY_BYTES:
        raise ValueError(f"file {name!r} of {len(content)} bytes: allowed are at most {MAX_STUDY_BYTES}")
    header, rows, _ = parse_store(content, name)
    points = stored_study(header, rows, name, MAX_STUDY_TRIALS)
    if not points:
        raise ValueError(f"store {name!r}: a study of no pair (allowed: one with --pairs)")
    return LoadedStudy(name, tuple(points))


def _percent(rate: float) -> str:
    return "-" if rate != rate else f"{100 * rate:.1f}"  # NaN: no trial


def study_table(study: LoadedStudy, page_pair: tuple[str, str]) -> str:
    """The study as a markdown table, a row per pair and grid point; rows of another pair than
    the page's say so."""
    lines = [f"**Study {literal(study.name)}**: {study.size_text()}; the page's pair is {pair_text(page_pair)}.", "",
             "| # | pair | grid point | trials | early % | late % | best F(x1) interval |",
             "|---|---|---|---|---|---|---|"]
    for k, p in enumerate(study.points):
        other = "" if tuple(p.pair) == tuple(page_pair) else " (another pair)"
        trials = f"{p.rates['n_trials']}" + ("" if p.rates["n_trials"] == p.n_planned else f" of {p.n_planned}")
        lines.append(f"| {k + 1} | {pair_text(p.pair)}{other} | {literal(p.label)} | {trials} | "
                     f"{_percent(p.rates['early_rate'])} | {_percent(p.rates['late_rate'])} | "
                     f"{literal(interval_text(p.best))} |")
    return "\n".join(lines)


def shown_text(study: LoadedStudy | None, index: int | None, page_pair: tuple[str, str]) -> str:
    """What the plots show: the live map, or the chosen point (file, pair, grid point, band)."""
    if study is None or index is None:
        return "Strip plot and blue band: the live map."
    p = study.points[index]
    band = "no successful interval" if p.best is None else f"its best interval {literal(interval_text(p.best))}"
    other = "" if tuple(p.pair) == tuple(page_pair) else \
        f" This is another pair than the page's ({pair_text(page_pair)})."
    return (f"Strip plot and blue band on the F(x1) plot: from the loaded study {literal(study.name)}, "
            f"{pair_text(p.pair)} at {literal(p.label)} ({band}).{other}")


class StudyView:
    """The Gait tab's "Study store" folder, added to the current GUI container. ``page_pair``
    gives the page's pair (the gait running, the target chosen). The upload and the point go
    through ``gate`` (app.page.roles: presenters only; what they show is on every page)."""

    def __init__(self, gui: viser.GuiApi, sender: Sender, gate: Gate, page_pair: Callable[[], tuple[str, str]]):
        self.sender = sender
        self.page_pair = page_pair
        self.study: LoadedStudy | None = None
        self.index: int | None = None
        """The point shown (None: the live map)."""
        self._lock = threading.Lock()
        self._followed: tuple | None = None
        with gui.add_folder("Study store", expand_by_default=False):
            self.upload = gui.add_upload_button(
                "Load a study store", icon=viser.Icon.UPLOAD, mime_type=".jsonl,.json,.txt,application/json,text/plain",
                hint="a trial store of python -m cpg study (--store FILE): its grid points in a table, "
                     "one point on the strip plot and the F(x1) plot")
            self.choice = gui.add_dropdown("Study point", (LIVE_CHOICE,), initial_value=LIVE_CHOICE,
                                           hint="the grid point drawn on the strip plot and as the F(x1) plot's band")
            self.note = gui.add_markdown(shown_text(None, None, page_pair()))
            self.table = gui.add_markdown(NO_STUDY)
        gate.upload(self.upload, self._on_upload)
        gate.update(self.choice, self._on_choice)

    def _on_upload(self, _event) -> None:
        uploaded = self.upload.value
        if uploaded is None:
            return
        try:
            study = read_study(uploaded.name, uploaded.content)
        except ValueError as exc:
            self.sender.say(f"Study store rejected: {exc}")
            return
        with self._lock:
            self.study, self.index = study, None
            self.choice.options = study.choices()
            self.choice.value = study.choices()[1]
        self._show(0)
        self.sender.say(f"Study store loaded: {study.name}, {study.size_text()}")

    def _on_choice(self, event) -> None:
        if event.client is None or self.study is None:  # set by the server (an upload): shown there
            return
        options = self.study.choices()
        value = self.choice.value
        if value not in options:
            self.sender.say(f"Input rejected: study point {value!r}: allowed are the dropdown's options")
            return
        self._show(options.index(value) - 1 if value != LIVE_CHOICE else None)

    def _show(self, index: int | None) -> None:
        study = self.study
        point = study.points[index] if study is not None and index is not None else None
        if self.sender.put(lambda: cmd.ShowStudy(study.name if point is not None else "", point)):
            with self._lock:
                self.index = index
            self.follow(self.page_pair())

    def follow(self, page_pair: tuple[str, str]) -> None:
        """The table and the note for the page's pair now (it changes with the gait and target)."""
        with self._lock:
            study, index = self.study, self.index
            followed = (study, index, tuple(page_pair))  # the study by identity (eq=False)
            if followed == self._followed:
                return
            self._followed = followed
            note = shown_text(study, index, page_pair)
            table = NO_STUDY if study is None else study_table(study, page_pair)
            if note != self.note.content:
                self.note.content = note
            if table != self.table.content:
                self.table.content = table

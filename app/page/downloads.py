"""viser's threads (page callbacks): the page's downloads: the run's CSV (now or before the last reset), the probe log (CSV or
trial store) and the settings JSON. The first two are questions the simulation thread answers
(app.protocol.commands.ask); a failure is said on the page, never raised into viser."""

from __future__ import annotations

import time
from typing import Callable

from ..protocol import commands as cmd
from .controls import Sender


class Downloads:
    """Callbacks of the download buttons; ``settings_json`` gives the page's settings now."""

    def __init__(self, sender: Sender, span_s: Callable[[], float], settings_json: Callable[[], str]):
        self.sender = sender
        self.span_s = span_s
        self.settings_json = settings_json

    @staticmethod
    def _stamp() -> str:
        return time.strftime("%Y%m%d-%H%M%S")

    def run_csv(self, event, previous: bool) -> None:
        if event.client is None:
            return
        try:
            text = cmd.ask(self.sender.commands, cmd.ExportRun(self.span_s(), previous))
        except (ValueError, TimeoutError) as exc:
            self.sender.say(f"Cannot export: {exc}")
            return
        name = "cpg8-before-reset" if previous else "cpg8-trace"
        event.client.send_file_download(f"{name}-{self._stamp()}.csv", text.encode(), save_immediately=True)

    def probes(self, event, kind: str) -> None:
        if event.client is None:
            return
        try:
            text = cmd.ask(self.sender.commands, cmd.ExportProbes(kind, self.settings_json()))
        except (ValueError, TimeoutError) as exc:
            self.sender.say(f"Cannot export the probe log: {exc}")
            return
        name = f"cpg8-probes-{self._stamp()}." + ("csv" if kind == "csv" else "jsonl")
        event.client.send_file_download(name, text.encode(), save_immediately=True)

    def settings(self, event) -> None:
        if event.client is None:
            return
        try:
            text = self.settings_json()
        except ValueError as exc:
            self.sender.say(f"Cannot export settings: {exc}")
            return
        event.client.send_file_download("cpg8-settings.json", text.encode(), save_immediately=True)

"""viser's threads (connect and disconnect callbacks, the gated callbacks): presenter and viewers: who may change the simulation from a page.

With control for the presenter only, the server makes a control token and prints the
presenter's URL, which carries it in the websocket address viser's page connects to
(``?websocket=ws://HOST:PORT/control/TOKEN``: the page keeps that parameter in its address
bar, so a reload stays a presenter). A page opened without it is a viewer: it sees everything
live and moves its own camera, and every control it touches is refused on its page and put
back. With control for all (the default on loopback), every page is a presenter.

Which controls the :class:`Gate` guards (viser's GUI is one set of widgets shared by every
page, so a widget whose value a command reads is gated too, not only the one that sends it):

- gated, they command the simulation or shape what the presenter's next command sends:
  Gait tab: the target buttons, Cancel transition, strategy, "Use edited parameters",
  "Parameters for target", the Power Pair fields and neurons, pulse edges, the Wait interval
  fields, "Use the interval found live", "Load a study store" and the study point (an upload,
  and the point drawn on every page's strip plot); Network tab: every MLR and coupling slider, "Reset to
  paper values"; Run tab: play/pause/step/reset, speed, mapping, the perturbations, automatic
  reset; Drive tab: steering (and its arrow-key commands), heading hold, backward, terrain,
  reflex, track and what steers along it; Export tab: "Load settings JSON".
- gated although they only change the view, because the widget is every page's (a viewer's
  change would be the lecture room's): camera follows the robot, shadows, environment
  lighting, plot window, stacked lanes, the symmetry element shown.
- not gated: the page's own camera (viser keeps one per page), the Export tab's span and every
  download (run CSV, before the reset, probe log, settings JSON), which read and go to the page
  that asked.
"""

from __future__ import annotations

import hmac
import math
import secrets
import threading
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

from cpg.paper import check_choice

if TYPE_CHECKING:  # annotations only: the command line reads CONTROL_MODES without loading viser
    import viser

CONTROL_PATH = "/control/"
"""The websocket path of a presenter's page, followed by the token."""

CONTROL_MODES = ("all", "presenter")
"""Who changes the simulation: every page, or only the page opened with the presenter's URL."""

VIEWER_NOTICE = ("Viewer", "This page follows the presenter: it sees everything live and moves its own "
                 "camera, but only the presenter's page changes the simulation.")
REFUSED = "Viewer page: only the presenter's page changes the simulation (its URL carries the control token)."
REFUSAL_SHOWN_S = 4.0
"""A refusal's notification closes after this; a page gets no second one meanwhile (a dragged
slider or a held arrow key sends many changes)."""


def check_control_mode(mode: str) -> str:
    return check_choice(mode, CONTROL_MODES, "control =")


@dataclass(frozen=True)
class ControlToken:
    """The token of the presenter's URL (``secrets.token_urlsafe``)."""

    value: str

    @staticmethod
    def new() -> "ControlToken":
        return ControlToken(secrets.token_urlsafe(16))

    def websocket_path(self) -> str:
        return CONTROL_PATH + self.value

    def matches(self, path: str | None) -> bool:
        """True for the websocket path of a presenter's page (compared in constant time)."""
        if not path:
            return False
        return hmac.compare_digest(path.partition("?")[0].rstrip("/"), self.websocket_path())


def presenter_url(page_url: str, token: ControlToken) -> str:
    """The page URL with the websocket address that carries the token (viser's ``websocket`` parameter)."""
    ws = page_url.replace("https://", "wss://").replace("http://", "ws://").rstrip("/")
    return f"{page_url.rstrip('/')}/?websocket={ws}{token.websocket_path()}"


class Roles:
    """Which connected pages are presenters. ``mode == "all"``: every page."""

    def __init__(self, server: viser.ViserServer, mode: str = "all", token: ControlToken | None = None):
        self.mode = check_control_mode(mode)
        self.token = token or ControlToken.new()
        self._server = server
        self._presenters: set[int] = set()
        self._lock = threading.Lock()
        server.on_client_connect(self._on_connect)
        server.on_client_disconnect(self._on_disconnect)

    def _on_connect(self, client: viser.ClientHandle) -> None:
        from ..view.viser_adapter import websocket_path  # here: the command line imports this module without viser

        presenter = self.mode == "all" or self.token.matches(websocket_path(self._server, client.client_id))
        with self._lock:
            if presenter:
                self._presenters.add(client.client_id)
        if not presenter:
            client.add_notification(*VIEWER_NOTICE, with_close_button=False, color="blue")

    def _on_disconnect(self, client: viser.ClientHandle) -> None:
        with self._lock:
            self._presenters.discard(client.client_id)

    def may_control(self, client_id: int | None) -> bool:
        """A change from the server itself (``client_id`` None) or from a presenter's page."""
        if client_id is None or self.mode == "all":
            return True
        with self._lock:
            return client_id in self._presenters

    def counts(self) -> tuple[int, int]:
        """(presenters, viewers) connected now."""
        clients = set(self._server.get_clients())
        with self._lock:
            presenters = len(clients & self._presenters) if self.mode == "presenter" else len(clients)
        return presenters, len(clients) - presenters


class Gate:
    """Registers a control's callback so that a viewer's change is refused: said on the viewer's
    page and the control put back to the value in force (server-side changes pass)."""

    def __init__(self, roles: Roles):
        self.roles = roles
        self._refused_s: dict[int, float] = {}  # client id -> monotonic time of its last refusal shown
        self._lock = threading.Lock()

    def _refuse(self, event) -> None:
        if event.client is None:
            return
        now_s = time.monotonic()
        with self._lock:
            if now_s - self._refused_s.get(event.client_id, -math.inf) < REFUSAL_SHOWN_S:
                return  # the last refusal is still on the page
            self._refused_s = {cid: t for cid, t in self._refused_s.items() if now_s - t < REFUSAL_SHOWN_S}
            self._refused_s[event.client_id] = now_s
        event.client.add_notification("Refused", REFUSED, auto_close_seconds=REFUSAL_SHOWN_S, color="red")

    def update(self, handle, callback: Callable) -> None:
        """``handle.on_update(callback)``, for presenters only; a viewer's value is put back."""
        in_force = {"value": handle.value}

        def gated(event):
            if not self.roles.may_control(event.client_id):
                self._refuse(event)
                handle.value = in_force["value"]  # a server-side change: passes the gate
                return None
            in_force["value"] = handle.value
            return callback(event)

        handle.on_update(gated)

    def _presenters_only(self, callback: Callable) -> Callable:
        def gated(event):
            if not self.roles.may_control(event.client_id):
                self._refuse(event)
                return None
            return callback(event)

        return gated

    def click(self, handle, callback: Callable) -> None:
        """``handle.on_click(callback)`` (buttons, button groups), for presenters only."""
        handle.on_click(self._presenters_only(callback))

    def upload(self, handle, callback: Callable) -> None:
        """``handle.on_upload(callback)``, for presenters only."""
        handle.on_upload(self._presenters_only(callback))

    def trigger(self, handle: viser.CommandHandle, callback: Callable) -> None:
        """``handle.on_trigger(callback)`` (a command palette entry or its hotkey), for presenters only."""
        handle.on_trigger(self._presenters_only(callback))

"""Any thread (each function runs on its caller's): the one module that touches viser's private
names (viser 1.1), each behind a function saying what the dashboard needs of it. Nothing
else in app/ reaches past viser's public API; tests/test_app_viser_adapter.py checks every
name on a real server and fails on a viser upgrade that changes one.

- :func:`minimize_panel_on_page`: a shared panel minimized on one page only. viser's public
  ``PanelHandle.minimize`` sends on the server's GUI API (every page); its placement mixin
  (``viser._gui_handles._PlacementMixin``) needs only a panel id (``_placement_uuid``) and the
  GUI API to send on (``_placement_gui_api``), here a client's.
- :func:`websocket_path`: the path a page's websocket was opened on (the presenter's token,
  app.page.roles). viser keeps the connection in its infra server
  (``server._websock_server._live_connections``) and has no public accessor.
- :func:`joint_frames`: a ``ViserUrdf``'s frame handles, one per joint in ``joint_map``
  order (``ViserUrdf._joint_frames``), for app.view.scene.RobotView's fast joint update.
"""

from __future__ import annotations

import viser
from viser._gui_handles import _PlacementMixin
from viser.extras import ViserUrdf


class _PagePlacement(_PlacementMixin):
    """Placement commands for one page (a client-scoped GUI API) on a panel the server shares
    with every page."""

    def __init__(self, panel_id: str, client_gui: viser.GuiApi) -> None:
        self._placement_uuid = panel_id
        self._placement_gui_api = client_gui


def panel_id(panel) -> str:
    """The id viser places ``panel`` (a ``gui.add_panel()`` handle) by."""
    return panel._placement_uuid  # noqa: SLF001


def minimize_panel_on_page(panel, client: viser.ClientHandle) -> None:
    """Minimize ``panel`` (shared by every page) on ``client``'s page only."""
    _PagePlacement(panel_id(panel), client.gui).minimize()


def websocket_path(server: viser.ViserServer, client_id: int) -> str | None:
    """The path client ``client_id``'s websocket was opened on (None: not connected)."""
    connection = server._websock_server._live_connections.get(client_id)  # noqa: SLF001
    return None if connection is None else connection.request.path


def joint_frames(urdf: ViserUrdf) -> list:
    """``urdf``'s joint frame handles (viser.SceneNodeHandle), one per joint of its URDF's
    ``joint_map``, in that order (the visual scene)."""
    return list(urdf._joint_frames)  # noqa: SLF001

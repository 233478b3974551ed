"""app.view.viser_adapter: every private name of viser the dashboard uses exists and behaves as
the adapter assumes, on a real viser server with a real websocket client (no mocks). A viser
upgrade that renames or changes one fails here, not on a page."""

from __future__ import annotations

import time

import msgspec
import numpy as np
import pytest
import viser
import zstandard
from websockets.sync.client import connect

from app.server import free_port
from app.view import viser_adapter
from app.view.meshes import cached_urdf, load_urdf

CONTROL_PATH = "/control/adapter-test"
CAMERA = {"type": "ViewerCameraMessage", "wxyz": (1.0, 0.0, 0.0, 0.0), "position": (0.0, 0.0, 3.0), "fov": 1.0,
          "near": 0.01, "far": 100.0, "image_height": 600, "image_width": 800, "look_at": (0.0, 0.0, 0.0),
          "up_direction": (0.0, 0.0, 1.0)}
"""What a page sends first (msgpack, as the browser does): viser counts a client connected from it."""


def _decode(frame: bytes) -> list[dict]:
    """The messages of one frame of viser's wire format (infra._infra: msgpack sizes, zstd msgpack)."""
    size = int.from_bytes(frame[0:8], "little")
    compressed = int.from_bytes(frame[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(frame[16:16 + compressed], max_output_size=size)
    return list(msgspec.msgpack.decode(inner)["messages"])


def _received(ws, wanted, timeout_s: float = 5.0) -> list[dict]:
    """Messages from ``ws`` until one satisfies ``wanted`` (or the time is up); all received."""
    seen: list[dict] = []
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        try:
            frame = ws.recv(timeout=0.2)
        except TimeoutError:
            continue
        if isinstance(frame, bytes):
            seen.extend(_decode(frame))
            if any(wanted(m) for m in seen):
                break
    return seen


@pytest.fixture
def served():
    """A real server and one page connected on the presenter's websocket path."""
    port = free_port()
    server = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    ws = connect(f"ws://127.0.0.1:{port}{CONTROL_PATH}", subprotocols=[f"viser-v{viser.__version__}"])
    try:
        ws.send(msgspec.msgpack.encode(CAMERA))
        deadline = time.time() + 10
        while not server.get_clients() and time.time() < deadline:
            time.sleep(0.02)
        assert len(server.get_clients()) == 1, "the websocket client never became a viser client"
        yield server, ws
    finally:
        ws.close()
        server.stop()


def test_websocket_path_is_the_path_the_page_opened(served):
    server, _ = served
    (client_id,) = server.get_clients()
    assert viser_adapter.websocket_path(server, client_id) == CONTROL_PATH
    assert viser_adapter.websocket_path(server, client_id + 1000) is None  # not connected


def test_a_panel_is_minimized_on_one_page_only(served):
    """The placement mixin on a client's GUI API sends the collapse to that page, and the server's
    shared buffer (what every page, and a page connecting later, gets) holds no collapse."""
    server, ws = served
    panel = server.gui.add_panel()
    uuid = viser_adapter.panel_id(panel)
    assert isinstance(uuid, str) and uuid
    (client,) = server.get_clients().values()

    def collapse(m):
        return m.get("type") == "GuiSetPanelCollapsedMessage" and uuid in m.values()

    viser_adapter.minimize_panel_on_page(panel, client)
    messages = _received(ws, collapse)
    sent = [m for m in messages if collapse(m)]
    assert sent, f"no collapse of panel {uuid} reached the page: {sorted({m.get('type') for m in messages})}"
    assert True in sent[-1].values()  # collapsed (expand sends False)
    shared = server._websock_server.get_message_buffer()  # the broadcast buffer (a test may look)
    assert not any(type(m).__name__ == "GuiSetPanelCollapsedMessage" and m.uuid == uuid
                   for m in list(shared.message_from_id.values()))


def test_joint_frames_are_one_per_joint_in_joint_map_order():
    """One frame handle per URDF joint, in joint_map order; moving one moves that joint's frame
    (its node name ends with the joint's child link)."""
    urdf = load_urdf(cached_urdf())
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        viser_urdf = viser.extras.ViserUrdf(server, urdf, root_node_name="/go1")
        frames = viser_adapter.joint_frames(viser_urdf)
        joints = list(urdf.joint_map.values())
        assert len(frames) == len(joints)
        for joint, frame in zip(joints, frames):
            assert isinstance(frame, viser.SceneNodeHandle)
            assert frame.name.endswith(joint.child), (frame.name, joint.child)
        wxyz = np.array([0.0, 1.0, 0.0, 0.0])
        frames[0].wxyz = wxyz
        assert np.allclose(viser_adapter.joint_frames(viser_urdf)[0].wxyz, wxyz)  # the live handles, not copies
    finally:
        server.stop()

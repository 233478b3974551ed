"""Main thread (start, stop; the threads it starts: simulation, publisher, viser's): the dashboard as one object: viser server, scene and GUI, simulation thread."""

from __future__ import annotations

import ipaddress
import socket
import sys
import threading
import time

import viser

from .protocol import commands as cmd
from .protocol.settings import Settings
from .page.gui import DashboardView
from .simulation.loop import SimulationLoop
from .view.meshes import cached_urdf, load_urdf
from .page.roles import ControlToken, Gate, Roles, check_control_mode, presenter_url

LOOPBACK_WARNING = (
    "warning: listening on {host}, not on loopback: anyone who can reach port {port} "
    "can control the simulation"
)
VIEWERS_NOTE = (
    "note: listening on {host}, not on loopback: anyone who can reach port {port} can watch; "
    "only the presenter's URL changes the simulation"
)


def default_control(host: str) -> str:
    """Who changes the simulation when not told (app.page.roles.CONTROL_MODES): every page on a
    loopback host, only the presenter's page otherwise."""
    return "all" if is_loopback(host) else "presenter"


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_port_free(host: str, port: int) -> None:
    """Raise OSError with a clear line when host:port cannot be bound (viser would move on)."""
    if not 1 <= int(port) <= 65535:
        raise ValueError(f"port = {port}: allowed range is [1, 65535]")
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((host, int(port)))
        except OSError as exc:
            raise OSError(f"port {port} on {host} is busy or not available ({exc.strerror}); "
                          "choose another with --port") from None


WILDCARD_HOSTS = ("0.0.0.0", "::", "")
"""Addresses that listen on every interface: the URLs to print are the machine's own."""


def machine_addresses(ipv6: bool = False) -> list[str]:
    """This machine's addresses (loopback first), from its host name and the route out."""
    family = socket.AF_INET6 if ipv6 else socket.AF_INET
    found = ["::1" if ipv6 else "127.0.0.1"]
    try:
        found += [info[4][0] for info in socket.getaddrinfo(socket.gethostname(), None, family)]
    except OSError:
        pass
    try:  # the address of the default route (no packet is sent by a UDP connect)
        with socket.socket(family, socket.SOCK_DGRAM) as sock:
            sock.connect(("2001:db8::1" if ipv6 else "192.0.2.1", 9))
            found.append(sock.getsockname()[0])
    except OSError:
        pass
    return list(dict.fromkeys(a for a in found if a))


def serving_urls(host: str, port: int) -> list[str]:
    """The URLs a browser can open: for a wildcard host, one per address of this machine."""
    hosts = machine_addresses(ipv6=host == "::") if host in WILDCARD_HOSTS else [host]
    return [f"http://[{h}]:{port}" if ":" in h else f"http://{h}:{port}" for h in hosts]


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket() as sock:
        sock.bind((host, 0))
        return int(sock.getsockname()[1])


SWITCH_INTERVAL_S = 0.001
"""Python's GIL switch interval while the dashboard runs (default 5 ms). With a browser
hogging the CPU, a shorter hand-over lets the physics thread take a command from a
viser thread sooner (the measured latencies: docs/app-performance.md, bench/bench_app.py)."""


def prewarm_libraries(settings: Settings) -> threading.Thread | None:
    """Build the mapping-function library of the starting gait now (about 0.1-0.3 s) and
    of the other four in a background thread, so a gait change with the fitted or
    top-layer mapping does not stall the physics thread while its entry is built."""
    from cpg.paper import GAIT_NAMES
    from robots.mapping import gait_library

    gaits = list(GAIT_NAMES)
    if settings.mapping != "linear":
        gait_library(settings.gait)
        gaits.remove(settings.gait)

    def build():
        for gait in gaits:
            try:
                gait_library(gait)
            except Exception:  # pragma: no cover - built again (and reported) on first use
                pass

    thread = threading.Thread(target=build, name="cpg8-library", daemon=True)
    thread.start()
    return thread


class Dashboard:
    """Start with :meth:`start`, stop with :meth:`stop` (idempotent).

    ``control`` (app.page.roles.CONTROL_MODES): "all" (every page changes the simulation) or
    "presenter" (only the page opened with :attr:`urls`, which carry the control token; the
    pages of :attr:`viewer_urls` watch); None: :func:`default_control` of ``host``."""

    def __init__(self, settings: Settings | None = None, host: str = "127.0.0.1", port: int = 8080,
                 log=print, cache_dir=None, live_intervals: bool = True, control: str | None = None):
        self.settings = (settings or Settings()).validate()
        self.live_intervals = bool(live_intervals)
        """Compute the successful intervals live (app.simulation.intervals: a worker process of its own)."""
        self.host = host
        self.port = int(port)
        self.control = check_control_mode(default_control(host) if control is None else control)
        self.token = ControlToken.new()
        """The control token of the presenter's URL (the same across a restart)."""
        self.roles: Roles | None = None
        """Who is a presenter (app.page.roles), made when the server starts."""
        self.log = log
        self.cache_dir = cache_dir
        self.server: viser.ViserServer | None = None
        self.loop: SimulationLoop | None = None
        self.view: DashboardView | None = None
        self.commands = cmd.Commands()
        self.timings: dict[str, float] = {}
        self._switch_interval_s: float | None = None

    @property
    def url(self) -> str:
        """The first of :attr:`urls` (loopback for a wildcard host)."""
        return self.urls[0]

    @property
    def urls(self) -> list[str]:
        """The URLs to open the page with: in control mode "presenter" the presenter's, with the
        control token (keep them private); else the same as :attr:`viewer_urls`."""
        if self.control == "presenter":
            return [presenter_url(url, self.token) for url in self.viewer_urls]
        return self.viewer_urls

    @property
    def viewer_urls(self) -> list[str]:
        """The plain URLs (no token): in control mode "presenter" a page opened with one watches."""
        return serving_urls(self.host, self.port)

    def serving_lines(self) -> list[str]:
        """What the command line prints once the server is up."""
        if self.control == "all":
            return [f"serving {' '.join(self.urls)} (Ctrl-C stops)"]
        return [f"serving (Ctrl-C stops); presenter URL, keep it private (its page changes the simulation): "
                f"{' '.join(self.urls)}",
                f"viewer URL, share it (its pages watch, their changes are refused): {' '.join(self.viewer_urls)}"]

    def start(self) -> "Dashboard":
        t0 = time.perf_counter()
        check_port_free(self.host, self.port)
        if not is_loopback(self.host):
            note = LOOPBACK_WARNING if self.control == "all" else VIEWERS_NOTE
            self.log(note.format(host=self.host, port=self.port))
        urdf_path = cached_urdf(self.cache_dir, log=self.log)
        self.timings["mesh_cache_s"] = time.perf_counter() - t0
        urdf = load_urdf(urdf_path)
        self.timings["urdf_load_s"] = time.perf_counter() - t0
        prewarm_libraries(self.settings)
        self.timings["library_s"] = time.perf_counter() - t0
        self._switch_interval_s = sys.getswitchinterval()
        sys.setswitchinterval(SWITCH_INTERVAL_S)
        self.server = viser.ViserServer(host=self.host, port=self.port, label="cpg8 dashboard", verbose=False)
        try:
            if self.server.get_port() != self.port:
                raise OSError(f"port {self.port} on {self.host} is busy; choose another with --port")
            self.roles = Roles(self.server, self.control, self.token)
            self.view = DashboardView(self.server, self.commands, self.settings, urdf, gate=Gate(self.roles))
            self.loop = SimulationLoop(self.settings, self.commands, self.view, live_intervals=self.live_intervals)
            built = Settings(terrain=self.settings.terrain)  # the loop built the world on its terrain
            for command in self.settings.feature_commands(built):  # the rest of the Drive tab's (--config)
                self.commands.put(command)
            self.loop.start()
        except BaseException:
            self.stop()
            raise
        self.timings["ready_s"] = time.perf_counter() - t0
        return self

    def stop(self) -> None:
        if self.loop is not None:
            self.loop.stop()
        if self.server is not None:
            self.server.stop()
            self.server = None
        if self._switch_interval_s is not None:
            sys.setswitchinterval(self._switch_interval_s)
            self._switch_interval_s = None

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()

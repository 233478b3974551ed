"""Main thread: ``python -m app`` / ``cpg-dashboard``: serve the live dashboard; ``python -m app replay``
writes a run as one self-contained HTML file (app.replay)."""

from __future__ import annotations

import argparse
import faulthandler
import signal
import sys
import threading
from pathlib import Path

from cpg.edge import OneLineParser, port
from cpg.paper import GAIT_NAMES
from robots.model import MAPPING_NAMES

from .protocol.settings import Settings
from .page.roles import CONTROL_MODES

STOP_REPORT_S = 15.0
"""A stop (Ctrl-C) still running after this long prints every thread's stack to stderr."""


def parse_args(argv=None) -> argparse.Namespace:
    parser = OneLineParser(
        prog="cpg-dashboard",
        description="Live dashboard: the Go1 in PyBullet driven by the eight-neuron network, in the browser.",
    )
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to listen on (default 127.0.0.1; others are reachable from the network)")
    parser.add_argument("--port", type=port, default=8080, help="port (default 8080; a busy port is an error)")
    parser.add_argument("--gait", choices=GAIT_NAMES, default=None, help="gait to start in (default walk)")
    parser.add_argument("--mapping", choices=MAPPING_NAMES, default=None, help="joint mapping (default fitted: the mapping-function library, as in the paper)")
    parser.add_argument("--config", type=Path, default=None, help="settings JSON exported by the dashboard")
    parser.add_argument("--control", choices=CONTROL_MODES, default=None,
                        help="who changes the simulation: every page (all) or only the page opened with the "
                             "presenter's URL, which carries a control token (presenter; the plain URL is for "
                             "viewers). Default: all on a loopback host, presenter otherwise")
    parser.add_argument("--no-live-intervals", dest="live_intervals", action="store_false",
                        help="do not compute the successful intervals live (a worker process; on 2 cores with a "
                             "software-rendered browser it competes with the physics and the page)")
    return parser.parse_args(argv)


def load_settings(args: argparse.Namespace) -> Settings:
    settings = Settings()
    if args.config is not None:
        try:
            text = args.config.read_text(encoding="utf-8")
        except OSError as exc:
            raise ValueError(f"--config {args.config}: cannot read ({exc.strerror})") from None
        except UnicodeDecodeError:
            raise ValueError(f"--config {args.config}: not UTF-8 text") from None
        try:
            settings = Settings.from_json(text)
        except ValueError as exc:
            raise ValueError(f"--config {args.config}: {exc}") from None
    if args.gait is not None and args.gait != settings.gait:
        settings = settings.with_gait_defaults(args.gait)
    if args.mapping is not None:
        settings.mapping = args.mapping
    return settings.validate()


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["replay"]:
        from .replay import main as replay_main

        return replay_main(argv[1:])
    args = parse_args(argv)
    try:
        settings = load_settings(args)
    except ValueError as exc:
        print(f"cpg-dashboard: error: {exc}", file=sys.stderr)
        return 2
    from .server import Dashboard

    dashboard = Dashboard(settings, host=args.host, port=args.port,
                          log=lambda line: print(line, file=sys.stderr, flush=True), live_intervals=args.live_intervals,
                          control=args.control)
    try:
        try:
            dashboard.start()
        except (OSError, ValueError) as exc:
            print(f"cpg-dashboard: error: {exc}", file=sys.stderr)
            return 2
        # Ctrl-C and SIGTERM stop the server cleanly, also when started from a shell's background
        # job, which hands its children SIGINT ignored (POSIX, job control off)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, signal.default_int_handler)
        for line in dashboard.serving_lines():
            print(f"cpg-dashboard: {line}", flush=True)
        stop = threading.Event()
        while not stop.wait(0.5):
            if dashboard.loop is not None and not dashboard.loop.alive:
                print("cpg-dashboard: error: the simulation thread ended", file=sys.stderr)
                return 1
    except KeyboardInterrupt:
        print("cpg-dashboard: stopping", file=sys.stderr)
    finally:
        # a stop that takes longer than STOP_REPORT_S prints where every thread is (stderr)
        faulthandler.dump_traceback_later(STOP_REPORT_S, exit=False)
        try:
            dashboard.stop()
        finally:
            faulthandler.cancel_dump_traceback_later()
    return 0


if __name__ == "__main__":
    sys.exit(main())

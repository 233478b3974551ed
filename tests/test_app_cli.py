"""`cpg-dashboard` on the command line: bad input, a busy port, loopback by default, Ctrl-C, who
controls (--control: presenter and viewer URLs)."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

from conftest import ROOT, wait_until


def _run_cli(*args, timeout=60):
    return subprocess.run([sys.executable, "-m", "app", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def test_cli_bad_input_exit_code_2(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"couplings": {"alpha": 5, "beta": 0, "gamma": 0, "delta": 0}}))
    huge = tmp_path / "huge.json"  # a 401-digit integer: float() overflows
    huge.write_text('{"speed": 1' + "0" * 400 + "}")
    deep = tmp_path / "deep.json"  # nested 30 000 deep: json.loads recurses too far
    deep.write_text("[" * 30_000 + "]" * 30_000)
    latin = tmp_path / "latin.json"
    latin.write_bytes(b'{"gait": "w\xe4lk"}')  # Latin-1, not UTF-8
    for args, needle in (
        (["--config", str(bad)], "alpha = 5"),
        (["--config", str(huge)], f"--config {huge}: speed = 1000"),
        (["--config", str(deep)], f"--config {deep}: settings: JSON nested too deeply"),
        (["--config", str(latin)], f"--config {latin}: not UTF-8 text"),
        (["--config", str(tmp_path / "missing.json")], "cannot read"),
        (["--port", "70000"], "--port 70000"),
        (["--gait", "gallop"], "invalid choice"),
        (["--control", "everyone"], "--control: invalid choice: 'everyone'"),
    ):
        result = _run_cli(*args)
        assert result.returncode == 2, result.stderr
        assert needle in result.stderr and "Traceback" not in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr


def test_cli_busy_port_is_an_error():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen(1)
        port = sock.getsockname()[1]
        result = _run_cli("--port", str(port))
    assert result.returncode == 2
    assert f"port {port}" in result.stderr and "busy" in result.stderr and "Traceback" not in result.stderr


def test_control_mode_defaults_by_host_and_bad_values_are_one_line():
    from app.server import Dashboard

    assert Dashboard().control == "all" and Dashboard(host="::1").control == "all"
    assert Dashboard(host="0.0.0.0").control == "presenter" and Dashboard(host="192.168.1.4").control == "presenter"
    assert Dashboard(host="0.0.0.0", control="all").control == "all"
    assert Dashboard(control="presenter").control == "presenter"
    with pytest.raises(ValueError, match="^control = 'everyone': allowed are all, presenter$"):
        Dashboard(control="everyone")
    plain = Dashboard(port=8080)
    assert plain.urls == plain.viewer_urls == ["http://127.0.0.1:8080"]  # every page controls: no token
    lecture = Dashboard(port=8080, control="presenter")
    assert lecture.viewer_urls == ["http://127.0.0.1:8080"]
    assert lecture.urls == [f"http://127.0.0.1:8080/?websocket=ws://127.0.0.1:8080/control/{lecture.token.value}"]
    assert Dashboard(control="presenter").token != lecture.token


def test_cli_serves_warns_off_loopback_and_stops_on_ctrl_c():
    """Off loopback the default is control for the presenter: the presenter's URLs carry the
    token, the viewers' are plain, both printed and both served."""
    from app.server import free_port, is_loopback

    assert is_loopback("127.0.0.1") and is_loopback("::1") and is_loopback("localhost")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.4")
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "app", "--host", "0.0.0.0", "--port", str(port)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        lines = []
        deadline = time.time() + 120
        while not any("viewer URL" in line for line in lines) and time.time() < deadline:
            lines.append(proc.stdout.readline())
        presenter_line = next(line for line in lines if "serving" in line)
        viewer_line = next(line for line in lines if "viewer URL" in line)
        assert "presenter URL, keep it private" in presenter_line and "share it" in viewer_line
        presenter = [w for w in presenter_line.split() if w.startswith("http://")]
        viewers = [w for w in viewer_line.split() if w.startswith("http://")]
        assert "0.0.0.0" not in presenter_line + viewer_line and viewers[0] == f"http://127.0.0.1:{port}"
        assert len(presenter) == len(viewers)
        token = presenter[0].rsplit("/control/", 1)[1]
        assert len(token) >= 16
        for page_url, url in zip(viewers, presenter):  # the same page, its websocket on the token's path
            ws = page_url.replace("http://", "ws://")
            assert url == f"{page_url}/?websocket={ws}/control/{token}"
        for url in viewers + presenter:  # each an address of this machine
            with urllib.request.urlopen(url if "?" in url else url + "/", timeout=10) as page:
                assert page.status == 200
        proc.send_signal(signal.SIGINT)
        try:  # both pipes read while waiting: a full pipe cannot block the exit
            _, err = proc.communicate(timeout=120)  # a hang guard; the time to exit: bench/bench_shutdown.py
        except subprocess.TimeoutExpired:  # the whole group: a worker left alive would hold the pipes open
            os.killpg(proc.pid, signal.SIGKILL)
            _, err = proc.communicate(timeout=30)
            raise AssertionError(f"no exit after SIGINT (hung); its stderr ends: {err[-6000:]}") from None
        assert proc.returncode == 0, err[-2000:]

        def group_gone():  # the map worker and the resource tracker ended with the dashboard
            try:
                os.killpg(proc.pid, 0)
            except ProcessLookupError:
                return True
            return False

        wait_until(group_gone, 60, "no process of the dashboard's group left")  # a hang guard
        assert "anyone who can reach port" in err and "can watch" in err and "Traceback" not in err
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    with socket.socket() as sock:  # the port is free again
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(("127.0.0.1", port))

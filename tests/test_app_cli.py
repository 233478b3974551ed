"""`cpg-dashboard` on the command line: bad input, a busy port, loopback by default, Ctrl-C."""

from __future__ import annotations

import json
import signal
import socket
import subprocess
import sys
import time
import urllib.request



from conftest import ROOT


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


def test_cli_serves_warns_off_loopback_and_stops_on_ctrl_c():
    from app.server import free_port, is_loopback

    assert is_loopback("127.0.0.1") and is_loopback("::1") and is_loopback("localhost")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.4")
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "app", "--host", "0.0.0.0", "--port", str(port)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = ""
        deadline = time.time() + 60
        while "serving" not in line and time.time() < deadline:
            line = proc.stdout.readline()
        urls = [w for w in line.split() if w.startswith("http://")]
        assert "0.0.0.0" not in line and urls[0] == f"http://127.0.0.1:{port}"  # usable addresses, not 0.0.0.0
        for url in urls:  # each an address of this machine
            with urllib.request.urlopen(url + "/", timeout=10) as page:
                assert page.status == 200
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=20) == 0
        err = proc.stderr.read()
        assert "anyone who can reach port" in err and "Traceback" not in err
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    with socket.socket() as sock:  # the port is free again
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(("127.0.0.1", port))

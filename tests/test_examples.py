"""Every script in examples/ runs on the public API and prints what it promises."""

import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path


from conftest import require

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def _run(name: str, *args: str, timeout: float = 300) -> str:
    out = subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=ROOT, capture_output=True,
                         text=True, timeout=timeout)
    assert out.returncode == 0, out.stderr[-2000:]
    return out.stdout


def test_every_example_is_tested():
    tested = {"01_simulate_and_classify.py", "02_transition_strategies.py", "03_go1_headless.py",
              "04_minimal_dashboard.py"}
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_01_simulate_and_classify():
    out = _run("01_simulate_and_classify.py")
    for gait in ("walk", "trot", "pace", "bound", "pronk"):
        assert f"label {gait}" in out  # each gait of Table "gait parameter" is recognised


def test_02_transition_strategies():
    out = _run("02_transition_strategies.py").splitlines()
    assert len(out) == 4
    assert out[0].startswith("Switch") and out[0].endswith("failure")
    assert out[3].startswith("Wait & Power Pair") and "(F(x1) = 0.580)" in out[3] and out[3].endswith("success")


def test_03_go1_headless():
    require("robots.engine.pybullet")
    out = _run("03_go1_headless.py", "--duration", "8")
    assert "fell: False" in out and "network reads trot" in out
    assert "verdict success" in out


def test_04_minimal_dashboard_serves_the_page():
    require("viser")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen([sys.executable, str(EXAMPLES / "04_minimal_dashboard.py"), "--port", str(port),
                             "--seconds", "8"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline, page = time.time() + 60, ""
        while time.time() < deadline and not page:
            try:
                page = urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2).read().decode()
            except OSError:
                time.sleep(0.2)
        assert "<html" in page.lower()
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr[-2000:]
    assert "of walk; fell: False" in stdout

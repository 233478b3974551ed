"""Benchmark of the dashboard: start-up (cold and warm cache), real-time factor, scene and
plot update rates, command latency, fast joint update against ViserUrdf.update_cfg.

    python bench/bench_app.py [--seconds 20] [--browser] [--mapping fitted] [--memory 600]
    python bench/bench_app.py --live-map 3 [--browser-niceness 0]

--live-map N: the issue 11 number, a 128-command live map of walk -> trot after a gamma step
on the page's slider (one browser attached): the time to the finished map and the shown RTF
meanwhile, beside a baseline of the same steps with the live map off, in the same run.
--browser-niceness N puts every Chromium thread at niceness N (Chromium run as root raises its
browser and GPU processes to -8, above the dashboard's physics thread; a user's cannot).

With --browser a headless Chromium (Debian's /usr/bin/chromium) is attached while the
rates are measured, as in the issue's "one browser attached". --memory N runs the
dashboard N seconds (with the browser if --browser) and prints the server's resident
memory every N/10 s. --load K starts K processes that spin on the CPU for the whole
run (another job on this shared 2-core machine). With --browser the slider latency is
a keyboard step on the page's gamma slider until the network has the new value;
without, a command put straight into the queue. Figures are printed; nothing is asserted.

RTF: simulated seconds over wall seconds in the last 2 s (loop.rtf(), what the page
shows), sampled every 0.5 s; "overall" is simulated over wall time of the whole run.
"""

from __future__ import annotations

import argparse
import collections
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np



RECORD_SENDS_JS = """
(() => {
  const post = Worker.prototype.postMessage;
  window.__cpg8Sends = [];
  Worker.prototype.postMessage = function (...args) {
    const m = args[0];
    const kind = m && typeof m === "object" ? String((m.message && m.message.type) || m.type || "") : "";
    window.__cpg8Sends.push([performance.timeOrigin + performance.now(), kind]);
    if (window.__cpg8Sends.length > 200) window.__cpg8Sends.shift();
    return post.apply(this, args);
  };
})();
"""
"""Page script: the wall time (ms since the epoch) and type of each message the page
hands to viser's websocket worker (viser's client keeps its websocket in a Web Worker)."""

FRAME_RATE_JS = """() => new Promise(r => { let n = 0; const t0 = performance.now();
  function f() { n++; if (performance.now() - t0 < 3000) requestAnimationFrame(f);
                 else r(n / ((performance.now() - t0) / 1000)); }
  requestAnimationFrame(f); })"""
"""Page script: animation frames drawn per second over 3 s."""


def bench_cache() -> None:
    from app.view import cached_urdf, load_urdf

    tmp = Path(tempfile.mkdtemp(prefix="cpg8-bench-"))
    try:
        t = time.perf_counter()
        path = cached_urdf(tmp)
        cold = time.perf_counter() - t
        t = time.perf_counter()
        load_urdf(path)
        load = time.perf_counter() - t
        t = time.perf_counter()
        cached_urdf(tmp)
        warm = time.perf_counter() - t
        size = sum(f.stat().st_size for f in path.parent.rglob("*.glb"))
        print(f"mesh cache: cold build {cold:.2f} s, warm lookup {warm * 1000:.1f} ms, "
              f"URDF load from GLB {load:.2f} s, {size / 1e6:.2f} MB of GLB")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def bench_command_startup() -> None:
    """``python -m app`` to a served page (HTTP 200 after the "serving" line; the robot is
    in the scene before the line is printed), warm and with an empty mesh cache."""
    import subprocess
    import sys
    import urllib.request

    from app.server import free_port

    root = Path(__file__).resolve().parent.parent
    for label, cache in (("warm", None), ("cold mesh cache", tempfile.mkdtemp(prefix="cpg8-cold-"))):
        env = dict(os.environ)
        if cache is not None:
            env["XDG_CACHE_HOME"] = cache
        port = free_port()
        t = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "app", "--port", str(port)], cwd=root, env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        try:
            line = ""
            while "serving" not in line:
                line = proc.stdout.readline()
                if not line and proc.poll() is not None:
                    raise RuntimeError("the dashboard ended before serving")
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=30) as page:
                page.read()
            print(f"command -> served page ({label}): {time.perf_counter() - t:.2f} s")
        finally:
            proc.terminate()
            proc.wait(timeout=20)
            if cache is not None:
                shutil.rmtree(cache, ignore_errors=True)


def bench_joints() -> None:
    import viser

    from app.view import cached_urdf, load_urdf
    from app.view import RobotView
    from app.server import free_port

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        view = RobotView(server, load_urdf(cached_urdf()))
        q = np.random.default_rng(0).uniform(-1, 1, 12)
        n = 300
        t = time.perf_counter()
        for i in range(n):
            view.set_joints(dict(zip(view.joint_names, q + 1e-3 * i)))
        fast = (time.perf_counter() - t) / n
        t = time.perf_counter()
        for i in range(n // 3):
            view.urdf.update_cfg(q + 1e-3 * i)
        slow = (time.perf_counter() - t) / (n // 3)
        print(f"joint update: fast {fast * 1000:.2f} ms, update_cfg {slow * 1000:.2f} ms, ratio {slow / fast:.1f}x")
    finally:
        server.stop()


def rss_mb() -> float:
    """Current resident memory of this process (not the peak)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def _gamma_page(dashboard, chromium):
    """A page on ``dashboard`` with the robot drawn and the Network tab's gamma slider (the
    paper's -0.6) focused for keyboard steps."""
    page = chromium.new_page(viewport={"width": 1400, "height": 900})
    page.add_init_script(RECORD_SENDS_JS)
    page.goto(dashboard.url)
    page.get_by_text("Gait seen:").first.wait_for(timeout=120_000)
    page.locator("canvas").first.wait_for(timeout=120_000)
    page.get_by_role("tab", name="Network").click(force=True, no_wait_after=True, timeout=60_000)
    slider = page.locator('[role="slider"][aria-valuenow="-0.6"]').first
    slider.focus(timeout=60_000)
    return page, slider


MAP_COMMANDS = 128
"""The issue's number: a 128-command map for walk -> trot within 5 s of a slider change, the
shown real-time factor at or above 0.98 meanwhile."""


def descendants() -> dict[int, str]:
    """The processes started by this process (its descendants in /proc): pid -> executable."""
    parents, exes = {}, {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as fh:
                    parents[int(d)] = int(fh.read().rsplit(")", 1)[1].split()[1])
                exes[int(d)] = os.readlink(f"/proc/{d}/exe")
            except OSError:
                continue
    me, found = os.getpid(), {}
    for pid, exe in exes.items():
        up = pid
        while up > 1 and up != me:
            up = parents.get(up, 1)
        if up == me and pid != me:
            found[pid] = os.path.basename(exe)
    return found


def browser_threads() -> list[int]:
    """Thread ids of the Chromium processes started by this process."""
    tids = []
    for pid, exe in descendants().items():
        if "chrom" in exe:
            try:
                tids += [int(t) for t in os.listdir(f"/proc/{pid}/task")]
            except OSError:
                continue
    return tids


def _cpu_s(stat_path: str) -> float:
    """utime + stime of a /proc stat file, in seconds (0 if it is gone)."""
    try:
        with open(stat_path) as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def cpu_seconds(physics_tid: int) -> dict[str, float]:
    """CPU seconds so far of the physics thread, the rest of this process, the map worker
    (python children), the browser (Chromium children), Playwright's driver and the whole machine (/proc/stat,
    every core's non-idle time): read twice, the differences say who had the cores."""
    me = _cpu_s("/proc/self/stat")
    physics = _cpu_s(f"/proc/self/task/{physics_tid}/stat")
    out = {"physics thread": physics, "server, other threads": me - physics, "map worker": 0.0, "browser": 0.0,
           "playwright driver": 0.0}
    for pid, exe in descendants().items():
        group = "browser" if "chrom" in exe else "map worker" if exe.startswith("python") else "playwright driver"
        out[group] += _cpu_s(f"/proc/{pid}/stat")
    with open("/proc/stat") as fh:
        cpu = [int(v) for v in fh.readline().split()[1:]]
    tick = os.sysconf("SC_CLK_TCK")
    out["machine"] = (sum(cpu[:7]) - cpu[3] - cpu[4]) / tick  # user, nice, system, irq, softirq
    out["steal"] = cpu[7] / tick  # the hypervisor ran something else on these cores
    return out


def set_browser_niceness(niceness: int) -> int:
    """Every thread of the attached Chromium at ``niceness`` (Linux niceness is per thread);
    returns how many were set. Chromium run as root raises its browser and GPU processes to
    niceness -8, which a user's browser cannot; this puts them where a user's would be."""
    n = 0
    for tid in browser_threads():
        try:
            os.setpriority(os.PRIO_PROCESS, tid, niceness)
            n += 1
        except OSError:
            pass
    return n


def bench_live_map(changes: int, mapping: str = "fitted", browser_niceness: int | None = None) -> None:
    """A gamma step on the page's slider, then the time until the live map of walk -> trot has
    MAP_COMMANDS command times for the new gamma, and the shown RTF (every 0.25 s) meanwhile;
    the same slider steps with the live map off as the baseline, in the same run, one browser
    attached to each dashboard in turn."""
    from playwright.sync_api import sync_playwright

    from app.protocol import commands as cmd
    from app.protocol import Settings
    from app.screenshot import CHROMIUM, CHROMIUM_ARGS
    from app.server import Dashboard, free_port

    results = {}
    with sync_playwright() as pw:
        chromium = pw.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS), headless=True)
        try:
            for live in (True, False):
                dashboard = Dashboard(Settings(mapping=mapping), port=free_port(), log=lambda line: None,
                                      live_intervals=live).start()
                try:
                    loop = dashboard.loop
                    page, slider = _gamma_page(dashboard, chromium)
                    if browser_niceness is not None:
                        print(f"Chromium threads set to niceness {browser_niceness}: "
                              f"{set_browser_niceness(browser_niceness)}")
                    dashboard.commands.put(cmd.SetProbe("trot"))
                    page.get_by_text("Gait seen: walk").first.wait_for(timeout=120_000)
                    times, previews, rtfs = [], [], []
                    cores = collections.Counter()  # CPU seconds of each group over the changes
                    wall_s = 0.0
                    window_s = 12.0  # the baseline's sampling span after a change (live: until the map is done)
                    for k in range(changes):
                        gamma_before = loop.sim.network.couplings.gamma
                        cpu0 = cpu_seconds(loop._thread.native_id)
                        page.keyboard.press("ArrowRight" if k % 2 == 0 else "ArrowLeft")
                        t0 = time.perf_counter()
                        preview_s = float("nan")
                        while time.perf_counter() - t0 < 120.0:
                            time.sleep(0.1)
                            if browser_niceness is not None:  # threads Chromium started since
                                set_browser_niceness(browser_niceness)
                            rtfs.append(loop.rtf())
                            gamma = loop.sim.network.couplings.gamma
                            p = loop.handover.intervals
                            if live and p is not None and p.outcome_map is not None and gamma != gamma_before \
                                    and p.request.couplings.gamma == gamma and p.outcome_map.n_trials >= MAP_COMMANDS:
                                if p.preview:
                                    preview_s = preview_s if preview_s == preview_s else time.perf_counter() - t0
                                    continue
                                times.append(time.perf_counter() - t0)
                                previews.append(preview_s)
                                break
                            if not live and time.perf_counter() - t0 >= window_s:
                                break
                        else:
                            times.append(float("nan"))
                        wall_s += time.perf_counter() - t0
                        cores.update({k: v - cpu0[k] for k, v in cpu_seconds(loop._thread.native_id).items()})
                    results[live] = (np.array(times), np.array(previews), np.array([r for r in rtfs if np.isfinite(r)]),
                                     {k: v / wall_s for k, v in cores.items()})
                    page.close()
                finally:
                    dashboard.stop()
        finally:
            chromium.close()
    (times, previews, rtf_live, cores_live), (_, _, rtf_base, cores_base) = results[True], results[False]
    niceness = "as Chromium sets it" if browser_niceness is None else f"at niceness {browser_niceness}"
    print(f"live map, walk -> trot, {MAP_COMMANDS} commands after a gamma step on the page (one browser {niceness}, "
          f"mapping {mapping}, {changes} steps):")
    print(f"  slider step -> the {MAP_COMMANDS}-command preview (1 ms step): median {np.nanmedian(previews):.2f} s, "
          f"max {np.nanmax(previews):.2f} s (each: {', '.join(f'{t:.2f}' for t in previews)})")
    print(f"  slider step -> the exact {MAP_COMMANDS}-command map (the live 0.1 ms step): median "
          f"{np.nanmedian(times):.2f} s, max {np.nanmax(times):.2f} s (each: {', '.join(f'{t:.2f}' for t in times)})")
    print(f"  shown RTF meanwhile: min {rtf_live.min():.3f}, median {np.median(rtf_live):.3f}; "
          f"baseline, live map off, same steps: min {rtf_base.min():.3f}, median {np.median(rtf_base):.3f}; "
          f"ratio of medians {np.median(rtf_live) / np.median(rtf_base):.3f}")
    for name, cores in (("live map", cores_live), ("baseline", cores_base)):
        ours = sum(v for k, v in cores.items() if k not in ("machine", "steal"))
        shares = ", ".join(f"{k} {v:.2f}" for k, v in cores.items() if k not in ("machine", "steal"))
        print(f"  cores used, {name}: {shares}; the machine {cores['machine']:.2f} of {os.cpu_count()} "
              f"(other processes {cores['machine'] - ours:.2f}), stolen by the hypervisor {cores['steal']:.2f}")


def bench_live(seconds: float, browser: bool, mapping: str = "fitted", memory: bool = False) -> None:
    from app.protocol import commands as cmd
    from app.protocol import Settings
    from app.server import Dashboard, free_port

    t0 = time.perf_counter()
    dashboard = Dashboard(Settings(mapping=mapping), port=free_port(), log=lambda line: None).start()
    ready = time.perf_counter() - t0
    pw = chromium = gamma_slider = None
    page_s = float("nan")
    try:
        if browser:
            from playwright.sync_api import sync_playwright

            pw = sync_playwright().start()
            from app.screenshot import CHROMIUM, CHROMIUM_ARGS

            chromium = pw.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS), headless=True)
            page, gamma_slider = _gamma_page(dashboard, chromium)
            page_s = time.perf_counter() - t0
        loop = dashboard.loop
        time.sleep(2.0)
        f0, p0, s0, w0 = loop.publisher.pose_pushes, loop.publisher.plot_pushes, loop.sim.t_s, time.perf_counter()
        timings0 = dict(loop.timings_s)
        dropped0 = loop.clock.dropped_s
        loop.applied_log.clear()
        rss0 = rss_mb()
        rss_series = [(0.0, rss0)]
        rtfs = []
        lags = []
        latencies = []
        send_latencies = []
        page_latencies = []
        frame_rate = page.evaluate(FRAME_RATE_JS) if gamma_slider is not None else float("nan")
        deadline = w0 + seconds
        next_rss = w0 + seconds / 10
        k = 0
        while time.perf_counter() < deadline:
            time.sleep(0.5)
            if memory and time.perf_counter() >= next_rss:
                rss_series.append((time.perf_counter() - w0, rss_mb()))
                next_rss += seconds / 10
            rtfs.append(loop.rtf())
            lags.append(loop.clock.lag_s())
            before = loop.sim.network.couplings.gamma
            t_put, press_epoch_s = time.perf_counter(), time.time()
            if gamma_slider is not None:  # the page's slider, one keyboard step (0.01)
                page.keyboard.press("ArrowRight" if k % 2 == 0 else "ArrowLeft")
            else:
                gamma = -0.55 if before == -0.6 else -0.6
                dashboard.commands.put(cmd.SetCouplings({"alpha": -0.15, "beta": -0.15, "gamma": gamma, "delta": -0.1}))
            while loop.sim.network.couplings.gamma == before and time.perf_counter() - t_put < 2.0:
                time.sleep(0.0005)
            # Applied time from the loop's log (Playwright's press returns only once the
            # page has handled the key, which can be after the network already has it).
            applied = [a for _, a, name in list(loop.applied_log) if name == "SetCouplings" and a >= t_put]
            latencies.append((applied[0] if applied else time.perf_counter()) - t_put)
            if gamma_slider is not None and applied:
                # Split at the page handing the slider's update to its websocket worker.
                applied_epoch_s = press_epoch_s + (applied[0] - t_put)
                sends = page.evaluate("() => window.__cpg8Sends")
                posted = [v / 1000.0 for v, kind in sends if "Gui" in kind and v / 1000.0 >= press_epoch_s - 0.005]
                if posted:
                    page_latencies.append(posted[0] - press_epoch_s)
                    send_latencies.append(applied_epoch_s - posted[0])
            k += 1
        wall = time.perf_counter() - w0
        sim = loop.sim.t_s - s0
        rss1 = rss_mb()
        server_latency = np.array(loop.latencies_s)
        rtfs = np.array([r for r in rtfs if np.isfinite(r)])
        print(f"{'with' if browser else 'without'} browser, mapping {mapping}, {wall:.1f} s wall:")
        print(f"  start-up: dashboard ready {ready:.2f} s" + (f", page with robot {page_s:.2f} s" if browser else ""))
        print(f"  real-time factor: overall {sim / wall:.3f}; shown (2 s window) min {rtfs.min():.3f}, "
              f"median {np.median(rtfs):.3f}; lag behind the clock (2 s max, shown) median "
              f"{np.nanmedian(lags) * 1000:.0f} ms, max {np.nanmax(lags) * 1000:.0f} ms")
        print(f"  scene updates {(loop.publisher.pose_pushes - f0) / wall:.1f} Hz, plot updates {(loop.publisher.plot_pushes - p0) / wall:.1f} Hz")
        how = "page slider key press -> applied in the network" if gamma_slider is not None else "put -> applied in the network"
        print(f"  slider change -> network ({how}): median {np.median(latencies) * 1000:.1f} ms, "
              f"max {np.max(latencies) * 1000:.1f} ms ({len(latencies)} changes); command put -> applied in the loop: "
              f"median {np.median(server_latency) * 1000:.1f} ms, max {np.max(server_latency) * 1000:.1f} ms")
        if send_latencies:
            print(f"    of which key press -> the page hands the update to its websocket worker: median "
                  f"{np.median(page_latencies) * 1000:.1f} ms, max {np.max(page_latencies) * 1000:.1f} ms "
                  f"(the page drew {frame_rate:.1f} frames/s)")
            print(f"    and handed over -> applied in the network (websocket, viser, loop): median "
                  f"{np.median(send_latencies) * 1000:.1f} ms, max {np.max(send_latencies) * 1000:.1f} ms "
                  f"({len(send_latencies)} of {len(latencies)} changes matched)")
        busy = {k: (loop.timings_s[k] - timings0[k]) / wall for k in timings0}
        print("  thread time per wall second: " + ", ".join(f"{k} {v * 100:.1f} %" for k, v in busy.items())
              + f"; stalls dropped {loop.clock.dropped_s - dropped0:.2f} s")
        print(f"  resident memory {rss0:.0f} MB -> {rss1:.0f} MB over the run")
        if memory:
            print("  resident memory (s, MB): " + ", ".join(f"({t:.0f}, {m:.0f})" for t, m in rss_series + [(wall, rss1)]))
    finally:
        if chromium is not None:
            chromium.close()
        if pw is not None:
            pw.stop()
        dashboard.stop()


def _spin(stop) -> None:
    while not stop.is_set():
        sum(range(10_000))


def start_load(processes: int):
    """K processes spinning on the CPU until the returned event is set."""
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    stop = ctx.Event()
    workers = [ctx.Process(target=_spin, args=(stop,), daemon=True) for _ in range(processes)]
    for w in workers:
        w.start()
    return stop, workers


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--browser", action="store_true", help="attach headless Chromium")
    parser.add_argument("--mapping", choices=("linear", "fitted", "top_layer"), default="fitted")
    parser.add_argument("--memory", type=float, default=None, help="only the memory run, this many seconds")
    parser.add_argument("--live-only", action="store_true", help="skip the cache and joint benchmarks")
    parser.add_argument("--load", type=int, default=0, help="processes spinning on the CPU during the run")
    parser.add_argument("--browser-niceness", type=int, default=None, metavar="N",
                        help="with --live-map: every Chromium thread at this niceness (as root Chromium raises "
                             "its GPU and browser processes to -8)")
    parser.add_argument("--live-map", type=int, default=None, metavar="N",
                        help="only the live map benchmark: N gamma steps with the map on, then off (baseline)")
    args = parser.parse_args()
    if not 0 <= args.load <= 8:
        parser.error(f"--load {args.load}: allowed range is [0, 8]")
    if not 2.0 <= args.seconds <= 3600.0:
        parser.error(f"--seconds {args.seconds}: allowed range is [2, 3600]")
    if args.live_map is not None and not 1 <= args.live_map <= 20:
        parser.error(f"--live-map {args.live_map}: allowed range is [1, 20]")
    if args.memory is not None and not 10.0 <= args.memory <= 3600.0:
        parser.error(f"--memory {args.memory}: allowed range is [10, 3600]")
    os.environ.setdefault("PYTHONWARNINGS", "ignore")
    stop, workers = start_load(args.load)
    if args.load:
        print(f"{args.load} process(es) spinning on the CPU during the run")
    try:
        run(args)
    finally:
        stop.set()
        for w in workers:
            w.join(5)


def run(args) -> None:
    if args.live_map is not None:
        bench_live_map(args.live_map, mapping=args.mapping, browser_niceness=args.browser_niceness)
        return
    if args.memory is not None:
        bench_live(args.memory, browser=args.browser, mapping=args.mapping, memory=True)
        return
    if not args.live_only:
        bench_cache()
        bench_command_startup()
        bench_joints()
    bench_live(args.seconds, browser=False, mapping=args.mapping)
    if args.browser:
        bench_live(args.seconds, browser=True, mapping=args.mapping)


if __name__ == "__main__":
    main()

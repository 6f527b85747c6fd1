"""Many clients editing one workbench at once (issue 8).

A real ``workbench serve SCENE.yaml --light`` process and five real websocket clients
(:class:`ViserClient` of benchmarks/viser_client.py: viser's own wire protocol, the messages a
browser tab sends and receives, without rendering). Each client edits its own control — the
target position, three gain sliders and the obstacle's centre — at 20 edits/s, 100 edits/s in
total, for ``duration_s`` (20 s). Meanwhile a monitor samples the server's RSS and, every two seconds,
connects a fresh client and times how long it takes to get the whole scene (connect to the
end of viser's replay) and the page over HTTP. Afterwards:

- the newest edit must have won: a fresh client sees every control at its client's last
  value, the served file holds them all, and the plot data the clients got last is that of
  the final scene (simulated here, the same engine: equal to 1e-9);
- the latency from the very last edit to its plot data arriving at the client that sent it;
- that the server kept drawing while the edits came: every client saw results drawn (the tool's
  path redrawn) in each half of the window, never more than :data:`REDRAW_GAP_MAX_S` apart
  (:func:`redraw_faults`).

``run() -> dict`` returns the figures; as a script it prints them:

    .venv/bin/python benchmarks/load_clients.py [--seconds 20] [--rate 100] [--clients 5]

:class:`ViserClient` (imported here, so ``load_clients.ViserClient`` is it) is also the "real client"
of tests/test_kill_server.py and tests/test_robustness_uploads.py.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path
from typing import Any, NamedTuple

if __package__ in (None, ""):  # run as a script from anywhere
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from benchmarks.viser_client import PATH_NODE, ViserClient

ROOT = Path(__file__).resolve().parents[1]


# ============================================================================ the clients' results


class RedrawStream(NamedTuple):
    """The results one client saw drawn while the edits came (``t0`` to ``t_stop``)."""

    count: int  # redraws in the window
    per_half: tuple[int, int]  # in its first and second half
    gap_max_s: float  # the longest time without one, from t0 to the first and from the last to t_stop


def redraw_stream(times: list[float], t0: float, t_stop: float) -> RedrawStream:
    """``times`` (monotonic s) of a client's redraws, as a :class:`RedrawStream` over ``t0``..``t_stop``."""
    if not t_stop > t0:
        raise ValueError(f"the window must have a length, got {t0} .. {t_stop}")
    inside = sorted(t for t in times if t0 <= t <= t_stop)
    edges = [t0, *inside, t_stop]
    middle = 0.5 * (t0 + t_stop)
    late = sum(1 for t in inside if t >= middle)
    return RedrawStream(len(inside), (len(inside) - late, late), max(b - a for a, b in zip(edges, edges[1:])))


REDRAW_GAP_MAX_S = 5.0  # s without a result drawn while edits come (3.86-4.78 s idle on 2 cores since the rate figures: docs/CI.md § load-test-redraw-gap)
HALVES = ("first", "second")


def redraw_faults(streams: list[RedrawStream], gap_max_s: float = REDRAW_GAP_MAX_S) -> list[str]:
    """What says that the server stopped drawing while the edits came, client by client: a half
    of the window without a result drawn, or a gap longer than ``gap_max_s``. Empty: it kept
    drawing. A count of redraws would not say it (a server that draws a few at the start and
    then stops has a count); nor would a rate (a loaded machine draws fewer)."""
    faults = []
    for k, r in enumerate(streams):
        faults += [f"client {k}: no result drawn in the {HALVES[i]} half of the edits"
                   for i, n in enumerate(r.per_half) if n == 0]
        if r.gap_max_s > gap_max_s:
            faults.append(f"client {k}: {r.gap_max_s:.2f} s without a result drawn while the edits came "
                          f"(at most {gap_max_s} s)")
    return faults


def strip_playhead(arrays) -> tuple[np.ndarray, ...]:
    """A plot's arrays without the playhead's two rows and its series (see workbench.plots)."""
    marker = np.asarray(arrays[-1])
    rows = np.flatnonzero(~np.isnan(marker))
    return tuple(np.delete(np.asarray(a), rows) for a in arrays[:-1])


def same_plot(received, expected, tol: float = 1e-9) -> bool:
    got = strip_playhead(received)
    if len(got) != len(expected):
        return False
    for a, b in zip(got, expected):
        if a.shape != b.shape or not np.allclose(a, b, rtol=0.0, atol=tol, equal_nan=True):
            return False
    return True


# ============================================================================ the server process


def workbench_command() -> list[str]:
    exe = Path(sys.executable).with_name("workbench")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "workbench.cli"]


class ServerProcess:
    """``workbench serve SCENE --port P`` in light mode, its URL read from its output."""

    def __init__(self, scene_path: str | Path | None, port: int = 0, extra: tuple[str, ...] = (),
                 timeout: float = 90.0):
        env = dict(os.environ, WORKBENCH_TEST_MODE="1", PYTHONUNBUFFERED="1")
        args = [*workbench_command(), "serve", *([str(scene_path)] if scene_path is not None else []),
                "--port", str(port), *extra]
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                                     cwd=str(ROOT))
        self.pid = self.proc.pid
        self.lines: list[str] = []
        self.url: str | None = None
        self._got_url = threading.Event()
        self._drain = threading.Thread(target=self._read_output, daemon=True)  # a full pipe would block it
        self._drain.start()
        if not self._got_url.wait(timeout) or self.url is None:
            self.kill()
            raise RuntimeError("the workbench did not start:\n" + "".join(self.lines[-40:]))
        self.port = int(self.url.rsplit(":", 1)[1])

    def _read_output(self) -> None:
        for line in self.proc.stdout:
            self.lines.append(line)
            m = re.search(r"workbench: (http://[\w.\[\]:-]+:\d+)", line)
            if m and self.url is None:
                self.url = m.group(1)
                self._got_url.set()
        self._got_url.set()

    def rss_mb(self) -> float:
        return rss_mb(self.pid)

    def stop(self, timeout: float = 20.0) -> int | None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.kill()
        return self.proc.returncode

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(10)

    def __enter__(self) -> ServerProcess:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


# ============================================================================ the load


CONTROLS = (  # (label, GUI message type, how a value is drawn); one per client, 5 clients
    ("Position (m)", "GuiVector3Message", lambda r: (0.6 + r.uniform(-0.12, 0.12), r.uniform(-0.15, 0.15),
                                                     0.2 + r.uniform(-0.05, 0.1))),
    ("v_des (m/s)", "GuiSliderMessage", lambda r: r.uniform(0.08, 0.4)),
    ("alpha_phi (1/s)", "GuiSliderMessage", lambda r: r.uniform(3.0, 30.0)),
    ("alpha_obs (m/s²)", "GuiSliderMessage", lambda r: r.uniform(10.0, 150.0)),
    ("Centre (m)", "GuiVector3Message", lambda r: (0.5 + r.uniform(-0.05, 0.05), -0.1 + r.uniform(-0.05, 0.05),
                                                   0.15)),
)


def apply_edit(scene, label: str, value: Any):
    """The scene after one edit of a control of CONTROLS, as the workbench makes it."""
    from workbench import edits

    if label == "Position (m)":
        return edits.move_target(scene, position=value)
    if label == "Centre (m)":
        return edits.move_obstacle(scene, 0, position=value)
    return edits.set_gain(scene, label.split(" ")[0], value)


def _final_scene(base, last: dict[str, Any]):
    """The base scene with every control at its last sent value."""
    scene = base
    for label, value in last.items():
        scene = apply_edit(scene, label, value)
    return scene


def run(duration_s: float = 20.0, rate_hz: float = 100.0, n_clients: int = 5, seed: int = 8,
        verbose: bool = False) -> dict:
    """Load the workbench with ``n_clients`` editing at ``rate_hz`` in total; returns the figures."""
    import scenes
    from workbench import plots

    if not 1 <= n_clients <= len(CONTROLS):
        raise ValueError(f"1 to {len(CONTROLS)} clients")
    say = print if verbose else (lambda *a, **k: None)
    folder = Path(tempfile.mkdtemp(prefix="load-clients-"))
    path = folder / "scene.yaml"
    shutil.copy(scenes.bundled_path("default"), path)
    base = scenes.load(path)
    server = ServerProcess(path)
    clients: list[ViserClient] = []
    try:
        say(f"server {server.url} (pid {server.pid})")
        clients = [ViserClient(server.url) for _ in range(n_clients)]
        for c in clients:
            if not c.replay_done.wait(60) or not c.wait(lambda c=c: c.verdict() != "" and "integrating" not in
                                                        c.verdict(), 60):
                raise RuntimeError("a client never got the scene and its first result")
        uuids = [clients[k].find(label, kind) for k, (label, kind, _) in enumerate(CONTROLS[:n_clients])]
        path_updates_before = clients[0].node_updates[PATH_NODE]
        rss_start = server.rss_mb()

        period = n_clients / rate_hz  # each client's interval; they are staggered
        t0 = time.monotonic() + 0.2
        t_end = t0 + duration_s
        sent = [0] * n_clients
        last: dict[str, Any] = {}
        last_time = [0.0] * n_clients
        late = [0.0] * n_clients  # the worst lag behind the schedule (s)
        stop = threading.Event()

        def editor(k: int) -> None:
            rng = random.Random(seed * 100 + k)
            label, _, draw = CONTROLS[k]
            i = 0
            while True:
                t_next = t0 + (i + k / n_clients) * period
                if t_next >= t_end:
                    return
                delay = t_next - time.monotonic()
                if delay > 0:
                    time.sleep(delay)  # the edit clock (a schedule, not a synchronisation)
                else:
                    late[k] = max(late[k], -delay)
                value = draw(rng)
                clients[k].set_value(uuids[k], value)
                last_time[k] = time.monotonic()
                last[label] = value
                sent[k] += 1
                i += 1

        rss_samples, connect_s, http_s = [rss_start], [], []
        rss_trace = []  # (s since the start, MB) every 5 s: bounded means flat

        def monitor() -> None:
            next_probe = time.monotonic() + 1.0
            next_trace = t0 + 5.0
            while not stop.wait(0.25):
                rss_samples.append(server.rss_mb())
                if time.monotonic() >= next_trace:
                    rss_trace.append((round(next_trace - t0), round(rss_samples[-1], 1)))
                    next_trace += 5.0
                if time.monotonic() >= next_probe:
                    next_probe += 2.0
                    t = time.monotonic()
                    with ViserClient(server.url, register=False) as fresh:
                        if fresh.replay_done.wait(30):
                            connect_s.append(fresh.t_replay_done - t)
                    t = time.monotonic()
                    with urllib.request.urlopen(server.url, timeout=30) as r:
                        r.read()
                    http_s.append(time.monotonic() - t)

        threads = [threading.Thread(target=editor, args=(k,), daemon=True) for k in range(n_clients)]
        mon = threading.Thread(target=monitor, daemon=True)
        mon.start()
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        t_stop = time.monotonic()
        k_last = int(np.argmax(last_time))
        t_last = last_time[k_last]
        say(f"sent {sum(sent)} edits in {t_stop - t0:.1f} s")

        # the newest edit must win: the final scene, simulated here, is what the plots show
        final = _final_scene(base, last)
        expected = plots.plot_data(scenes.simulate(final))["goal"]
        sender = clients[k_last]

        def arrived() -> float | None:
            for t, arrays in list(sender.plot_log):
                if t >= t_last and same_plot(arrays, expected):
                    return t
            return None

        sender.wait(lambda: arrived() is not None, 60)
        t_plot = arrived()
        stop.set()
        mon.join(60)
        # every client shows the final result
        all_final = all(c.wait(lambda c=c: bool(c.plot_log) and same_plot(c.plot_log[-1][1], expected), 30)
                        for c in clients)
        reruns_drawn = clients[0].node_updates[PATH_NODE] - path_updates_before
        stream = [redraw_stream(c.redraw_times, t0, t_stop) for c in clients]
        # a fresh client sees every control at its last value
        with ViserClient(server.url) as fresh:
            fresh.replay_done.wait(30)
            shown = {label: fresh.value(fresh.find(label, kind)) for label, kind, _ in CONTROLS[:n_clients]}
        gui_final = all(np.allclose(np.asarray(shown[label], dtype=float), np.asarray(last[label], dtype=float),
                                    rtol=0.0, atol=1e-12) for label in shown)

        # the served file follows (the saver writes the newest at once, or within its debounce)
        def file_final() -> bool:
            try:
                return scenes.load(path) == final
            except scenes.SceneError:
                return False

        deadline = time.monotonic() + 10
        while not file_final() and time.monotonic() < deadline:
            time.sleep(0.05)
        rss_end = server.rss_mb()
        result = {
            "load_clients": n_clients,
            "load_client_kind": "websocket (viser protocol, no rendering)",
            "load_seconds": round(t_stop - t0, 2),
            "load_edits_sent": sum(sent),
            "load_edits_per_s": round(sum(sent) / (t_stop - t0), 1),
            "load_send_lag_max_ms": round(1000 * max(late), 1),
            "load_reruns_drawn": reruns_drawn,
            "load_redraws_in_window_min": min(r.count for r in stream),
            "load_redraws_per_half_min": [min(r.per_half[i] for r in stream) for i in range(2)],
            "load_redraw_gap_max_s": round(max(r.gap_max_s for r in stream), 3),
            "load_redraw_times_s": [round(t - t0, 3) for t in clients[0].redraw_times if t0 <= t <= t_stop],
            "load_redraw_faults": redraw_faults(stream),
            "load_newest_edit_won": bool(t_plot is not None and all_final and gui_final and file_final()),
            "load_newest_plot_shown": t_plot is not None,
            "load_all_clients_final": bool(all_final),
            "load_gui_final": bool(gui_final),
            "load_file_final": bool(file_final()),
            "load_last_edit_to_plot_ms": round(1000 * (t_plot - t_last), 1) if t_plot is not None else None,
            "load_rss_start_mb": round(rss_start, 1),
            "load_rss_end_mb": round(rss_end, 1),
            "load_rss_max_mb": round(max(rss_samples), 1),
            "load_rss_every_5s_mb": [mb for t, mb in rss_trace if t <= duration_s],
            "load_fresh_connect_median_ms": round(1000 * statistics.median(connect_s), 1) if connect_s else None,
            "load_fresh_connect_max_ms": round(1000 * max(connect_s), 1) if connect_s else None,
            "load_fresh_connects": len(connect_s),
            "load_http_page_median_ms": round(1000 * statistics.median(http_s), 1) if http_s else None,
            "load_server_alive": server.proc.poll() is None,
            "load_client_errors": [repr(c.error) for c in clients if c.error is not None],
        }
        return result
    finally:
        for c in clients:
            c.close()
        server.stop()
        shutil.rmtree(folder, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seconds", type=float, default=20.0)
    p.add_argument("--rate", type=float, default=100.0, help="edits per second, all clients together")
    p.add_argument("--clients", type=int, default=5)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    result = run(args.seconds, args.rate, args.clients, verbose=not args.json)
    if args.json:
        print(json.dumps(result))
    else:
        width = max(map(len, result))
        for k, v in result.items():
            print(f"{k:<{width}}  {v}")
    return 0 if result["load_newest_edit_won"] and result["load_server_alive"] else 1


if __name__ == "__main__":
    sys.exit(main())

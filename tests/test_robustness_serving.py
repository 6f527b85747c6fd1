"""Robustness (issue 8), serving: the server listens on 127.0.0.1 unless ``--host`` says otherwise, and
(slow) a short run of benchmarks/load_clients.py: five clients editing at once, with the criterion
its redraws are judged by.
"""

from __future__ import annotations

import json
import socket
import time
import urllib.request
from pathlib import Path

import pytest
from polling import wait_for
from repo_modules import load_clients

from workbench.app import App

TIMEOUT = 30.0

# =============================================================================== 3. where the server listens


def _listening_addresses(port: int) -> list[str]:
    """The local addresses of the sockets listening on ``port`` (Linux: /proc/net/tcp, tcp6)."""
    import ipaddress

    found = []
    for table, width in (("/proc/net/tcp", 4), ("/proc/net/tcp6", 16)):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            address, port_hex = fields[1].split(":")
            if fields[3] == "0A" and int(port_hex, 16) == port:  # 0A: LISTEN
                raw = bytes.fromhex(address)
                raw = b"".join(raw[i:i + 4][::-1] for i in range(0, width, 4))  # 32-bit words, host order
                found.append(str(ipaddress.ip_address(raw)))
    return found


def _outside_address() -> str | None:
    """This machine's address on its network (not loopback), if it has one."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(("192.0.2.123", 9))  # no packet is sent: this only picks the outgoing interface
            address = s.getsockname()[0]
        except OSError:
            return None
    return None if address.startswith("127.") or address == "0.0.0.0" else address


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _http_status(host: str, port: int) -> int:
    with urllib.request.urlopen(f"http://{host}:{port}/", timeout=10) as r:
        return r.status


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="reads Linux's socket table")
def test_the_server_binds_loopback_by_default():
    lc = load_clients()
    port = _free_port()
    with lc.ServerProcess(None, port=port) as server:
        assert server.url == f"http://127.0.0.1:{server.port}"
        assert server.port >= port  # the port asked for, or the next free one
        assert _listening_addresses(server.port) == ["127.0.0.1"]
        assert _http_status("127.0.0.1", server.port) == 200
        outside = _outside_address()
        if outside is not None:
            with pytest.raises(OSError):  # refused: nothing listens there
                socket.create_connection((outside, server.port), timeout=5).close()


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="reads Linux's socket table")
def test_host_option_listens_on_every_interface():
    lc = load_clients()
    with lc.ServerProcess(None, port=_free_port(), extra=("--host", "0.0.0.0")) as server:
        assert _listening_addresses(server.port) == ["0.0.0.0"]
        assert _http_status("127.0.0.1", server.port) == 200
        outside = _outside_address()
        if outside is not None:
            assert _http_status(outside, server.port) == 200


# =============================================================================== 4. many clients


@pytest.mark.slow
@pytest.mark.load
def test_five_clients_editing_at_once():
    """benchmarks/load_clients.py, short: 5 websocket clients, 100 edits/s for 8 s. Marked ``load``: it
    runs one at a time with the browser tests (tests/conftest.py), not beside a software-rendering
    chromium, which held the last plot back 5–9 s on two cores (docs/CI.md § ci-browser-group)."""
    r = load_clients().run(duration_s=8.0)  # halves of 4 s: a fresh tab's replay (every 2 s) stalls less
    figures = json.dumps({k: v for k, v in r.items() if not isinstance(v, dict)})  # every figure, untruncated
    assert r["load_server_alive"] and not r["load_client_errors"], figures
    assert r["load_edits_sent"] >= 790, figures
    assert r["load_newest_edit_won"], figures  # which part missed
    # the server kept drawing while the edits poured in, for every client: results in each half of the
    # window, none more than REDRAW_GAP_MAX_S apart (a count passed a server that drew a few and then stopped)
    assert not r["load_redraw_faults"], figures
    assert r["load_last_edit_to_plot_ms"] < 5000, figures
    assert r["load_rss_end_mb"] - r["load_rss_start_mb"] < 200, r
    assert r["load_fresh_connects"] >= 1 and r["load_fresh_connect_max_ms"] < 5000


def test_the_redraw_criterion_on_given_streams():
    lc = load_clients()
    steady = lc.redraw_stream([0.3 * k for k in range(1, 27)], 0.0, 8.0)
    assert steady.count == 26 and steady.per_half == (13, 13) and steady.gap_max_s == pytest.approx(0.3)
    assert lc.redraw_faults([steady]) == []
    stalled = lc.redraw_stream([0.3, 0.6, 6.0, 7.9], 0.0, 8.0)  # drawing in both halves, 5.4 s without
    assert stalled.per_half == (2, 2) and stalled.gap_max_s == pytest.approx(5.4)
    stopped = lc.redraw_stream([0.1, 0.2, 0.3, 0.4, 0.5, 9.0], 0.0, 8.0)  # five, then none (9.0: after the window)
    assert stopped.count == 5 and stopped.per_half == (5, 0)
    assert lc.redraw_faults([steady, stalled, stopped]) == [
        "client 1: 5.40 s without a result drawn while the edits came (at most 5.0 s)",
        "client 2: no result drawn in the second half of the edits",
        "client 2: 7.50 s without a result drawn while the edits came (at most 5.0 s)"]
    with pytest.raises(ValueError, match="must have a length"):
        lc.redraw_stream([], 1.0, 1.0)


def test_the_redraw_criterion_fails_a_server_that_stops_drawing(monkeypatch):
    """The load test's criterion against a server broken on purpose: its runner hands on three
    results and drops every later one, while a client edits v_des at 50 edits/s for 3 s. The
    criterion must say so (the old one, two reruns drawn, passed it)."""
    lc = load_clients()
    with App(port=0, light=True, autoplay=False) as app:
        assert app.wait_results(1, TIMEOUT)
        draw, handed = app.runner._on_done, []

        def three_then_none(*args) -> None:
            if len(handed) < 3:
                handed.append(args[0])
                draw(*args)

        monkeypatch.setattr(app.runner, "_on_done", three_then_none)
        with lc.ViserClient(app.url) as client:
            assert client.replay_done.wait(TIMEOUT)
            slider = client.find("v_des (m/s)", "GuiSliderMessage")
            t0 = time.monotonic()
            for i in range(150):
                time.sleep(max(0.0, t0 + 0.02 * i - time.monotonic()))  # the edit clock
                client.set_value(slider, 0.1 + 0.001 * i)
            t_stop = time.monotonic()
            assert wait_for(lambda: len(handed) == 3), "the broken server drew fewer than three"
            stream = lc.redraw_stream(client.redraw_times, t0, t_stop)
    faults = lc.redraw_faults([stream])
    assert stream.count >= 2  # what the old criterion asked, and it had it
    assert "client 0: no result drawn in the second half of the edits" in faults, (stream, faults)

"""No lost work: SIGKILL the workbench in the middle of a series of edits.

A real ``workbench serve SCENE.yaml --port 0`` process (light mode) serves a copy of the
default scene in ``tmp_path``. Edits reach it over a real websocket from
:class:`benchmarks.load_clients.ViserClient`: the ``GuiUpdateMessage`` a browser tab sends when
a control changes (the target position, gain sliders, the obstacle's centre), after the camera
message with which viser registers a tab. A browser adds nothing on this path but rendering,
and would make each edit cost a frame of software WebGL.

An edit counts as *acknowledged* when the client has received the re-run's new tool path (the
server applied it, ran it and drew it). After the SIGKILL the scene file must load
(``scenes.load``: complete and valid, never a torn write) and equal the scene after some
prefix of the edits that holds all but at most the last edit the server got.
"""

from __future__ import annotations

import importlib.util
import os
import random
import shutil
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import scenes

ROOT = Path(__file__).resolve().parents[1]


def _load_clients():
    spec = importlib.util.spec_from_file_location("load_clients", ROOT / "benchmarks" / "load_clients.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("load_clients", module)
    spec.loader.exec_module(module)
    return module


lc = _load_clients()
TIMEOUT = 60.0


def _edits(n: int, seed: int) -> list[tuple[str, object]]:
    """n edits cycling over four controls, each with a value that changes the movement."""
    rng = random.Random(seed)
    labels = ("Position (m)", "v_des (m/s)", "Centre (m)", "alpha_obs (m/s²)")
    draws = {label: draw for label, _, draw in lc.CONTROLS}
    return [(labels[i % len(labels)], draws[labels[i % len(labels)]](rng)) for i in range(n)]


def _states(base, edits) -> list:
    """states[j]: the scene after the first j edits (states[0] is the base scene)."""
    states = [base]
    for label, value in edits:
        states.append(lc.apply_edit(states[-1], label, value))
    assert all(a != b for a, b in zip(states, states[1:])), "every edit must change the scene"
    return states


def _on_disk(path: Path, states: list) -> int:
    """The index of the state the file holds; fails when it is none of them."""
    scene = scenes.load(path)  # complete and valid
    matches = [j for j, s in enumerate(states) if s == scene]
    assert matches, f"the file holds no state of the edit series:\n{path.read_text()}"
    return matches[-1]


@pytest.fixture
def served(tmp_path):
    """(server, client, scene path, base scene) on a copy of the default scene."""
    path = tmp_path / "scene.yaml"
    shutil.copy(scenes.bundled_path("default"), path)
    base = scenes.load(path)
    server = lc.ServerProcess(path)
    client = None
    try:
        client = lc.ViserClient(server.url)
        assert client.replay_done.wait(TIMEOUT), "the client never got the scene"
        assert client.wait(lambda: client.node_updates["/path"] >= 1 or client.verdict().startswith("### reached"),
                           TIMEOUT), "no first result"
        yield server, client, path, base
    finally:
        if client is not None:
            client.close()
        server.kill()


def _send(client, uuids, edit) -> int:
    """Send one edit; returns the count of path updates before it (for :func:`_acked`)."""
    label, value = edit
    before = client.node_updates["/path"]
    client.set_value(uuids[label], value)
    return before


def _acked(client, before: int) -> bool:
    return client.wait(lambda: client.node_updates["/path"] > before, TIMEOUT)


def _uuids(client):
    return {label: client.find(label, kind) for label, kind, _ in lc.CONTROLS if label != "alpha_phi (1/s)"}


def _kill(server) -> None:
    os.kill(server.pid, signal.SIGKILL)
    server.proc.wait(10)
    assert server.proc.returncode == -signal.SIGKILL


@pytest.mark.parametrize("kill_after", [6, 7])  # the saver writes every second edit at once, holds back the other
def test_sigkill_after_an_acknowledged_edit_keeps_all_but_the_last(served, kill_after):
    """Edits one after another, each acknowledged; SIGKILL right after the ack of edit n (in
    the middle of the series): the file holds edit n or n - 1 (the saver may still be holding
    back a lone last edit for its debounce), and a restarted server serves it."""
    server, client, path, base = served
    edits = _edits(14, kill_after)
    states = _states(base, edits)
    uuids = _uuids(client)
    for n, edit in enumerate(edits[:kill_after], start=1):
        before = _send(client, uuids, edit)
        assert _acked(client, before), f"edit {n} was never acknowledged"
    _kill(server)
    j = _on_disk(path, states)
    assert kill_after - 1 <= j <= kill_after, f"the file holds {j} of the {kill_after} acknowledged edits"

    # no lost work: a new server opens the file as it was left, and edits on from there
    with lc.ServerProcess(path) as again, lc.ViserClient(again.url) as fresh:
        assert fresh.replay_done.wait(TIMEOUT)
        shown = np.asarray(fresh.value(fresh.find("Position (m)", "GuiVector3Message")))
        np.testing.assert_allclose(shown, states[j].target_position, rtol=0, atol=1e-12)
        v_des = fresh.value(fresh.find("v_des (m/s)", "GuiSliderMessage"))
        assert v_des == states[j].gains().flat()["v_des"]
        assert scenes.load(path) == states[j]


def test_sigkill_with_an_edit_in_flight(served):
    """The next edit is sent and the server killed at once, before its ack: the file holds all
    edits up to the last acknowledged one but at most it (n - 1), or that one (n), or the one in
    flight (n + 1) -- never an older state, never a torn or mixed one."""
    server, client, path, base = served
    edits = _edits(10, 2)
    states = _states(base, edits)
    uuids = _uuids(client)
    acked = 7
    for n, edit in enumerate(edits[:acked], start=1):
        assert _acked(client, _send(client, uuids, edit)), f"edit {n} was never acknowledged"
    _send(client, uuids, edits[acked])
    _kill(server)
    j = _on_disk(path, states)
    assert acked - 1 <= j <= acked + 1, f"the file holds {j} edits; {acked} were acknowledged, one was in flight"


def test_sigkill_during_a_burst_of_edits(served):
    """A burst as a dragged slider makes (no waiting for acks, ~200 edits/s); SIGKILL in the
    middle, while the saver is writing the newest edit at once: the file is still complete
    and valid and holds a state of the series, never a torn write; the newest edits acked
    before the burst are on it."""
    server, client, path, base = served
    edits = _edits(60, 3)
    states = _states(base, edits)
    uuids = _uuids(client)
    for n, edit in enumerate(edits[:4], start=1):
        assert _acked(client, _send(client, uuids, edit)), f"edit {n} was never acknowledged"
    t0 = time.monotonic()
    for k, edit in enumerate(edits[4:40]):
        delay = t0 + 0.005 * k - time.monotonic()
        if delay > 0:
            time.sleep(delay)  # the drag's pace, ~200 edits/s: a clock, not a wait for anything
        _send(client, uuids, edit)
    _kill(server)
    j = _on_disk(path, states)
    assert 3 <= j <= 40, f"the file holds {j} edits"
    leftovers = [p.name for p in path.parent.iterdir() if p.name != path.name]
    assert all(p.endswith(".tmp") for p in leftovers), leftovers  # at most a temporary file of a cut-off write

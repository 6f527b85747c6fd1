"""No lost work: SIGKILL the workbench in the middle of a series of edits.

A real ``workbench serve SCENE.yaml --port 0`` process (light mode) serves a copy of the
default scene in ``tmp_path``. Edits reach it over a real websocket from
:class:`benchmarks.load_clients.ViserClient`: the ``GuiUpdateMessage`` a browser tab sends when
a control changes (the target position, gain sliders, the obstacle's centre), after the camera
message with which viser registers a tab. A browser adds nothing on this path but rendering,
and would make each edit cost a frame of software WebGL.

An edit counts as *acknowledged* when the client has received the re-run's new tool path (the
server applied it, saved-marked it, ran it and drew it). The tests hold the server to what
workbench/saver.py promises, and to nothing more:

1. whole files: after a SIGKILL the file loads (``scenes.load``) and equals the scene after some
   prefix of the edits, and nothing but a temporary file is left beside it;
2. in order: the file never goes back to an older edit than it held before the kill;
3. only the newest waits: once the writer has caught up, the file holds all acknowledged
   edits but at most the newest. The server runs with ``--save-delay 3600`` so that the
   debounce never writes a lone edit during a test: a file that catches up did so by rule 3.

The saver makes no promise about *when* it catches up (a loaded machine may hold its fsync for
long), so the tests wait for that (:func:`_caught_up`, a poll with a generous timeout) before
they kill, instead of assuming that a write is done by the time an edit is acknowledged.
"""

from __future__ import annotations

import os
import random
import shutil
import signal
import time
from pathlib import Path

import numpy as np
import polling
import pytest
import repo_modules

import scenes

ROOT = Path(__file__).resolve().parents[1]


lc = repo_modules.load_clients()
TIMEOUT = 60.0
SAVE_ONLY_AT_A_SECOND_EDIT = ("--save-delay", "3600")  # no debounce write during a test (promise 3)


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


def _caught_up(path: Path, states: list, n: int) -> int:
    """Wait until the file holds edit n - 1 or n (all but at most the newest of n acknowledged
    edits: saver promise 3) and check on the way that it never went back (promise 2); returns
    which edit it holds. Fails after TIMEOUT: the writer never caught up."""
    held: list[int] = []

    def caught_up() -> bool:
        held.append(_on_disk(path, states))
        return held[-1] >= n - 1

    assert polling.wait_for(caught_up, TIMEOUT, 0.01), f"after {n} acknowledged edits the file holds {held[-1]}"
    assert held == sorted(held), f"the file went back to an older edit: {held}"
    assert held[-1] <= n, f"the file holds edit {held[-1]} of {n} sent"
    return held[-1]


@pytest.fixture
def served(tmp_path):
    """(server, client, scene path, base scene) on a copy of the default scene."""
    path = tmp_path / "scene.yaml"
    shutil.copy(scenes.bundled_path("default"), path)
    base = scenes.load(path)
    server = lc.ServerProcess(path, extra=SAVE_ONLY_AT_A_SECOND_EDIT)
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


@pytest.mark.parametrize("kill_after", [6, 7])  # the writer's catch-up leaves n or n - 1 on disk
def test_sigkill_after_acknowledged_edits_keeps_all_but_the_newest(served, kill_after):
    """Edits one after another, each acknowledged; after each, the file catches up to all but at
    most the newest (never going back); SIGKILL after edit n: the file is whole and holds what it
    held before the kill or newer, and a restarted server serves it."""
    server, client, path, base = served
    edits = _edits(14, kill_after)
    states = _states(base, edits)
    uuids = _uuids(client)
    held = 0
    for n, edit in enumerate(edits[:kill_after], start=1):
        before = _send(client, uuids, edit)
        assert _acked(client, before), f"edit {n} was never acknowledged"
        now = _caught_up(path, states, n)
        assert now >= held, f"the file went back from edit {held} to {now}"
        held = now
    _kill(server)
    j = _on_disk(path, states)
    assert held <= j <= kill_after, f"the file holds {j}; before the kill it held {held} of {kill_after}"

    # no lost work: a new server opens the file as it was left, and edits on from there
    with lc.ServerProcess(path) as again, lc.ViserClient(again.url) as fresh:
        assert fresh.replay_done.wait(TIMEOUT)
        shown = np.asarray(fresh.value(fresh.find("Position (m)", "GuiVector3Message")))
        np.testing.assert_allclose(shown, states[j].target_position, rtol=0, atol=1e-12)
        v_des = fresh.value(fresh.find("v_des (m/s)", "GuiSliderMessage"))
        assert v_des == states[j].gains().flat()["v_des"]
        assert scenes.load(path) == states[j]


def test_sigkill_with_an_edit_in_flight(served):
    """The next edit is sent and the server killed at once, before its ack: the file holds what
    it held before (all acknowledged edits but at most the newest) or newer, up to the one in
    flight -- never an older state, never a torn or mixed one."""
    server, client, path, base = served
    edits = _edits(10, 2)
    states = _states(base, edits)
    uuids = _uuids(client)
    acked = 7
    for n, edit in enumerate(edits[:acked], start=1):
        assert _acked(client, _send(client, uuids, edit)), f"edit {n} was never acknowledged"
    held = _caught_up(path, states, acked)
    _send(client, uuids, edits[acked])
    _kill(server)
    j = _on_disk(path, states)
    assert held <= j <= acked + 1, f"the file holds {j}; it held {held}, {acked} were acknowledged, one was in flight"


def test_sigkill_during_a_burst_of_edits(served):
    """A burst as a dragged slider makes (no waiting for acks, ~200 edits/s); SIGKILL in the
    middle, while the saver is writing: the file is still complete and valid and holds a state
    of the series no older than before the burst, never a torn write."""
    server, client, path, base = served
    edits = _edits(60, 3)
    states = _states(base, edits)
    uuids = _uuids(client)
    for n, edit in enumerate(edits[:4], start=1):
        assert _acked(client, _send(client, uuids, edit)), f"edit {n} was never acknowledged"
    held = _caught_up(path, states, 4)
    t0 = time.monotonic()
    for k, edit in enumerate(edits[4:40]):
        delay = t0 + 0.005 * k - time.monotonic()
        if delay > 0:
            time.sleep(delay)  # the drag's pace, ~200 edits/s: a clock, not a wait for anything
        _send(client, uuids, edit)
    _kill(server)
    j = _on_disk(path, states)
    assert held <= j <= 40, f"the file holds {j} edits; it held {held} before the burst"
    leftovers = [p.name for p in path.parent.iterdir() if p.name != path.name]
    assert all(p.endswith(".tmp") for p in leftovers), leftovers  # at most a temporary file of a cut-off write

"""The viser internals the workbench relies on, each named, each checked on the installed viser.

viser is pinned (pyproject.toml) because production code goes past its public API in three
places. When an upgrade removes or reshapes one of these, the test that names it fails, and
says what to rework:

- workbench/uploads.py (a size limit that holds before viser buffers an upload) replaces
  viser's two upload handlers on the websocket, for one button: ``GuiApi._websock_interface``
  (``register_handler`` / ``unregister_handler`` / ``queue_message``), the handlers
  ``GuiApi._handle_file_transfer_start`` and ``GuiApi._handle_file_transfer_part``, the
  transfer states ``GuiApi._current_file_upload_states`` (keys ``filename``, ``total_bytes``,
  ``transferred_bytes``, ``parts``), the callback pool ``GuiApi._thread_executor``, a button's
  ``_impl.uuid``, and the fields of the messages ``viser._messages.FileTransferStartUpload``,
  ``FileTransferPart`` and ``FileTransferPartAck``; and it counts on viser ignoring a part of a
  transfer it does not know;
- workbench/poser.py (fast playback) reads ``ViserUrdf._joint_frames``: one frame handle per
  joint of the URDF's ``joint_map``, in its order, each the frame of the joint's child link;
- workbench/edit_queue.py (edits in arrival order) counts on viser's dispatch: an ``async``
  ``on_update`` callback is awaited on the event loop as each client message arrives, before
  the plain callbacks go to the thread pool; a value set on the server calls the callbacks in
  the setting thread with ``client_id`` None. (Behaviour, not a name: checked over a real
  websocket.)
"""

from __future__ import annotations

import inspect
import threading
from pathlib import Path

import numpy as np
import polling
import pytest
import repo_modules
import viser
import yourdfpy
from viser import _messages
from viser.extras import ViserUrdf

import robots
from workbench import uploads
from workbench.edit_queue import EditQueue

ROOT = Path(__file__).resolve().parents[1]
TIMEOUT = 30.0


@pytest.fixture(scope="module")
def server():
    s = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        yield s
    finally:
        s.stop()


def _fields(message_cls) -> set[str]:
    return set(inspect.signature(message_cls).parameters)


# ---- workbench/uploads.py ----------------------------------------------------------------------

def test_uploads_finds_every_private_name_it_uses(server):
    missing = [name for name in uploads._PRIVATE if not hasattr(server.gui, name)]
    assert not missing, f"viser's GuiApi lost {missing}: rework workbench/uploads.py"
    ws = server.gui._websock_interface
    for method in ("register_handler", "unregister_handler", "queue_message"):
        assert callable(getattr(ws, method, None)), f"GuiApi._websock_interface.{method}"
    assert isinstance(server.gui._current_file_upload_states, dict)
    assert callable(server.gui._thread_executor.submit)
    button = server.gui.add_upload_button("internals")
    try:
        assert isinstance(button._impl.uuid, str) and button._impl.uuid
    finally:
        button.remove()


def test_viser_upload_handlers_are_the_registered_ones(server):
    """uploads.py unregisters exactly these two bound methods; unregistering raises if they
    are not registered (a renamed or wrapped handler), and is undone here."""
    gui, ws = server.gui, server.gui._websock_interface
    for message_cls, handler in ((_messages.FileTransferStartUpload, gui._handle_file_transfer_start),
                                 (_messages.FileTransferPart, gui._handle_file_transfer_part)):
        assert inspect.signature(handler).parameters.keys() == {"client_id", "message"}
        ws.unregister_handler(message_cls, handler)  # ValueError / AssertionError when it is not there
        ws.register_handler(message_cls, handler)


def test_upload_messages_have_the_fields_uploads_uses():
    assert {"source_component_uuid", "transfer_uuid", "filename", "mime_type", "part_count",
            "size_bytes"} <= _fields(_messages.FileTransferStartUpload)
    assert {"source_component_uuid", "transfer_uuid", "part_index", "content"} <= _fields(_messages.FileTransferPart)
    assert {"source_component_uuid", "transfer_uuid", "transferred_bytes",
            "total_bytes"} <= _fields(_messages.FileTransferPartAck)


def test_a_transfer_state_has_the_keys_uploads_reads_and_unknown_parts_are_ignored(server):
    gui = server.gui
    button = gui.add_upload_button("internals states")
    states = gui._current_file_upload_states
    try:
        start = _messages.FileTransferStartUpload(button._impl.uuid, "t-internals", "a.yaml", "text/yaml", 2, 10)
        gui._handle_file_transfer_start(0, start)
        state = states["t-internals"]
        assert {"filename", "total_bytes", "transferred_bytes", "parts"} <= set(state)
        assert state["filename"] == "a.yaml" and state["total_bytes"] == 10 and state["transferred_bytes"] == 0
        gui._handle_file_transfer_part(0, _messages.FileTransferPart(button._impl.uuid, "t-internals", 0, b"12345"))
        assert state["transferred_bytes"] == 5 and state["parts"] == {0: b"12345"}
        # a part of a transfer viser does not know (one uploads.py refused) is dropped, no state appears
        gui._handle_file_transfer_part(0, _messages.FileTransferPart(button._impl.uuid, "t-unknown", 0, b"x"))
        assert "t-unknown" not in states
    finally:
        states.pop("t-internals", None)
        button.remove()


def test_limit_uploads_installs_on_this_viser(server):
    button = server.gui.add_upload_button("internals limit")
    try:
        assert uploads.limit_uploads(server, button, 100, lambda *a: None) is True  # False: a name is gone
    finally:
        button.remove()


# ---- workbench/poser.py ------------------------------------------------------------------------

def test_viser_urdf_has_one_joint_frame_per_joint_in_joint_map_order(server):
    robot = robots.load("cora")
    urdf = yourdfpy.URDF.load(str(robot.urdf_path))
    view = ViserUrdf(server, urdf, root_node_name="/internals_robot")
    try:
        frames = view._joint_frames
        joints = list(urdf.joint_map.values())
        assert isinstance(frames, list) and len(frames) == len(joints) > 0
        for joint, frame in zip(joints, frames):
            assert isinstance(frame, viser.SceneNodeHandle)
            assert frame.name.endswith(f"/{joint.child}"), (frame.name, joint.child)
        # and update_cfg puts a joint's rotation on that frame
        q = np.zeros(len(urdf.actuated_joint_names))
        q[0] = 0.7
        view.update_cfg(q)
        first = urdf.actuated_joint_names[0]
        k = [j.name for j in joints].index(first)
        want = urdf.get_transform(joints[k].child, joints[k].parent)[:3, :3]
        got = viser.transforms.SO3(np.asarray(frames[k].wxyz, dtype=float)).as_matrix()
        np.testing.assert_allclose(got, want, atol=1e-6)
    finally:
        server.scene.remove_by_name("/internals_robot")


# ---- workbench/edit_queue.py: viser's callback dispatch -----------------------------------------

def test_async_callbacks_are_awaited_in_arrival_order_before_the_pooled_ones(server):
    slider = server.gui.add_slider("internals order", min=0.0, max=100.0, step=1.0, initial_value=0.0)
    recorded: list[float] = []
    record_threads: set[int] = set()
    pooled: list[tuple[int, int]] = []  # (records so far, sync calls so far) at each sync call
    lock = threading.Lock()

    async def record(event) -> None:
        record_threads.add(threading.get_ident())
        assert event.client_id is not None
        recorded.append(float(slider.value))

    def run(event) -> None:
        with lock:
            pooled.append((len(recorded), len(pooled) + 1))

    slider.on_update(record)
    slider.on_update(run)
    values = [float(v) for v in range(1, 31)]
    client = repo_modules.load_clients().ViserClient(f"http://127.0.0.1:{server.get_port()}")
    try:
        assert client.replay_done.wait(TIMEOUT)
        assert polling.wait_for(lambda: len(server.get_clients()) >= 1, TIMEOUT)
        uuid = client.find("internals order")
        for v in values:  # a burst, as a dragged slider sends it
            client.set_value(uuid, v)
        assert polling.wait_for(lambda: len(pooled) == len(values), TIMEOUT), (recorded, pooled)
    finally:
        client.close()
        slider.remove()
    assert recorded == values  # each awaited as its message arrived, with its own value
    assert len(record_threads) == 1 and threading.get_ident() not in record_threads  # the event loop
    assert all(records >= calls for records, calls in pooled)  # a message's record precedes its pooled call


def test_a_value_set_on_the_server_calls_back_in_the_setting_thread(server):
    slider = server.gui.add_slider("internals server set", min=0.0, max=10.0, step=1.0, initial_value=0.0)
    seen = []
    slider.on_update(lambda event: seen.append((event.client_id, threading.get_ident(), float(slider.value))))
    try:
        slider.value = 3.0
        assert seen == [(None, threading.get_ident(), 3.0)]
    finally:
        slider.remove()


def test_the_edit_queue_applies_a_server_set_value_at_once(server):
    """The contract EditQueue builds on the two behaviours above."""
    slider = server.gui.add_slider("internals queue", min=0.0, max=10.0, step=1.0, initial_value=0.0)
    applied, errors = [], []
    queue = EditQueue(lambda message, client: errors.append(message))
    queue.on_change(slider, lambda event, value: applied.append(value))
    try:
        slider.value = 4.0
        with queue.quietly():
            slider.value = 5.0  # the callback still runs; EditQueue.user is what ignores it
        assert applied == [4.0, 5.0] and errors == []
        assert queue.user(None, lambda: "edit") == "edit"
        with queue.quietly():
            assert queue.user(None, lambda: "edit") is None
    finally:
        slider.remove()

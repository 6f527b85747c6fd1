"""A size limit on an upload button that holds before viser buffers the file.

viser 1.1.1 (``viser/_gui_api.py``) receives an upload as one ``FileTransferStartUpload``
message (file name, ``size_bytes``, ``part_count``) and then ``FileTransferPart`` messages, keeps
every part in ``GuiApi._current_file_upload_states[transfer_uuid]`` and calls the button's
``on_upload`` only once the last part is in, so a size check in ``on_upload`` comes after the whole
file is held in memory, and a client that announces 10 GB is buffered until it stops sending.

:func:`limit_uploads` puts a guard in front of viser's two handlers of those messages, for one
button only (every other transfer goes to viser's handlers untouched):

- a start whose announced size is over the limit is refused: viser never sees it, so no transfer
  state exists and each of its parts is dropped on arrival (viser ignores parts of unknown
  transfers);
- a part that would bring the transfer's received bytes over the limit (a client that announced
  less than it sends) drops the transfer's state, with the parts held so far;
- a new upload from a client replaces that client's unfinished one, so one client holds at most
  one limit's worth of bytes.

A refusal acknowledges the whole announced size to the client, which ends the page's upload
progress (otherwise the button would stay disabled), and calls ``on_refused(client_id, filename,
size_bytes)`` in viser's callback thread pool (``size_bytes`` is None when the parts, not the
announcement, went over). This uses viser's private handler methods and state; :func:`limit_uploads`
checks that they are there and returns False (the app then still refuses an oversized file in
``on_upload``, only later) when a viser version no longer has them; tests/test_viser_internals.py
names each and fails on a viser that lost one.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

from viser import _messages

__all__ = ["limit_uploads"]

_PRIVATE = ("_websock_interface", "_current_file_upload_states", "_handle_file_transfer_start",
            "_handle_file_transfer_part", "_thread_executor")


def limit_uploads(server, button, max_bytes: int,
                  on_refused: Callable[[Any, str, int | None], None]) -> bool:
    """Refuse uploads through ``button`` of more than ``max_bytes`` as their bytes arrive."""
    gui = server.gui
    missing = [name for name in _PRIVATE if not hasattr(gui, name)]
    if missing:
        warnings.warn(f"viser has no {', '.join(missing)}: uploads are size-checked only after "
                      "they arrived", RuntimeWarning, stacklevel=2)
        return False
    ws = gui._websock_interface
    states: dict = gui._current_file_upload_states
    viser_start, viser_part = gui._handle_file_transfer_start, gui._handle_file_transfer_part
    button_uuid = button._impl.uuid
    ours: dict[str, Any] = {}  # transfer uuid -> client id, for this button's transfers in flight
    # Every handler runs in viser's event loop thread, one message at a time: no locking needed.

    def refuse(client_id, transfer_uuid: str, filename: str, total_bytes: int, size: int | None) -> None:
        states.pop(transfer_uuid, None)
        ours.pop(transfer_uuid, None)
        ws.queue_message(_messages.FileTransferPartAck(
            source_component_uuid=button_uuid, transfer_uuid=transfer_uuid,
            transferred_bytes=total_bytes, total_bytes=total_bytes))
        gui._thread_executor.submit(on_refused, client_id, filename, size)

    def on_start(client_id, message: _messages.FileTransferStartUpload) -> None:
        if message.source_component_uuid != button_uuid:
            return viser_start(client_id, message)
        for tid, cid in list(ours.items()):
            if tid not in states or cid == client_id:  # done, or this client's unfinished one: replaced
                del ours[tid]
                states.pop(tid, None)
        size = message.size_bytes
        if not isinstance(size, int) or size > max_bytes:
            total = size if isinstance(size, int) else 0
            return refuse(client_id, message.transfer_uuid, message.filename, total,
                          size if isinstance(size, int) else None)
        viser_start(client_id, message)
        if message.transfer_uuid in states:
            ours[message.transfer_uuid] = client_id

    def on_part(client_id, message: _messages.FileTransferPart) -> None:
        state = states.get(message.transfer_uuid)
        if state is not None and message.transfer_uuid in ours \
                and state["transferred_bytes"] + len(message.content) > max_bytes:
            return refuse(client_id, message.transfer_uuid, state["filename"], int(state["total_bytes"]), None)
        viser_part(client_id, message)

    ws.unregister_handler(_messages.FileTransferStartUpload, viser_start)
    ws.unregister_handler(_messages.FileTransferPart, viser_part)
    ws.register_handler(_messages.FileTransferStartUpload, on_start)
    ws.register_handler(_messages.FileTransferPart, on_part)
    return True

"""A minimal viser client over one websocket (:class:`ViserClient`): viser's own wire protocol, the
messages a browser tab sends and receives, without rendering. The clients of
benchmarks/load_clients.py, and the "real client" of tests/test_kill_server.py and
tests/test_robustness_uploads.py (loaded through benchmarks/load_clients.py, which re-exports it).
"""

from __future__ import annotations

import collections
import re
import threading
import time
import uuid as uuid_module
from collections.abc import Callable
from typing import Any

import msgspec
import numpy as np
import viser
import zstandard
from websockets.sync.client import connect

SUBPROTOCOL = f"viser-v{viser.__version__}"
GOAL_PLOT = "Distance to target"  # the title of the plot whose data is compared
PATH_NODE = "/path"  # the tool's path: redrawn once per result drawn, never by playback


class ViserClient:
    """A minimal viser client over one websocket: what a browser tab sends, no rendering.

    It decodes the server's messages (zstd-compressed msgpack plus raw binary buffers) and
    mirrors the GUI: ``gui[uuid] = {"type", "value", "props"}``. Edits go out as
    ``GuiUpdateMessage`` (the message a browser sends when a control changes), uploads as
    ``FileTransferStartUpload`` + ``FileTransferPart``. Viser only acts on a client's edits
    once the client has sent a camera message, so :meth:`register` sends one (at connect).
    """

    def __init__(self, url: str, timeout: float = 30.0, register: bool = True, keep_plots: int = 64):
        self.url = url
        ws_url = re.sub(r"^http", "ws", url)
        self.t_connect = time.monotonic()
        self.ws = connect(ws_url, subprotocols=[SUBPROTOCOL], max_size=None, compression=None,
                          open_timeout=timeout, close_timeout=2)
        self.gui: dict[str, dict] = {}
        self.gui_updates: collections.Counter = collections.Counter()  # uuid → updates received
        self.node_updates: collections.Counter = collections.Counter()  # scene node name → updates
        self.redraw_times: list[float] = []  # when each update of PATH_NODE arrived (a result drawn)
        self.types: collections.Counter = collections.Counter()  # message types received
        self.notifications: list[str] = []
        self.plot_log: collections.deque = collections.deque(maxlen=keep_plots)  # (t, arrays) of GOAL_PLOT
        self.replay_done = threading.Event()
        self.t_replay_done = float("nan")
        self.bytes_received = 0
        self.error: BaseException | None = None
        self._cond = threading.Condition()
        self._send_lock = threading.Lock()
        self._dctx = zstandard.ZstdDecompressor()
        self._closed = False
        self._reader = threading.Thread(target=self._read_loop, name="viser-client", daemon=True)
        self._reader.start()
        if register:
            self.register()

    # ---- sending

    def send(self, message: dict) -> None:
        with self._send_lock:
            self.ws.send(msgspec.msgpack.encode(message))

    def register(self) -> None:
        """The camera message a browser sends first (viser registers the client on it)."""
        self.send({"type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [0.95, -1.25, 0.85],
                   "fov": 0.9, "near": 0.01, "far": 100.0, "image_height": 720, "image_width": 1280,
                   "look_at": [0.3, -0.1, 0.2], "up_direction": [0.0, 0.0, 1.0]})

    def set_value(self, uuid: str, value: Any) -> None:
        """What a browser sends when a control's value changes (a slider, a vector, a checkbox)."""
        if isinstance(value, (tuple, np.ndarray)):
            value = [float(v) for v in value]
        self.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})

    def click(self, uuid: str) -> None:
        self.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": True}})

    def upload(self, uuid: str, filename: str, content: bytes, chunk_bytes: int = 512 * 1024) -> None:
        """Upload a file through an upload button, in parts as the browser does."""
        parts = [content[i:i + chunk_bytes] for i in range(0, len(content), chunk_bytes)]
        transfer = str(uuid_module.uuid4())
        self.send({"type": "FileTransferStartUpload", "source_component_uuid": uuid, "transfer_uuid": transfer,
                   "filename": filename, "mime_type": "application/octet-stream", "part_count": len(parts),
                   "size_bytes": len(content)})
        for k, part in enumerate(parts):
            self.send({"type": "FileTransferPart", "source_component_uuid": uuid, "transfer_uuid": transfer,
                       "part_index": k, "content": part})

    # ---- the mirrored GUI

    def find(self, label: str, kind: str | None = None, index: int = 0) -> str:
        """The uuid of the ``index``-th control labelled ``label`` (of message type ``kind``)."""
        with self._cond:
            found = [u for u, g in self.gui.items() if g["props"].get("label") == label
                     and (kind is None or g["type"] == kind)]
        if len(found) <= index:
            raise KeyError(f"no control {label!r} (#{index})")
        return found[index]

    def value(self, uuid: str) -> Any:
        with self._cond:
            return self.gui[uuid]["value"]

    def markdowns(self, visible_only: bool = True) -> list[str]:
        with self._cond:
            return [g["props"].get("_markdown", "") for g in self.gui.values() if g["type"] == "GuiMarkdownMessage"
                    and (g["props"].get("visible", True) or not visible_only)]

    def verdict(self) -> str:
        """The verdict panel's text (the markdown that starts with a heading)."""
        return next((m for m in self.markdowns() if m.startswith("### ")), "")

    def error_text(self) -> str:
        return next((m for m in self.markdowns() if m.startswith("**Error:**")), "")

    def wait(self, predicate: Callable[[], bool], timeout: float = 30.0) -> bool:
        """Wait until ``predicate()`` (re-checked whenever a message arrives); False on timeout."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while not predicate():
                remaining = deadline - time.monotonic()
                if remaining <= 0 or self._closed:
                    return bool(predicate())
                self._cond.wait(min(remaining, 0.1))
            return True

    def close(self) -> None:
        self._closed = True
        try:
            self.ws.close()
        except Exception:  # noqa: BLE001 - a server that is gone
            pass
        self._reader.join(5.0)

    def __enter__(self) -> ViserClient:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ---- receiving

    def _read_loop(self) -> None:
        try:
            while True:
                raw = self.ws.recv()
                if isinstance(raw, str):
                    continue
                t = time.monotonic()
                messages = self._decode(raw)
                with self._cond:
                    self.bytes_received += len(raw)
                    for m in messages:
                        self._apply(m, t)
                    self._cond.notify_all()
        except Exception as exc:  # noqa: BLE001 - a closed connection ends the loop
            if not self._closed:
                self.error = exc
        finally:
            self._closed = True
            with self._cond:
                self._cond.notify_all()

    def _decode(self, raw: bytes) -> list[dict]:
        """viser's wire format: [u64 size][u64 compressed size][zstd msgpack][8-aligned buffers]."""
        size = int.from_bytes(raw[0:8], "little")
        csize = int.from_bytes(raw[8:16], "little")
        inner = msgspec.msgpack.decode(self._dctx.decompress(raw[16:16 + csize], max_output_size=size))
        buffers, offset = [], 16 + csize
        for n in inner.get("binaryBufferLengths", ()):
            offset += (8 - offset % 8) % 8
            buffers.append(memoryview(raw)[offset:offset + n])
            offset += n

        def resolve(obj):
            if isinstance(obj, dict):
                if "__binary_index" in obj and "dtype" in obj:
                    return np.frombuffer(buffers[obj["__binary_index"]], dtype=np.dtype(obj["dtype"]))
                return {k: resolve(v) for k, v in obj.items()}
            if isinstance(obj, list):
                return [resolve(v) for v in obj]
            return obj

        return [resolve(m) for m in inner["messages"]]

    def _apply(self, m: dict, t: float) -> None:
        kind = m.get("type", "")
        self.types[kind] += 1
        if kind == "ReplayDoneMessage":
            if not self.replay_done.is_set():
                self.t_replay_done = t
            self.replay_done.set()
        elif kind == "GuiUpdateMessage":
            g = self.gui.get(m["uuid"])
            if g is None:
                return
            self.gui_updates[m["uuid"]] += 1
            for key, value in m["updates"].items():
                if key == "value":
                    g["value"] = value
                else:
                    g["props"][key] = value
            if "data" in m["updates"] and GOAL_PLOT in str(g["props"].get("title", "")):
                self.plot_log.append((t, tuple(np.array(a) for a in m["updates"]["data"])))
        elif kind == "GuiRemoveMessage":
            self.gui.pop(m.get("uuid"), None)
        elif kind.startswith("Gui") and "uuid" in m and isinstance(m.get("props"), dict):
            self.gui[m["uuid"]] = {"type": kind, "value": m.get("value"), "props": dict(m["props"])}
        elif kind == "SceneNodeUpdateMessage":
            self.node_updates[m["name"]] += 1
            if m["name"] == PATH_NODE:
                self.redraw_times.append(t)
        elif kind == "NotificationMessage":
            props = m.get("props", {}) if isinstance(m.get("props"), dict) else {}
            self.notifications.append(str(props.get("body", m.get("body", ""))))

"""Which GUI updates are user edits, and the order in which they apply.

viser runs plain callbacks on a 32-thread pool, so two edits in quick succession (a dragged
slider, a burst over the websocket) may run in either order, and a callback that reads
``handle.value`` sees the newest value, not its own. The scene could then hold, for a while, a
mix that the user never had (one control's newest value, another's older one), and a SIGKILL
could leave that mix in the file. :meth:`EditQueue.on_change` therefore registers two callbacks
on a handle: an ``async`` recorder, which viser awaits on its event loop as each message
arrives, notes (apply, event, value) in a queue; the pooled callback then applies everything
queued so far, oldest first, under one lock. A value set by the app or a test (``client_id``
None: viser calls the callbacks at once in the setting thread) is applied at once.

The app's own GUI updates (mirroring a scene into the controls) run inside
:meth:`EditQueue.quietly`, and :meth:`EditQueue.user` ignores the callbacks they fire.
"""

from __future__ import annotations

import collections
import contextlib
import threading
from collections.abc import Callable, Iterator
from typing import Any

__all__ = ["EditQueue", "value_of"]


def value_of(handle) -> Any:
    """The default snapshot of a handle: its value (a gizmo's is its pose, see the app)."""
    return handle.value


class EditQueue:
    def __init__(self, on_error: Callable[[str, Any], None]):
        """``on_error(message, client)`` shows a failed edit (client None: every tab)."""
        self._on_error = on_error
        self._arrived: collections.deque = collections.deque()  # (apply, event, value), arrival order
        self._apply_lock = threading.Lock()
        self._local = threading.local()  # .quiet: the app is updating the GUI, not the user

    # ---- the app's own updates

    def syncing(self) -> bool:
        """True while this thread is inside :meth:`quietly`."""
        return getattr(self._local, "quiet", False)

    @contextlib.contextmanager
    def quietly(self) -> Iterator[None]:
        """GUI updates in this block are the app's: the callbacks they fire are not edits."""
        previous = self.syncing()
        self._local.quiet = True
        try:
            yield
        finally:
            self._local.quiet = previous

    def user(self, event, fn: Callable[..., Any], *args) -> Any:
        """Run a GUI callback's ``fn(*args)``, unless the app itself is updating the GUI; an
        exception is shown (to the event's client), never raised into viser's thread."""
        if self.syncing():
            return None
        try:
            return fn(*args)
        except Exception as exc:  # noqa: BLE001 - shown, never crashes the callback thread
            self._on_error(str(exc), getattr(event, "client", None))
            return None

    # ---- the order of user edits

    def on_change(self, handle, apply: Callable[[Any, Any], None],
                  snapshot: Callable[[Any], Any] = value_of) -> None:
        """Call ``apply(event, value)`` when the user changes ``handle``, in the order the
        changes arrived and each with its own value (``snapshot(handle)`` as it arrived)."""

        async def record(event) -> None:
            if event.client_id is not None:
                self._arrived.append((apply, event, snapshot(handle)))

        def run(event) -> None:
            if event.client_id is None:
                apply(event, snapshot(handle))
                return
            with self._apply_lock:
                while self._arrived:
                    fn, ev, value = self._arrived.popleft()
                    try:
                        fn(ev, value)
                    except Exception as exc:  # noqa: BLE001 - shown; the edits queued after it still apply
                        self._on_error(str(exc), getattr(ev, "client", None))

        handle.on_update(record)  # first: viser awaits it before it hands `run` to the pool
        handle.on_update(run)

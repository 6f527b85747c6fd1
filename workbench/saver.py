"""Keep a scene file on disk in step with the edits (a light debounce).

``mark(scene)`` returns at once; a writer thread saves the newest scene marked. What it
promises, and all it promises (tests/test_kill_server.py holds a killed server to exactly this):

1. **Whole files.** The file always holds a complete scene: the one it held before, or one that
   was marked (``scenes.save`` writes a temporary file and renames it over; a SIGKILL during a
   write leaves the older file and at most the temporary one).
2. **In order.** A write takes the newest scene marked at that moment; a scene older than one
   written is never written afterwards, so the file never goes back to an older edit.
3. **Only the newest waits.** The writer sleeps out the debounce (``debounce_s``, counted from
   the oldest scene not yet taken) only while exactly one marked scene is not yet taken: a lone
   edit waits, so a burst of slider moves becomes few writes, but a second edit is written (the
   newest of them) as soon as the writer runs, without waiting. Hence once the writer has caught
   up, all edits but at most the newest are on disk.
4. ``close()`` writes what is pending; ``wait_saved()`` and ``pending`` tell what is on disk.

No promise is made about *when* the writer catches up: that is the scheduler's (and the
disk's, whose fsync a loaded machine may hold for long). A SIGKILL loses what had not been
written yet, which is more than the newest edit when it comes before the writer ran.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any


class Saver:
    def __init__(self, path: str | Path, save: Callable[[Any, Path], None], debounce_s: float = 0.2,
                 on_error: Callable[[BaseException], None] | None = None):
        self.path = Path(path)
        self._save = save
        self._debounce_s = debounce_s
        self._on_error = on_error
        self._cond = threading.Condition()
        self._latest: Any = None
        self._marks = 0  # edits marked
        self._saved = 0  # the mark number on disk
        self._taken = 0  # the mark number being written (or written)
        self._since = 0.0  # when the oldest edit not yet taken came
        self._closed = False
        self.writes = 0
        self.last_error: BaseException | None = None
        self._thread = threading.Thread(target=self._loop, name="workbench-saver", daemon=True)
        self._thread.start()

    @property
    def pending(self) -> int:
        """How many marked edits are not on disk yet."""
        with self._cond:
            return self._marks - self._saved

    def mark(self, scene: Any) -> None:
        with self._cond:
            if self._latest is None:
                self._since = time.monotonic()
            self._latest = scene
            self._marks += 1
            self._cond.notify_all()

    def wait_saved(self, timeout: float = 5.0) -> bool:
        with self._cond:
            return self._cond.wait_for(lambda: self._saved >= self._marks, timeout)

    def close(self, timeout: float = 5.0) -> None:
        """Write what is pending, then stop."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()
        self._thread.join(timeout)

    def _loop(self) -> None:
        while True:
            with self._cond:
                while self._latest is None and not self._closed:
                    self._cond.wait()
                if self._latest is None:  # closed, nothing pending
                    return
                deadline = self._since + self._debounce_s
                while self._marks - self._taken == 1 and not self._closed:  # a lone edit waits a little
                    remaining = deadline - time.monotonic()
                    if remaining <= 0:
                        break
                    self._cond.wait(remaining)
                scene, number = self._latest, self._marks
                self._latest = None
                self._taken = number
            try:
                self._save(scene, self.path)
                self.writes += 1
                self.last_error = None
            except Exception as exc:  # noqa: BLE001 - reported; the next edit tries again
                self.last_error = exc
                if self._on_error is not None:
                    self._on_error(exc)
            with self._cond:
                self._saved = max(self._saved, number)
                self._cond.notify_all()

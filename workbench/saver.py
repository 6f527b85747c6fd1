"""Keep a scene file on disk in step with the edits (a light debounce).

``mark(scene)`` returns at once. A writer thread saves the newest scene: a
lone edit waits ``debounce_s`` (a burst of slider moves becomes one write),
but as soon as a second edit comes while one is waiting, the newest is written
at once. So at any moment at most the last edit (and whatever arrives during a
write, a few ms) is not yet on disk; the save itself is atomic
(``scenes.save``), so a crash leaves either the old or the new file.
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

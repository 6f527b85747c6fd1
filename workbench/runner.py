"""The background re-run: the newest submitted job runs, older ones are cancelled and dropped.

``Runner(work, on_done)``: ``submit(job)`` returns a generation number and
returns at once; one worker thread runs ``work(job, should_stop)`` for the
newest job. ``should_stop()`` turns True as soon as a newer job is submitted,
so a long integration stops at its next poll (``forcelets.Cancelled``). Only
the result of the newest generation at the time it finishes is handed to
``on_done(generation, job, result, elapsed_s)``; an older result never
overwrites a newer one, because the one worker delivers in submission order.
"""

from __future__ import annotations

import threading
import time
import traceback
from collections.abc import Callable
from typing import Any

import forcelets


class Runner:
    def __init__(self, work: Callable[[Any, Callable[[], bool]], Any],
                 on_done: Callable[[int, Any, Any, float], None],
                 on_error: Callable[[int, Any, BaseException], None] | None = None,
                 name: str = "workbench-runner"):
        self._work = work
        self._on_done = on_done
        self._on_error = on_error
        self._cond = threading.Condition()
        self._generation = 0  # of the newest submitted job
        self._pending: tuple[int, Any] | None = None
        self._busy = False
        self._finished = 0  # the newest generation that finished (delivered, failed or dropped)
        self._delivered = 0  # the newest generation handed to on_done
        self._closed = False
        self.cancelled = 0  # runs stopped by a newer submission
        self.runs = 0  # runs started
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self._thread.start()

    @property
    def generation(self) -> int:
        return self._generation

    @property
    def delivered(self) -> int:
        return self._delivered

    def submit(self, job: Any) -> int:
        with self._cond:
            if self._closed:
                raise RuntimeError("runner is closed")
            self._generation += 1
            self._pending = (self._generation, job)
            self._cond.notify_all()
            return self._generation

    def wait_idle(self, timeout: float = 10.0) -> bool:
        """Block until every submitted job has finished (or been dropped); False on timeout."""
        with self._cond:
            return self._cond.wait_for(
                lambda: self._pending is None and not self._busy and self._finished >= self._generation, timeout)

    def wait_delivered(self, generation: int, timeout: float = 10.0) -> bool:
        """Block until a result of ``generation`` or newer was delivered; False on timeout."""
        with self._cond:
            return self._cond.wait_for(lambda: self._delivered >= generation, timeout)

    def close(self, timeout: float = 5.0) -> None:
        with self._cond:
            self._closed = True
            self._pending = None
            self._cond.notify_all()
        if threading.current_thread() is not self._thread:
            self._thread.join(timeout)

    def _stale(self, generation: int) -> bool:
        return self._closed or self._generation != generation

    def _loop(self) -> None:
        while True:
            with self._cond:
                while self._pending is None and not self._closed:
                    self._cond.wait()
                if self._closed:
                    return
                generation, job = self._pending
                self._pending = None
                self._busy = True
                self.runs += 1
            try:
                t0 = time.perf_counter()
                try:
                    result = self._work(job, lambda g=generation: self._stale(g))
                except forcelets.Cancelled:
                    self.cancelled += 1
                    continue
                except Exception as exc:  # noqa: BLE001 - reported, and the worker lives on
                    if not self._stale(generation):
                        if self._on_error is not None:
                            self._on_error(generation, job, exc)
                        else:
                            traceback.print_exc()
                    continue
                elapsed = time.perf_counter() - t0
                if not self._stale(generation):
                    try:
                        self._on_done(generation, job, result, elapsed)
                    except Exception:  # noqa: BLE001
                        traceback.print_exc()
                    with self._cond:
                        self._delivered = max(self._delivered, generation)
            finally:
                with self._cond:
                    self._busy = False
                    self._finished = max(self._finished, generation)
                    self._cond.notify_all()

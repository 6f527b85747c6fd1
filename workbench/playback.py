"""Playback: the arm animated along the drawn movement, the time slider and the plots' playhead.

:class:`Playback` owns the time being shown (``t_s``), a render clock thread
(:data:`PLAYBACK_HZ`) and what is drawn (:attr:`Playback.shown`, set by :meth:`Playback.show`
when a run's result has been drawn). Poses come from a result's precomputed joint-frame
quaternions (:mod:`workbench.poser`), so a frame costs a few handle assignments. The plots'
playhead resends every plot's arrays, so it follows at most :data:`PLAYHEAD_HZ` while playing
or scrubbing, and exactly on pause.

Four threads move the time: the runner's (a new result, :meth:`Playback.show`), viser's callback
threads (a scrub of the slider, a seek), the render clock, and the app's. Each reads ``t_s``,
poses the arm there and writes ``t_s`` back under one lock, so none undoes another: without it a
result drawn while the user scrubbed put the arm and the slider back to the time before the scrub
(tests/test_workbench_app_edits.py, a scrub during a result's drawing).
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import viser

import forcelets
from workbench import plots

__all__ = ["PLAYBACK_HZ", "PLAYHEAD_HZ", "Playback", "PlaybackControls", "Shown"]

PLAYBACK_HZ = 30.0
PLAYHEAD_HZ = 8.0  # plot marker updates while playing (each resends the plot arrays)


@dataclasses.dataclass(frozen=True)
class Shown:
    """What is drawn: the result of one run."""

    generation: int
    scene: Any  # scenes.Scene
    traj: forcelets.Trajectory
    quats: np.ndarray  # (N, M, 4) joint frame quaternions (M = 0 when the poser has no fast path)
    plot_data: dict[str, tuple[np.ndarray, ...]]
    elapsed_s: float


@dataclasses.dataclass(frozen=True)
class PlaybackControls:
    play_button: viser.GuiButtonHandle
    time_slider: viser.GuiSliderHandle[float]
    speed_slider: viser.GuiSliderHandle[float]
    loop_box: viser.GuiCheckboxHandle


class Playback:
    def __init__(self, server: viser.ViserServer, controls: PlaybackControls,
                 plot_handles: dict[str, viser.GuiUplotHandle], pose: Callable[[Shown, int], None],
                 playing: bool = True):
        """``pose(shown, k)`` puts the arm in row ``k`` of ``shown``'s movement."""
        self._server = server
        self.controls = controls
        self._plot_handles = plot_handles
        self._pose = pose
        self.shown: Shown | None = None
        self.t_s = 0.0  # the time shown, s
        self.playing = False
        self._last_playhead = 0.0
        self._playhead_pending: float | None = None
        self._local = threading.local()  # .moving: the slider is moved by playback, not scrubbed
        self._lock = threading.RLock()  # t_s, shown and the pose they give (re-entered: the slider's callback)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="workbench-playback", daemon=True)
        controls.play_button.on_click(lambda _: self.toggle())
        controls.time_slider.on_update(lambda _: self._on_scrub())
        self.toggle(playing)

    def start(self) -> None:
        self._thread.start()

    def close(self, timeout: float = 2.0) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout)

    def clear(self) -> None:
        """Nothing is drawn (the arm is being rebuilt): playback waits for the next result."""
        with self._lock:  # a frame being posed finishes first, with the arm it began with
            self.shown = None

    def toggle(self, playing: bool | None = None) -> None:
        with self._lock:
            self.playing = (not self.playing) if playing is None else bool(playing)
            button = self.controls.play_button
            if self.playing:
                shown = self.shown
                if shown is not None and self.t_s >= float(shown.traj.t[-1]):
                    self.t_s = 0.0
                button.label, button.icon = "Pause", viser.Icon.PLAYER_PAUSE
            else:
                button.label, button.icon = "Play", viser.Icon.PLAYER_PLAY
                self._show_time(self.t_s, force_plots=True)

    def show(self, shown: Shown) -> float:
        """A new result is drawn: keep the time (clipped to its end) and pose the arm there.
        Returns the time shown, for the plots' playhead."""
        with self._lock:
            t = min(self.t_s, float(shown.traj.t[-1]))
            self.shown = shown
            self.t_s = t
            slider = self.controls.time_slider
            slider.max = max(float(shown.traj.t[-1]), float(shown.scene.dt_s))
            slider.step = float(shown.scene.dt_s)
            if slider.value > t:
                self._move_slider(t)
            self._show_time(t, force_plots=False)
            return t

    def seek(self, t: float) -> float:
        """Pause and show time ``t`` (s, clipped to the drawn movement); returns the time shown."""
        with self._lock:
            shown = self.shown
            if shown is None:
                return 0.0
            t = float(np.clip(t, 0.0, float(shown.traj.t[-1])))
            self.t_s = t
            if self.playing:
                self.toggle(False)
            step = float(shown.scene.dt_s)
            self._move_slider(round(t / step) * step)
            self._show_time(t, force_plots=True)
            return t

    def _move_slider(self, t: float) -> None:
        self._local.moving = True
        try:
            self.controls.time_slider.value = t
        finally:
            self._local.moving = False

    def _on_scrub(self) -> None:
        if getattr(self._local, "moving", False):
            return
        with self._lock:
            self.t_s = float(self.controls.time_slider.value)
            self._show_time(self.t_s, force_plots=False)  # the plots follow at PLAYHEAD_HZ

    def _show_time(self, t: float, force_plots: bool) -> None:
        shown = self.shown
        if shown is None:
            return
        k = int(np.clip(round(t / float(shown.scene.dt_s)), 0, len(shown.traj) - 1))
        with self._server.atomic():
            self._pose(shown, k)
        now = time.monotonic()
        if force_plots or now - self._last_playhead >= 1.0 / PLAYHEAD_HZ:
            self._last_playhead = now
            self._playhead_pending = None
            for key, handle in self._plot_handles.items():
                handle.data = plots.with_playhead(shown.plot_data[key], t)
        else:
            self._playhead_pending = t  # the loop draws it when the throttle allows

    def _loop(self) -> None:
        period = 1.0 / PLAYBACK_HZ
        last = time.monotonic()
        while not self._stop.wait(period):  # a render clock, not a synchronisation
            now = time.monotonic()
            dt, last = now - last, now
            try:
                with self._lock:
                    self._tick(now, dt)
            except Exception:  # noqa: BLE001 - a handle removed while shutting down
                if self._stop.is_set():
                    return
                raise

    def _tick(self, now: float, dt: float) -> None:
        """One frame of the render clock, ``dt`` s after the last (under the lock)."""
        shown = self.shown
        if not self.playing or shown is None:
            pending = self._playhead_pending
            if shown is not None and pending is not None and now - self._last_playhead >= 1.0 / PLAYHEAD_HZ:
                self._show_time(pending, force_plots=True)
            return
        end = float(shown.traj.t[-1])
        t = self.t_s + dt * float(self.controls.speed_slider.value)
        if t > end:
            if self.controls.loop_box.value:
                t = 0.0
            else:
                t = end
                self.toggle(False)
        self.t_s = t
        step = float(shown.scene.dt_s)
        self._move_slider(round(t / step) * step)
        self._show_time(t, force_plots=False)

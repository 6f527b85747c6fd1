"""A failed movement explained in the panel, with a button to its moment (scenes/explain.py).

Under the verdict: the explanation's text (:func:`scenes.explain.explain`) and *Show the moment*,
which pauses playback at the explanation's time and highlights the colliding link and the obstacle
it touched (:class:`workbench.arrows.Highlight`). The explanation takes the forcelets apart at up
to 40 states and may ask the referee (tens to hundreds of ms), so it is computed on a thread of
its own after the result is drawn, never before the plots, and only once no newer result came
for :data:`SETTLE_S` (while the user drags a slider nothing competes with the re-runs).
"""

from __future__ import annotations

import threading

import viser

from scenes.explain import Explanation, explain
from workbench.arrows import ArrowView, Highlight

__all__ = ["FailureView", "plain"]

_MARKUP = {**{ord(c): "\\" + c for c in "\\`*_[]#|~"}, ord("<"): "&lt;", ord(">"): "&gt;", ord("&"): "&amp;"}


def plain(text: str) -> str:
    """``text`` shown as it is in markdown (names from a robot file may hold markup characters)."""
    return " ".join(str(text).splitlines()).translate(_MARKUP)


SETTLE_S = 0.3  # the explanation and the phase view wait this long for a newer result (edits in a row)


def _restart(timer: threading.Timer | None, fn, *args) -> threading.Timer:
    """``fn(*args)`` in SETTLE_S on a thread of its own, instead of what ``timer`` was to run."""
    if timer is not None:
        timer.cancel()
    timer = threading.Timer(SETTLE_S, fn, args)
    timer.daemon = True
    timer.start()
    return timer


def _finish(timer: threading.Timer | None, wait_s: float = 5.0) -> None:
    """Cancel ``timer`` and wait (up to ``wait_s``) for it if it already runs, so that a closing app
    leaves no drawing thread behind: one still inside matplotlib at the interpreter's exit aborts it."""
    if timer is None:
        return
    timer.cancel()
    if timer.is_alive() and timer is not threading.current_thread():
        timer.join(wait_s)


class FailureView:
    def __init__(self, server: viser.ViserServer, after: viser.GuiMarkdownHandle, before, playback, arrows: ArrowView,
                 obstacle_shapes):
        """Placed between the GUI elements ``after`` and ``before`` (their ``order``)."""
        gui = server.gui
        step = (before.order - after.order) / 3.0
        self.why_md = gui.add_markdown("", visible=False, order=after.order + step)
        self.button = gui.add_button("Show the moment", icon=viser.Icon.TARGET_ARROW, visible=False,
                                     order=after.order + 2 * step,
                                     hint="pause at the moment the explanation is about; the colliding link "
                                          "and the obstacle are drawn in red")
        self.button.on_click(lambda _: self.go_to_moment())
        self.highlight = Highlight(server)
        self.playback = playback
        self.arrows = arrows
        self.obstacle_shapes = obstacle_shapes  # () -> the stage's obstacle shapes, in scene order
        self.explanation: Explanation | None = None
        self._shown = None
        self._lock = threading.Lock()
        self.done = threading.Event()  # the explanation of the newest result is shown

    def show(self, shown) -> None:
        """A new result was drawn: explain it on a thread (a failure), or clear the panel (reached)."""
        with self._lock:
            self._shown = shown
            self.explanation = None
            self.done.clear()
        self.highlight.clear()
        if shown.traj.verdict.outcome == "reached":
            self.why_md.visible = False
            self.button.visible = False
            self.done.set()
            return
        self._timer = _restart(getattr(self, "_timer", None), self._explain, shown)

    def close(self) -> None:
        """No explanation is started from now on, and a running one is waited for (the app closes)."""
        _finish(getattr(self, "_timer", None))

    def _explain(self, shown) -> None:
        try:
            e = explain(shown.traj, shown.scene)
        except Exception as exc:  # noqa: BLE001 - the panel says so; the workbench goes on
            e = Explanation(shown.traj.verdict.outcome, f"(no explanation: {type(exc).__name__}: {exc})",
                            float(shown.traj.t[-1]))
        with self._lock:
            if self._shown is not shown:
                return
            self.explanation = e
        self.why_md.content = f"**Why:** {plain(e.text)}"
        self.why_md.visible = True
        self.button.visible = True
        self.done.set()

    def go_to_moment(self) -> float | None:
        """Pause playback at the explanation's moment and highlight the colliding link and obstacle."""
        with self._lock:
            shown, e = self._shown, self.explanation
        if shown is None or e is None:
            return None
        t = self.playback.seek(e.time_s)
        k = min(int(round(t / float(shown.scene.dt_s))), len(shown.traj) - 1)
        names = shown.traj.segment_names
        if e.link in names:
            b = self.arrows.breakdown_at(shown, k)
            segment = names.index(e.link)
            radius = float(shown.scene.load_robot().segment_radii_m[segment])
            shapes = self.obstacle_shapes()
            shape = shapes[e.obstacle_index] if 0 <= e.obstacle_index < len(shapes) else None
            self.highlight.show(b, segment, radius, shape)
        return t

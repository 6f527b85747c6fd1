"""*Compare with pink*: the baseline planner's movement of the shown scene beside the engine's.

A folder of its own (:class:`CompareView`): a checkbox, the pink gain set (``natural`` or
``speed-matched``: docs/MEASUREMENTS.md § pink-baseline-gains), pink's verdict, and a plot of d and
γ of both planners on one time axis. While the box is ticked, every result the engine's runner
delivers is planned by pink too (:func:`scenes.planners.simulate_with`), and its tool path is drawn
as a pale pink ghost beside the engine's blue one.

Pink is about 100 times slower per step than the engine and holds the GIL for most of it (Python,
numpy, the QP), so it stays off the edit path: it starts only once the engine's results have
settled for :data:`workbench.failure_view.SETTLE_S` (as the explanation and the phase view do), on
a :class:`workbench.runner.Runner` thread of its own, and it stops within
:data:`CHECK_STEPS` of its steps once a newer edit was submitted to the engine (the run's
``should_stop``), the box was unticked or the gain set changed. Without the optional extra
``baselines`` the checkbox is disabled and the folder says why.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np
import viser

import forcelets
from forcelets.planning import pink as baseline_pink
from forcelets.planning.pink import GAIN_SETS
from workbench import plots, verdict
from workbench.failure_view import _restart
from workbench.runner import Runner
from workbench.stage import path_segments

__all__ = ["CHECK_STEPS", "GAIN_SET_NAMES", "GHOST_COLOR", "CompareView", "compare_data", "pink_markdown",
           "unavailable_reason"]

GAIN_SET_NAMES = tuple(GAIN_SETS)  # natural, speed-matched (pink itself is imported only to run)
# the ghost path: a pale pink beside the engine's blue (workbench/stage.py); viser's line segments have no
# opacity, so the ghost is pale (pink blended half with white) rather than translucent
GHOST_COLOR = (245, 160, 207)
GHOST_NODE = "/compare/pink_path"
CHECK_STEPS = 10  # pink polls should_stop every this many steps (≈ 5 ms of its steps on an idle core)
PLOT_TITLE = "d and γ: pink beside the engine"
INSTALL_HINT = "pip install 'attractor-workbench[baselines]'"

_SERIES = (("engine d (m)", "m", plots.BLUE, None), ("pink d (m)", "m", "#ec40a0", None),
           ("engine γ (rad)", "rad", plots.ORANGE, (4.0, 4.0)), ("pink γ (rad)", "rad", "#9c27b0", (4.0, 4.0)))


def unavailable_reason() -> str | None:
    """Why pink cannot run here (the extra ``baselines`` is missing), or None when it can."""
    try:
        baseline_pink._import_pink()
    except baseline_pink.PinkUnavailable:
        return f"needs the optional extra 'baselines' ({INSTALL_HINT})"
    return None


def compare_data(engine: forcelets.Trajectory, pink: forcelets.Trajectory,
                 max_points: int = plots.MAX_POINTS) -> tuple[np.ndarray, ...]:
    """The plot's arrays: t (s) of the longer movement, then d and γ of the engine and of pink, each
    NaN after its movement ended (both are recorded every Δt from t = 0)."""
    n = max(len(engine), len(pink))
    t_long = engine.t if len(engine) >= len(pink) else pink.t
    idx = plots.downsample_index(n, max_points)
    out = [np.ascontiguousarray(t_long[idx], dtype=np.float64)]
    for traj, name in ((engine, "d"), (pink, "d"), (engine, "gamma"), (pink, "gamma")):
        column = np.full(n, np.nan)
        values = np.asarray(getattr(traj, name), dtype=float)
        column[:len(values)] = values
        out.append(np.ascontiguousarray(column[idx]))
    return tuple(out)


def _empty_data() -> tuple[np.ndarray, ...]:
    return (np.array([0.0, 1.0]),) + tuple(np.full(2, np.nan) for _ in _SERIES)


def _uplot_series() -> tuple[dict, ...]:
    out = [dict(plots.X_SERIES)]
    for label, scale, color, dash in _SERIES:
        s = {"label": label, "stroke": color, "width": 1.5, "scale": scale, "points": {"show": False}}
        if dash:
            s["dash"] = dash
        out.append(s)
    return tuple(out)


def pink_markdown(v: forcelets.Verdict, gain_set: str, elapsed_s: float, engine: forcelets.Verdict | None = None) -> str:
    """Pink's verdict in the folder: the headline, the key numbers, the steps and its compute."""
    lines = [f"**pink ({gain_set}): {verdict.headline(v)}**"]
    if engine is not None:
        lines[0] += f" · engine: {verdict.headline(engine)}"
    lines += ["", " · ".join(f"{k}: {val}" for k, val in verdict.key_numbers(v).items()),
              "", f"<small>{v.steps} steps, planned in {1000.0 * elapsed_s:.0f} ms "
                  f"({1e6 * elapsed_s / max(v.steps, 1):.0f} µs per step)</small>"]
    return "\n".join(lines)


class CompareView:
    """The *Compare with pink* folder and the ghost path; :meth:`show` after every drawn result."""

    def __init__(self, server: viser.ViserServer, engine_generation: Callable[[], int]):
        """``engine_generation()``: the newest generation submitted to the engine's runner (a pink run
        of an older one stops)."""
        gui = server.gui
        self.reason = unavailable_reason()
        with gui.add_folder("Baseline: pink", expand_by_default=False) as self.folder:
            self.box = gui.add_checkbox("Compare with pink", False, disabled=self.reason is not None,
                                        hint=self.reason or "plan every re-run with the pink baseline (differential "
                                             "IK, a QP) too: its tool path as a pink ghost, its verdict, its d and γ")
            self.gains_dropdown = gui.add_dropdown("Pink gains", GAIN_SET_NAMES, initial_value=GAIN_SET_NAMES[0],
                                                   disabled=self.reason is not None,
                                                   hint="natural: pink's defaults; speed-matched: joint speeds "
                                                        "limited so that its peak tool speed is the engine's")
            self.verdict_md = gui.add_markdown(f"<small>Pink {self.reason}.</small>" if self.reason else "")
            self.plot = gui.add_uplot(_empty_data(), _uplot_series(), title=PLOT_TITLE,
                                      scales={"x": {"time": False}, "m": {"auto": True}, "rad": {"auto": True}},
                                      axes=({"scale": "x"}, {"scale": "m", "label": "d (m)", "size": 48},
                                            {"scale": "rad", "label": "γ (rad)", "size": 48, "side": 1,
                                             "grid": {"show": False}}),
                                      aspect=2.0, visible=False)
        self.path = server.scene.add_line_segments(GHOST_NODE, np.zeros((1, 2, 3)), GHOST_COLOR, thickness=0.01,
                                                   visible=False)
        self._engine_generation = engine_generation
        self._lock = threading.Lock()
        self._latest = None  # the newest shown engine result
        self._timer: threading.Timer | None = None
        self._closed = False
        self.traj: forcelets.Trajectory | None = None  # pink's drawn movement
        self.done = threading.Event()  # pink's movement of the newest result is drawn (or failed)
        self.runner = Runner(self.work, self._on_done, self._on_error, name="workbench-pink")
        self.box.on_update(lambda _: self._toggled())
        self.gains_dropdown.on_update(lambda _: self._toggled())

    @property
    def on(self) -> bool:
        return bool(self.box.value) and self.reason is None

    def show(self, shown) -> None:
        """The engine drew a new result: plan it by pink once the results settle (when on)."""
        with self._lock:
            self._latest = shown
            self.done.clear()
        if self.on and not self._closed:
            if self.path.visible:  # the ghost is of an older scene: hidden until pink planned this one
                self.path.visible = False
                self.verdict_md.content = "<small>pink: planning…</small>"
            self._timer = _restart(self._timer, self._submit, shown)

    def _toggled(self) -> None:
        with self._lock:
            shown = self._latest
            self.done.clear()
        if not self.on:
            self.path.visible = False
            self.plot.visible = False
            if self.reason is None:
                self.verdict_md.content = ""
            self.traj = None
            self.done.set()
            return
        self.verdict_md.content = "<small>pink: planning…</small>"
        if shown is not None:
            self._submit(shown)

    def _submit(self, shown) -> None:
        if self._closed:
            return
        with self._lock:
            if shown is not self._latest:
                return
        self.runner.submit((shown, self.gains_dropdown.value))

    def stale(self, shown, gain_set: str) -> bool:
        """Whether pink's run of ``shown`` with ``gain_set`` is no longer wanted."""
        return (self._closed or not self.on or gain_set != self.gains_dropdown.value
                or shown is not self._latest or self._engine_generation() != shown.generation)

    def work(self, job, should_stop: Callable[[], bool]) -> tuple[forcelets.Trajectory, float]:
        """Pink's movement of the job's scene (run on the view's runner thread) and its compute (s)."""
        from scenes.planners import simulate_with

        shown, gain_set = job
        t0 = time.perf_counter()
        traj = simulate_with(shown.scene, "pink", gain_set, chunk_steps=CHECK_STEPS,
                             should_stop=lambda: should_stop() or self.stale(shown, gain_set))
        return traj, time.perf_counter() - t0

    def _on_done(self, generation: int, job, result, elapsed_s: float) -> None:
        shown, gain_set = job
        traj, compute_s = result
        if self.stale(shown, gain_set):
            return
        self.traj = traj
        self.path.points = path_segments(traj.p_tool)
        self.path.visible = True
        self.plot.data = compare_data(shown.traj, traj)
        self.plot.visible = True
        self.verdict_md.content = pink_markdown(traj.verdict, gain_set, compute_s, shown.traj.verdict)
        self.done.set()

    def _on_error(self, generation: int, job, exc: BaseException) -> None:
        shown, gain_set = job
        if self.stale(shown, gain_set):
            return
        self.traj = None
        self.path.visible = False
        self.plot.visible = False
        self.verdict_md.content = f"**pink ({gain_set}) cannot plan this scene:** {verdict.literal(exc)}"
        self.done.set()

    def close(self) -> None:
        self._closed = True
        if self._timer is not None:
            self._timer.cancel()
        self.runner.close()

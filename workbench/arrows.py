"""The forcelets in the 3D view at the playback time, and the failure's moment highlighted.

At the row shown, :func:`forcelets.breakdown.breakdown` takes θ̈ apart again (outside the
integration loop) and :class:`ArrowView` draws, each family one scene node whose arrays are
updated in place every frame (never re-created):

- *forcelets at the tool*: one arrow per forcelet, its share of the tool's acceleration J F_i,
  in the colour of its curve in the plots (:data:`FORCELET_COLORS`);
- *obstacle push*: at every segment where the obstacle forcelet acts, the acceleration it gives
  the segment's point nearest to the obstacle (J_q F_obs^S);
- *clearance*: a stripe along every segment, on its capsule's side facing the nearest obstacle,
  coloured by its clearance (red touching, yellow at half the obstacle forcelet's range b_δ,
  green beyond it);
- *axes*: the grasp axis and the object axis, both from the tool point, so that γ shows as the
  angle between them.

Arrow lengths are the accelerations times the *arrow scale* (m per m/s²). An arrow too short to
see (or a family switched off in the legend) is parked far below the table: the arrays keep their
size, so a frame is one assignment per family. :class:`Highlight` marks the colliding link and
obstacle of an explained failure (:mod:`scenes.explain`). What a frame costs with every family on:
docs/MEASUREMENTS.md § workbench-arrows-frame.
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections import OrderedDict

import numpy as np
import viser

import scenes
from forcelets.breakdown import FORCELETS, Breakdown, breakdown, previous_acceleration, target_at_row
from workbench import plots

__all__ = ["ArrowControls", "ArrowView", "FAMILIES", "FORCELET_COLORS", "Highlight", "clearance_colors",
           "legend_markdown"]

_MAG_COLORS = {s.key: s.color for p in plots.PLOTS if p.key == "magnitudes" for s in p.series}
FORCELET_COLORS = tuple(_MAG_COLORS[f"mag_{name}"] for name in FORCELETS)  # the plots' colours
FAMILIES = {"tool": "Forcelets at the tool (J F_i)", "push": "Obstacle push at segments",
            "clearance": "Segment clearance colours", "axes": "Grasp and object axes"}
PARKED = np.array([0.0, 0.0, -50.0])  # m: where an arrow not drawn waits (far below the table)
MIN_LENGTH_M = 0.004  # an arrow shorter than this is not drawn
DEFAULT_SCALE = 0.1  # m per m/s²
AXIS_LENGTH_M = 0.12
GRASP_COLOR = (30, 170, 60)
OBJECT_COLOR = (255, 150, 0)
PUSH_COLOR = (200, 20, 60)
HIGHLIGHT_COLOR = (255, 0, 40)
CACHE_ROWS = 64


def _rgb(hex_color: str) -> tuple[int, int, int]:
    h = hex_color.lstrip("#")
    return int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16)


def clearance_colors(clearance_m: np.ndarray, range_m: float) -> np.ndarray:
    """(S, 3) uint8: red at 0 m, yellow at range/2, green at and beyond ``range_m`` (b_δ); grey where
    there is no obstacle (inf)."""
    c = np.asarray(clearance_m, dtype=float)
    x = np.clip(np.where(np.isfinite(c), c, range_m) / max(range_m, 1e-9), 0.0, 1.0)
    red = np.where(x < 0.5, 1.0, 2.0 - 2.0 * x)
    green = np.where(x < 0.5, 2.0 * x, 1.0)
    out = np.column_stack([230 * red, 200 * green, np.full_like(x, 40.0)])
    out[~np.isfinite(c)] = (150, 150, 150)
    return out.astype(np.uint8)


def legend_markdown() -> str:
    """The legend: a coloured mark per forcelet arrow, then the other families."""
    marks = " ".join(f"<span style='color:{c}'>■</span> {name.replace('_', ' ')}"
                     for name, c in zip(FORCELETS, FORCELET_COLORS))
    return (f"<small>{marks}<br><span style='color:rgb{PUSH_COLOR}'>■</span> obstacle push · clearance "
            f"<span style='color:rgb(230,0,40)'>■</span>0 <span style='color:rgb(230,200,40)'>■</span>b_δ/2 "
            f"<span style='color:rgb(0,200,40)'>■</span>≥ b_δ · <span style='color:rgb{GRASP_COLOR}'>■</span> grasp "
            f"<span style='color:rgb{OBJECT_COLOR}'>■</span> object axis</small>")


@dataclasses.dataclass(frozen=True)
class ArrowControls:
    folder: viser.GuiFolderHandle
    boxes: dict[str, viser.GuiCheckboxHandle]
    scale_slider: viser.GuiSliderHandle[float]


def build_controls(server: viser.ViserServer) -> ArrowControls:
    gui = server.gui
    with gui.add_folder("Arrows (forcelets in the scene)") as folder:
        gui.add_markdown(legend_markdown())
        boxes = {key: gui.add_checkbox(label, True) for key, label in FAMILIES.items()}
        scale = gui.add_slider("Arrow scale (m per m/s²)", 0.005, 0.3, 0.005, DEFAULT_SCALE)
    return ArrowControls(folder, boxes, scale)


class ArrowView:
    """The arrow families of the 3D view, posed at a row of the drawn movement (:meth:`show`)."""

    def __init__(self, server: viser.ViserServer, controls: ArrowControls):
        self.server = server
        self.controls = controls
        s = server.scene
        self.tool = s.add_arrows("/forcelet_arrows/tool", self._parked(len(FORCELETS)),
                                 np.array([_rgb(c) for c in FORCELET_COLORS], dtype=np.uint8),
                                 shaft_radius=0.0035, head_radius=0.009, head_length=0.02)
        self.axes = s.add_arrows("/forcelet_arrows/axes", self._parked(2),
                                 np.array([GRASP_COLOR, OBJECT_COLOR], dtype=np.uint8),
                                 shaft_radius=0.0025, head_radius=0.007, head_length=0.018)
        self.push: viser.ArrowHandle | None = None
        self.stripes: viser.LineSegmentsHandle | None = None
        self._n_segments = -1
        self._cache: OrderedDict[tuple[int, int], Breakdown] = OrderedDict()
        self._lock = threading.Lock()
        self._kin = None
        self._robot_ref = ""
        self.last_frame_ms = 0.0  # what the last :meth:`show` took
        self.last_breakdown: Breakdown | None = None
        self.error = ""  # why the last frame drew no arrows
        for box in controls.boxes.values():
            box.on_update(lambda _: self.refresh())
        controls.scale_slider.on_update(lambda _: self.refresh())
        self._last: tuple | None = None

    @staticmethod
    def _parked(n: int) -> np.ndarray:
        return np.broadcast_to(PARKED, (n, 2, 3)).astype(np.float32)

    def _segment_nodes(self, n_seg: int) -> None:
        """The per-segment nodes, built once per robot (their size is the segment count)."""
        if n_seg == self._n_segments:
            return
        s = self.server.scene
        if self.push is not None:
            self.push.remove()
            self.stripes.remove()
        self.push = s.add_arrows("/forcelet_arrows/push", self._parked(n_seg), PUSH_COLOR,
                                 shaft_radius=0.003, head_radius=0.008, head_length=0.018)
        self.stripes = s.add_line_segments("/forcelet_arrows/clearance", self._parked(n_seg),
                                           np.full((n_seg, 2, 3), 150, dtype=np.uint8), thickness=5.0)
        self._n_segments = n_seg

    def breakdown_at(self, shown, k: int) -> Breakdown:
        """Row ``k`` of ``shown`` taken apart (cached per result and row)."""
        key = (shown.generation, k)
        with self._lock:
            hit = self._cache.get(key)
            if hit is not None:
                self._cache.move_to_end(key)
                return hit
        scene = shown.scene
        robot = scenes.load_robot(scene.robot_ref)  # this thread's copy
        if self._kin is None or scene.robot_ref != self._robot_ref:
            self._kin, self._robot_ref = robot.new_state(), scene.robot_ref
        task = scene.task()
        traj = shown.traj
        target = target_at_row(traj.goals, traj.goal_switch_t, task.target_position, scene.dt_s, k)
        arrays = task.arrays()._replace(target_position=target)
        b = breakdown(robot, arrays, scene.gains(), scene.switches.codes(), traj.q[k], traj.dq[k], scene.dt_s,
                      self._kin, k * scene.dt_s, previous_acceleration(traj.dq, k, scene.dt_s))
        with self._lock:
            self._cache[key] = b
            while len(self._cache) > CACHE_ROWS:
                self._cache.popitem(last=False)
        return b

    def show(self, shown, k: int) -> None:
        """Pose every family at row ``k`` of ``shown`` (the playback's frame)."""
        start = time.perf_counter()
        self._last = (shown, k)
        on = {key: bool(box.value) for key, box in self.controls.boxes.items()}
        if not any(on.values()):
            self._hide_all()
            return
        b = self.breakdown_at(shown, k)
        self.last_breakdown = b
        scale = float(self.controls.scale_slider.value)
        p = b.p_world_tool
        self.tool.points = _arrows(np.broadcast_to(p, (len(FORCELETS), 3)), scale * b.a_world_tool_parts, on["tool"])
        axis_obj = np.asarray(shown.scene.target_axis, dtype=float)
        axis_obj = axis_obj / np.linalg.norm(axis_obj)
        self.axes.points = _arrows(np.broadcast_to(p, (2, 3)), AXIS_LENGTH_M * np.stack([b.axis_world_grasp, axis_obj]),
                                   on["axes"])
        n_seg = b.clearance_m.shape[0]
        self._segment_nodes(n_seg)
        self.push.points = _arrows(b.p_world_segment_closest, scale * b.a_world_segment_obstacle, on["push"])
        self._stripes(shown, b, on["clearance"])
        self.last_frame_ms = 1000.0 * (time.perf_counter() - start)

    def _stripes(self, shown, b: Breakdown, on: bool) -> None:
        n_seg = b.clearance_m.shape[0]
        if not on or not np.isfinite(b.clearance_m).any():
            self.stripes.points = self._parked(n_seg)
            return
        robot = scenes.load_robot(shown.scene.robot_ref)
        ends = b.p_world_segment_ends
        towards = b.p_world_obstacle_closest - b.p_world_segment_closest
        norm = np.linalg.norm(towards, axis=1, keepdims=True)
        offset = np.where(norm > 1e-9, towards / np.maximum(norm, 1e-9), 0.0) * robot.segment_radii_m[:, None]
        pts = (ends + offset[:, None, :]).astype(np.float32)
        pts[~np.isfinite(b.clearance_m)] = PARKED
        colors = clearance_colors(b.clearance_m, shown.scene.gains().obstacles.b_delta)
        self.stripes.points = pts
        self.stripes.colors = np.repeat(colors[:, None, :], 2, axis=1)

    def _hide_all(self) -> None:
        self.tool.points = self._parked(len(FORCELETS))
        self.axes.points = self._parked(2)
        if self.push is not None:
            self.push.points = self._parked(self._n_segments)
            self.stripes.points = self._parked(self._n_segments)

    def failed(self, exc: BaseException) -> None:
        """Drawing the arrows failed: say so once in the legend, and draw none until it works again."""
        self.error = f"{type(exc).__name__}: {exc}"
        self._hide_all()

    def refresh(self) -> None:
        """Draw the last row again (a legend switch or the scale changed)."""
        last = self._last
        if last is not None:
            with self.server.atomic():
                self.show(*last)


def _arrows(starts: np.ndarray, vectors: np.ndarray, on: bool) -> np.ndarray:
    """(N, 2, 3) float32 arrows from ``starts`` along ``vectors``; short ones (or all, when off) parked."""
    starts = np.asarray(starts, dtype=float)
    vectors = np.asarray(vectors, dtype=float)
    out = np.stack([starts, starts + vectors], axis=1)
    short = np.linalg.norm(vectors, axis=1) < MIN_LENGTH_M
    if not on:
        short[:] = True
    out[short] = PARKED
    return out.astype(np.float32)


class Highlight:
    """The failure's moment marked: the colliding segment as a thick red line on its capsule's surface
    facing the obstacle, and the obstacle's shape in red (until the next result or :meth:`clear`)."""

    def __init__(self, server: viser.ViserServer):
        self.server = server
        self.line = server.scene.add_line_segments("/failure_highlight", np.broadcast_to(PARKED, (1, 2, 3)).copy(),
                                                   HIGHLIGHT_COLOR, thickness=9.0)
        self.shape = None
        self._shape_color = None

    def show(self, b: Breakdown, segment: int, radius_m: float, shape=None) -> None:
        towards = b.p_world_obstacle_closest[segment] - b.p_world_segment_closest[segment]
        norm = float(np.linalg.norm(towards))
        offset = towards / norm * radius_m if norm > 1e-9 else np.zeros(3)
        self.line.points = (b.p_world_segment_ends[segment] + offset)[None].astype(np.float32)
        self.clear_shape()
        if shape is not None:
            self.shape, self._shape_color = shape, shape.color
            shape.color = HIGHLIGHT_COLOR

    def clear_shape(self) -> None:
        if self.shape is not None:
            try:
                self.shape.color = self._shape_color
            except Exception:  # noqa: BLE001 - the shape was rebuilt (an edit)
                pass
        self.shape = None

    def clear(self) -> None:
        self.line.points = np.broadcast_to(PARKED, (1, 2, 3)).astype(np.float32)
        self.clear_shape()

"""Which control makes which edit: the GUI's callbacks of a :class:`workbench.app.App`.

:func:`wire_controls` connects the panels built once (robot, files, target, switches, gains,
goals) and :func:`wire_obstacles` the obstacles' gizmos and inputs, rebuilt with every change of
the obstacle list. Each callback turns a GUI value into a scene edit (a pure function of
:mod:`workbench.edits`) that goes through :class:`workbench.edit_queue.EditQueue`, so user edits
apply in arrival order, each with its own value; nothing integrates here.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import viser

import scenes
from workbench import edits, goals_view, gui
from workbench.sync import Sync
from workbench.uploads import limit_uploads

if TYPE_CHECKING:
    from workbench.app import App

__all__ = ["gizmo_pose", "wire_controls", "wire_obstacles", "with_side"]


def gizmo_pose(gizmo: viser.TransformControlsHandle) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(position, wxyz) of a transform-controls handle, as plain tuples."""
    return tuple(float(v) for v in gizmo.position), tuple(float(v) for v in gizmo.wxyz)


def with_side(size, k: int, value: float) -> tuple[float, ...]:
    """A box's size with side ``k`` (0, 1, 2: x, y, z) set to ``value``, the others as they are."""
    sides = [float(v) for v in size]
    sides[k] = float(value)
    return tuple(sides)


def wire_controls(app: App) -> None:
    """The callbacks of the controls built once with the app."""
    c, q = app.controls, app.queue

    def on_value(handle, edit: Callable[[scenes.Scene, Any], scenes.Scene], sync: Sync = Sync.NONE) -> None:
        """The user's change of ``handle`` to ``value`` makes ``edit(scene, value)``."""
        q.on_change(handle, lambda ev, value: q.user(ev, app.edit, lambda s: edit(s, value), sync))

    q.on_change(c.robot_dropdown, lambda ev, value: q.user(ev, app.switch_robot, value))
    c.save_here_button.on_click(lambda ev: q.user(ev, app.save_to_served_file))
    q.on_change(c.scene_dropdown, lambda ev, value: q.user(ev, app.load_bundled, value))
    c.reload_button.on_click(lambda ev: q.user(ev, app.load_bundled, c.scene_dropdown.value))
    c.case_button.on_click(lambda ev: q.user(ev, app.load_case, c.case_text.value))
    c.upload_button.on_upload(app._on_upload)
    # refused as it arrives, not once viser holds all of it
    limit_uploads(app.server, c.upload_button, scenes.MAX_FILE_BYTES, app._on_upload_refused)
    c.download_button.on_click(lambda ev: app.download(ev.client))
    on_value(c.duration_slider, edits.set_duration)
    on_value(c.target_pos, lambda s, v: edits.move_target(s, position=v), Sync.TARGET | Sync.TARGET_GIZMO)
    on_value(c.target_axis, lambda s, v: edits.move_target(s, axis=v), Sync.TARGET | Sync.TARGET_GIZMO)
    c.add_button.on_click(lambda ev: q.user(ev, app.add_obstacle, c.add_kind.value))
    c.add_goal_button.on_click(lambda ev: q.user(ev, app.add_goal))
    c.clear_goals_button.on_click(lambda ev: q.user(ev, app.edit, goals_view.clear_goals, Sync.SWITCHES))
    for name, box in c.switch_boxes.items():
        on_value(box, lambda s, v, name=name: edits.set_switch(s, name, bool(v)))
    on_value(c.damping_dropdown, lambda s, v: edits.set_switch(s, "damping", v))
    on_value(c.limits_dropdown, lambda s, v: edits.set_switch(s, "joint_limits", v))
    c.presets.on_click(lambda ev: q.user(ev, app.set_all_gains, gui.PRESETS[ev.target.value]))
    for name, slider in c.gain_sliders.items():
        on_value(slider, lambda s, v, name=name: edits.set_gain(s, name, v))
    q.on_change(app.stage.target_gizmo, app._on_target_gizmo, gizmo_pose)


def wire_obstacles(app: App, version: int) -> None:
    """The callbacks of the obstacles' gizmos and inputs, just built; they carry ``version``, so
    that those of handles since removed do nothing (`App._obstacle_input`)."""
    q = app.queue
    moves = Sync.OBSTACLE_GIZMOS | Sync.OBSTACLE_INPUTS
    for i, (nodes, inputs) in enumerate(zip(app.stage.obstacles, app.controls.obstacles)):
        q.on_change(nodes.gizmo, lambda ev, pose, i=i: app._on_obstacle_gizmo(i, version, ev, pose), gizmo_pose)
        q.on_change(inputs.center, lambda ev, x, i=i: app._obstacle_input(
            ev, i, version, lambda s: edits.move_obstacle(s, i, position=x), moves))
        if inputs.axis is not None:
            q.on_change(inputs.axis, lambda ev, x, i=i: app._obstacle_input(
                ev, i, version, lambda s: edits.set_obstacle_axis(s, i, x), moves))
        if inputs.orientation is not None:
            q.on_change(inputs.orientation, lambda ev, x, i=i: app._obstacle_input(
                ev, i, version, lambda s: edits.set_obstacle_orientation(s, i, edits.parse_quaternion(x)), moves))
        for key in ("radius", "length"):
            if getattr(inputs, key) is not None:
                q.on_change(getattr(inputs, key), lambda ev, x, i=i, key=key: app._obstacle_input(
                    ev, i, version, lambda s: edits.resize_obstacle(s, i, **{key: float(x)}), Sync.OBSTACLE_SHAPES))
        for k, slider in enumerate(inputs.size or ()):
            q.on_change(slider, lambda ev, x, i=i, k=k: app._obstacle_input(
                ev, i, version, lambda s: edits.resize_obstacle(s, i, size=with_side(s.obstacles[i].size, k, x)),
                Sync.OBSTACLE_SHAPES))
        inputs.remove.on_click(lambda ev, i=i: q.user(ev, app.remove_obstacle, i)
                               if version == app._obstacle_version else None)

"""Obstacles with full poses (robots/geometry.py's ``orientation``, a unit quaternion [x, y, z, w]): the
turn of a box about its axis is kept, seen alike by the referee's exact clearance and the capsule
model's (robots/distance.py); ``axis`` stays the shorthand, bit for bit; the scene file reads and
writes the key it was given, and names it in its errors."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scene_mappings import scene_dict

import forcelets
import robots
import scenes
from robots.distance import closest_segment_obstacle, obstacle_arrays
from robots.geometry import quaternion_from_rotation, rotation_from_quaternion, rotation_from_z

HAND_Y_M, SHOULDER_Z_M = -1.07, 0.4205  # CoRA at q = 0: the arm along −y at shoulder height, radius 0.06 m
ARM_RADIUS_M = 0.06


def about_z(angle_rad: float) -> list[float]:
    return [0.0, 0.0, math.sin(0.5 * angle_rad), math.cos(0.5 * angle_rad)]


def capsule_clearance(robot: robots.Robot, q, obstacle) -> float:
    """The capsule model's clearance (m): the least over segments of the distance of the segment's axis
    to the obstacle's core (robots.distance, the engine's), less both radii."""
    arrays = obstacle_arrays([obstacle])
    points = robot.segment_points(np.asarray(q, dtype=float))
    best = math.inf
    for k, radius in enumerate(robot.segment_radii_m):
        a, b = points[2 * k], points[2 * k + 1]
        s, ox, oy, oz = closest_segment_obstacle(a, b, arrays, 0)
        gap = float(np.linalg.norm(a + s * (b - a) - np.array([ox, oy, oz])))
        best = min(best, gap - radius - arrays.radius[0])
    return best


# ---- the shapes ---------------------------------------------------------------------------------------

def test_a_box_given_by_its_axis_keeps_rotation_from_z_bit_for_bit(rng):
    for _ in range(50):
        axis = rng.normal(size=3)
        box = robots.Box(rng.normal(size=3), [0.1, 0.2, 0.3], axis)
        assert box.orientation is None
        assert np.array_equal(box.rotation, rotation_from_z(box.axis))
        assert np.array_equal(obstacle_arrays([box]).R[0], rotation_from_z(box.axis))
    assert np.array_equal(robots.Box([0, 0, 0], [1, 1, 1]).rotation, rotation_from_z([0.0, 0.0, 1.0]))


def test_an_orientation_is_the_whole_frame_and_its_z_is_the_axis(rng):
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        box = robots.Box([0, 0, 0], [0.1, 0.2, 0.3], orientation=q)
        R = box.rotation
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
        assert np.array_equal(box.axis, R[:, 2])
        np.testing.assert_allclose(rotation_from_quaternion(quaternion_from_rotation(R)), R, atol=1e-12)
        cylinder = robots.Cylinder([0, 0, 0], radius=0.04, length=0.3, orientation=q)
        np.testing.assert_allclose(cylinder.segment[1] - cylinder.segment[0], 0.3 * R[:, 2], atol=1e-12)
        assert np.array_equal(obstacle_arrays([box]).R[0], R)
    turned = robots.Box([0, 0, 0], [0.1, 0.1, 0.1], orientation=about_z(math.pi / 4))
    np.testing.assert_allclose(turned.rotation[:, 0], [math.sqrt(0.5), math.sqrt(0.5), 0.0], atol=1e-15)
    np.testing.assert_allclose(turned.axis, [0.0, 0.0, 1.0], atol=1e-15)


def test_bad_orientations_are_refused_by_name():
    with pytest.raises(ValueError, match="orientation must be a unit quaternion .* got norm 1.00001"):
        robots.Box([0, 0, 0], [1, 1, 1], orientation=[0.0, 0.0, 0.0, 1.00001])
    robots.Box([0, 0, 0], [1, 1, 1], orientation=[0.0, 0.0, 0.0, 1.0000009])  # within 1e-6
    with pytest.raises(ValueError, match="orientation must be 4 finite numbers"):
        robots.Cylinder([0, 0, 0], radius=0.1, length=0.1, orientation=[0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="give axis or orientation, not both"):
        robots.Box([0, 0, 0], [1, 1, 1], axis=[1, 0, 0], orientation=[0.0, 0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="an axis or an orientation"):
        robots.Cylinder([0, 0, 0], radius=0.1, length=0.1)
    with pytest.raises(ValueError, match="radius is required"):
        robots.Cylinder([0, 0, 0], [0, 0, 1], length=0.1)


def test_a_replaced_oriented_shape_keeps_its_orientation():
    """dataclasses.replace passes the axis back with the orientation: it is the orientation's, so accepted."""
    box = robots.Box([0, 0, 0], [0.1, 0.2, 0.3], orientation=about_z(0.3))
    moved = dataclasses.replace(box, center=np.array([0.1, 0.0, 0.0]))
    assert np.array_equal(moved.orientation, box.orientation) and np.array_equal(moved.rotation, box.rotation)
    assert moved != box and dataclasses.replace(moved, center=box.center) == box
    assert box != robots.Box([0, 0, 0], [0.1, 0.2, 0.3], orientation=about_z(0.31))


# ---- the scene file -----------------------------------------------------------------------------------

def obstacles_scene(*obstacles) -> scenes.Scene:
    return scenes.from_dict(scene_dict(obstacles=list(obstacles)))


@pytest.mark.parametrize(("obstacle", "key", "fragment"), [
    ({"shape": "box", "center": [1, 0, 0], "size": [0.1] * 3, "axis": [0, 0, 1], "orientation": [0, 0, 0, 1]},
     "obstacles[2].orientation", "give axis or orientation, not both"),
    ({"shape": "cylinder", "center": [1, 0, 0], "radius": 0.1, "length": 0.2, "orientation": [0, 0, 0, 2]},
     "obstacles[2].orientation", "must be a unit quaternion [x, y, z, w] (norm 1 within 1e-06), got norm 2"),
    ({"shape": "box", "center": [1, 0, 0], "size": [0.1] * 3, "orientation": [0, 0, 1]},
     "obstacles[2].orientation", "must be a list of 4 numbers"),
    ({"shape": "box", "center": [1, 0, 0], "size": [0.1] * 3, "orientation": [0, 0, "1", 0]},
     "obstacles[2].orientation[2]", "must be a number"),
    ({"shape": "sphere", "center": [1, 0, 0], "radius": 0.1, "orientation": [0, 0, 0, 1]},
     "obstacles[2].orientation", "unknown key"),
])
def test_scene_file_orientation_errors_name_the_key(obstacle, key, fragment):
    sphere = {"shape": "sphere", "center": [1, 0, 0], "radius": 0.1}
    with pytest.raises(scenes.SceneError) as info:
        obstacles_scene(sphere, sphere, obstacle)
    assert info.value.key == key
    assert fragment in info.value.problem


def test_the_scene_file_writes_the_key_it_was_given():
    q = about_z(0.7)
    scene = obstacles_scene(
        {"shape": "box", "center": [0.5, 0, 0.1], "size": [0.1, 0.2, 0.3], "orientation": q},
        {"shape": "box", "center": [0.5, 0, 0.1], "size": [0.1, 0.2, 0.3], "axis": [0, 1, 0]},
        {"shape": "cylinder", "center": [0.5, 0, 0.1], "radius": 0.04, "length": 0.3, "orientation": q},
        {"shape": "cylinder", "center": [0.5, 0, 0.1], "radius": 0.04, "length": 0.3})
    written = scene.to_dict()["obstacles"]
    assert [sorted(set(o) & {"axis", "orientation"}) for o in written] == [["orientation"], ["axis"]] * 2
    assert written[0]["orientation"] == q and written[1]["axis"] == [0.0, 1.0, 0.0]
    again = scenes.loads(scenes.dumps(scene))
    assert again == scene
    assert all(np.array_equal(a.rotation, b.rotation) for a, b in zip(again.obstacles, scene.obstacles))
    # a Python shape with an orientation goes into a scene as it is
    box = robots.Box([0.5, 0.0, 0.1], [0.1, 0.2, 0.3], orientation=q)
    assert scene.with_changes(obstacles=(box,)).obstacles[0] == box


# ---- the referee and the capsule model see the turn --------------------------------------------------

def test_a_box_turned_about_z_shows_its_corner_to_referee_and_capsules(cora):
    """A cube of 0.1 m, its centre 0.15 m beside CoRA's hand (q = 0): face on, 0.04 m clear; turned 45°
    about z its vertical edge comes 0.05 (√2 − 1) m nearer. The referee's exact clearance and the capsule
    model's agree (CoRA's capsules are its cylinders on their sides: slack 0)."""
    q0 = np.zeros(8)
    centre = [0.15, HAND_Y_M, SHOULDER_Z_M]
    face_on = robots.Box(centre, [0.1, 0.1, 0.1])
    turned = robots.Box(centre, [0.1, 0.1, 0.1], orientation=about_z(math.pi / 4))
    corner_m = 0.15 - 0.05 * math.sqrt(2.0) - ARM_RADIUS_M
    for box, expected in ((face_on, 0.15 - 0.05 - ARM_RADIUS_M), (turned, corner_m)):
        report = robots.CollisionReferee(cora, [box]).check(q0)
        assert report.clearance_m == pytest.approx(expected, abs=1e-6)
        assert not report.in_collision
        assert capsule_clearance(cora, q0, box) == pytest.approx(expected, abs=1e-9)
    # turned 90° it is face on again
    quarter = robots.Box(centre, [0.1, 0.1, 0.1], orientation=about_z(math.pi / 2))
    assert robots.CollisionReferee(cora, [quarter]).check(q0).clearance_m == pytest.approx(0.04, abs=1e-6)
    # nearer, the turned box is in contact where the face-on one is not
    near = [0.12, HAND_Y_M, SHOULDER_Z_M]
    assert not robots.CollisionReferee(cora, [robots.Box(near, [0.1] * 3)]).check(q0).in_collision
    assert robots.CollisionReferee(cora, [dataclasses.replace(turned, center=np.array(near))]).check(q0).in_collision


def test_referee_and_capsules_agree_on_turned_shapes_near_the_arm(cora, q_start, rng):
    """Boxes and cylinders of random full orientations within a few cm of CoRA's arm: the capsules, which
    enclose CoRA's cylinders, are never farther than the exact geometry; on the capsules' sides they agree
    (the nearest point is not at a cap: within 1 mm of it); the culled referee is the plain check."""
    agreed = apart = 0
    for trial in range(90):
        q = np.clip(q_start + rng.normal(size=8) * 0.3, cora.lower_rad, cora.upper_rad)
        points = cora.segment_points(q)
        away = rng.normal(size=3)
        centre = points[rng.integers(2, len(points))] + away / np.linalg.norm(away) * rng.uniform(0.1, 0.25)
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        obstacle = (robots.Box(centre, rng.uniform(0.03, 0.2, 3), orientation=quat) if trial % 2 else
                    robots.Cylinder(centre, radius=0.03, length=0.25, orientation=quat))
        exact = robots.CollisionReferee(cora, [obstacle]).check(q)
        assert exact == robots.CollisionReferee(cora, [obstacle], cull=False).check(q)
        capsules = capsule_clearance(cora, q, obstacle)
        if exact.in_collision:
            continue
        assert capsules <= exact.clearance_m + 1e-6
        apart += 1
        agreed += capsules == pytest.approx(exact.clearance_m, abs=1e-3)
    assert apart >= 20 and agreed >= apart // 3, (agreed, apart)


def test_a_cylinder_turned_about_its_axis_is_the_same_cylinder(cora, rng):
    axis = rng.normal(size=3)
    by_axis = robots.Cylinder([0.1, -0.9, 0.5], axis, 0.04, 0.3)
    R = rotation_from_z(by_axis.axis)
    spin = np.array([[0.6, -0.8, 0.0], [0.8, 0.6, 0.0], [0.0, 0.0, 1.0]])
    turned = robots.Cylinder([0.1, -0.9, 0.5], radius=0.04, length=0.3, orientation=quaternion_from_rotation(R @ spin))
    np.testing.assert_allclose(turned.axis, by_axis.axis, atol=1e-12)
    q = np.zeros(8)
    assert (robots.CollisionReferee(cora, [turned]).check(q).clearance_m ==
            pytest.approx(robots.CollisionReferee(cora, [by_axis]).check(q).clearance_m, abs=1e-9))
    assert capsule_clearance(cora, q, turned) == pytest.approx(capsule_clearance(cora, q, by_axis), abs=1e-12)


# ---- movements ----------------------------------------------------------------------------------------

def _with_obstacle(obstacle, goals_on: bool, duration_s: float = 12.0) -> scenes.Scene:
    scene = scenes.load_bundled("showcase-intermediate-goals")
    return scene.with_changes(obstacles=(obstacle,), intermediate_goals=(), duration_s=duration_s,
                              switches=dataclasses.replace(scene.switches, intermediate_goals=goals_on))


S = math.sqrt(0.5)
AXIS_FRAMES = [  # (axis, rotation_from_z(axis) as a quaternion [x, y, z, w] whose matrix it is bit for bit)
    ((0.0, 0.0, 1.0), (0.0, 0.0, -S, S)), ((1.0, 0.0, 0.0), (0.0, S, 0.0, S)), ((0.0, 1.0, 0.0), (-0.5, -0.5, -0.5, 0.5))]


def test_the_axis_frames_as_quaternions(rng):
    for axis, q in AXIS_FRAMES:
        assert np.array_equal(rotation_from_quaternion(q), rotation_from_z(axis))
        np.testing.assert_allclose(quaternion_from_rotation(rotation_from_z(axis)), q, atol=1e-15)
    for _ in range(50):  # any axis: its frame's quaternion gives the frame to rounding
        R = rotation_from_z(rng.normal(size=3))
        np.testing.assert_allclose(rotation_from_quaternion(quaternion_from_rotation(R)), R, atol=1e-15)


@pytest.mark.parametrize(("make", "axis", "q"), [
    (lambda c, **pose: robots.Box(c, [0.08, 0.1, 0.3], **pose), *AXIS_FRAMES[0]),
    (lambda c, **pose: robots.Box(c, [0.08, 0.1, 0.3], **pose), *AXIS_FRAMES[2]),
    (lambda c, **pose: robots.Cylinder(c, radius=0.04, length=0.3, **pose), *AXIS_FRAMES[0]),
    (lambda c, **pose: robots.Cylinder(c, radius=0.04, length=0.15, **pose), *AXIS_FRAMES[1]),
], ids=["box vertical", "box along y", "cylinder vertical", "cylinder along x"])
def test_the_axis_frame_as_an_orientation_moves_bit_for_bit_alike(make, axis, q):
    """``orientation`` the quaternion of rotation_from_z(axis) gives the very movement ``axis`` gives,
    with the planner's goals and without."""
    centre = scenes.load_bundled("showcase-intermediate-goals").obstacles[0].center
    by_axis = make(centre, axis=axis)
    by_orientation = make(centre, orientation=q)
    assert np.array_equal(by_orientation.rotation, by_axis.rotation)
    assert np.array_equal(by_orientation.axis, by_axis.axis)
    for goals_on in (False, True):
        a = scenes.simulate(_with_obstacle(by_axis, goals_on))
        b = scenes.simulate(_with_obstacle(by_orientation, goals_on))
        assert a.verdict == b.verdict
        assert np.array_equal(a.q, b.q) and np.array_equal(a.clearance, b.clearance)
        assert np.array_equal(a.goals, b.goals)


def test_a_turned_box_changes_the_movement():
    """The engine reads the turn: the box of the showcase turned 45° about z moves the arm otherwise."""
    centre = scenes.load_bundled("showcase-intermediate-goals").obstacles[0].center
    face_on = scenes.simulate(_with_obstacle(robots.Box(centre, [0.08, 0.16, 0.3]), False, 4.0))
    turned = scenes.simulate(_with_obstacle(robots.Box(centre, [0.08, 0.16, 0.3], orientation=about_z(math.pi / 4)),
                                            False, 4.0))
    assert face_on.verdict.outcome in forcelets.OUTCOMES and turned.verdict.outcome in forcelets.OUTCOMES
    assert not np.array_equal(face_on.clearance, turned.clearance)


# ---- the workbench draws the whole pose ---------------------------------------------------------------

def test_the_workbench_draws_and_turns_an_oriented_obstacle():
    from workbench import edits

    q = about_z(0.5)
    box = robots.Box([0.5, 0.0, 0.1], [0.1, 0.2, 0.3], orientation=q)
    np.testing.assert_allclose(edits.obstacle_wxyz(box), [q[3], *q[:3]], atol=1e-15)
    for axis in ((0.0, 0.0, 1.0), (0.3, -0.2, 0.9)):  # by the axis: drawn as before
        by_axis = robots.Box([0.5, 0.0, 0.1], [0.1, 0.2, 0.3], axis)
        assert np.array_equal(edits.obstacle_wxyz(by_axis), edits.wxyz_from_axis(by_axis.axis))
    scene = obstacles_scene(scenes.scene.obstacle_to_dict(box))
    assert edits.move_obstacle(scene, 0, wxyz=edits.obstacle_wxyz(box)) is scene
    turned = edits.move_obstacle(scene, 0, wxyz=[math.cos(0.6), 0.0, 0.0, math.sin(0.6)]).obstacles[0]
    assert turned.orientation is not None
    np.testing.assert_allclose(turned.rotation, rotation_from_quaternion(about_z(1.2)), atol=1e-12)


def test_the_gizmo_turns_a_box_whole_and_a_typed_axis_or_orientation_sets_it():
    from workbench import edits

    scene = obstacles_scene({"shape": "box", "center": [0.5, 0.0, 0.1], "size": [0.1, 0.2, 0.3]},
                            {"shape": "cylinder", "center": [0.5, 0.3, 0.1], "radius": 0.04, "length": 0.3})
    box, cylinder = scene.obstacles
    # moved, not turned: the shorthand stays (the gizmo's pose is the one drawn)
    moved = edits.move_obstacle(scene, 0, position=[0.4, 0.0, 0.1], wxyz=edits.obstacle_wxyz(box)).obstacles[0]
    assert moved.orientation is None and np.array_equal(moved.axis, box.axis)
    # turned about its axis: kept, as an orientation
    spin = rotation_from_z(box.axis) @ rotation_from_quaternion(about_z(0.4))
    wxyz = np.roll(quaternion_from_rotation(spin), 1)
    turned = edits.move_obstacle(scene, 0, wxyz=wxyz).obstacles[0]
    assert turned.orientation is not None
    np.testing.assert_allclose(turned.rotation, spin, atol=1e-12)
    np.testing.assert_allclose(turned.axis, box.axis, atol=1e-12)
    # a cylinder by its axis: only the axis counts
    assert edits.move_obstacle(scene, 1, wxyz=np.roll(quaternion_from_rotation(
        rotation_from_z(cylinder.axis) @ rotation_from_quaternion(about_z(0.4))), 1)) is scene
    # typed: an orientation (normalised), and an axis back to the shorthand
    q = edits.parse_quaternion("0, 0, 0.38, 0.92")
    typed = edits.set_obstacle_orientation(scene, 0, q)
    np.testing.assert_allclose(typed.obstacles[0].orientation, np.array([0, 0, 0.38, 0.92]) / math.hypot(0.38, 0.92))
    assert edits.set_obstacle_orientation(typed, 0, q) is typed
    np.testing.assert_allclose(edits.parse_quaternion(edits.format_quaternion(typed.obstacles[0])), q, atol=1e-15)
    back = edits.set_obstacle_axis(typed, 0, [0, 0, 2]).obstacles[0]
    assert back == box
    for bad in ("0, 0, 1", "a, b, c, d", "0 0 0 0"):
        with pytest.raises(ValueError, match="an orientation must be 4 numbers"):
            edits.parse_quaternion(bad)
    with pytest.raises(ValueError, match="a sphere has no orientation"):
        edits.set_obstacle_orientation(obstacles_scene({"shape": "sphere", "center": [0.5, 0, 0.1], "radius": 0.1}),
                                       0, q)


@pytest.fixture
def app():
    import workbench_app

    yield from workbench_app.started_app()


def test_the_panel_types_an_orientation_and_the_gizmo_keeps_a_turn(app):
    """Driven server-side (tests/workbench_app.py): a box's typed orientation turns its gizmo (and the
    shape on it); the gizmo turned about the box's axis and let go keeps the turn; a bad one is refused."""
    from types import SimpleNamespace

    from workbench_app import rerun

    from workbench import edits

    app.controls.add_kind.value = "box"
    rerun(app, lambda: setattr(app.controls.add_button, "value", True))
    i = len(app.scene.obstacles) - 1
    rerun(app, lambda: setattr(app.controls.obstacles[i].orientation, "value", "0, 0, 0.3826834, 0.9238795"))
    box = app.scene.obstacles[i]
    np.testing.assert_allclose(box.orientation, about_z(math.pi / 4), atol=1e-7)
    np.testing.assert_allclose(app.stage.obstacles[i].gizmo.wxyz, edits.obstacle_wxyz(box), atol=1e-15)
    gizmo = app.stage.obstacles[i].gizmo
    gizmo.wxyz = tuple(np.roll(about_z(math.pi / 3), 1))
    rerun(app, lambda: app._on_obstacle_gizmo(i, app._obstacle_version, SimpleNamespace(client=None,
                                                                                         phase="end")))
    np.testing.assert_allclose(app.scene.obstacles[i].rotation, rotation_from_quaternion(about_z(math.pi / 3)),
                               atol=1e-12)
    np.testing.assert_allclose(gizmo.wxyz, np.roll(about_z(math.pi / 3), 1), atol=1e-12)  # no snap back
    assert edits.parse_quaternion(app.controls.obstacles[i].orientation.value) == pytest.approx(
        about_z(math.pi / 3), abs=1e-12)
    scene = app.scene
    app.controls.obstacles[i].orientation.value = "1, 2, 3"
    assert app.scene is scene
    assert app.controls.error_md.visible and "orientation" in app.controls.error_md.content

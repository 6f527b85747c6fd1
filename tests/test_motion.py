"""Moving obstacles and targets (forcelets/motion.py): the motion forms, their scene-file validation,
the loop that moves them, the obstacle forcelet's relative velocity and the referee's moving pose."""

import copy

import numpy as np
import pytest

import forcelets
import robots
import scenes
from forcelets.motion import Motion, motion_arrays, place
from robots.distance import obstacle_arrays
from scenes.scene import SceneError, from_dict

# ---------------------------------------------------------------------------- the forms


def test_velocity_form_moves_linearly_from_the_centre():
    m = Motion(velocity_m_s=[0.1, 0.0, -0.05])
    p = m.position([0.5, 0.0, 0.2], [0.0, 2.0])
    assert np.allclose(p, [[0.5, 0.0, 0.2], [0.7, 0.0, 0.1]])
    assert m.rest_time_s == np.inf
    assert Motion(velocity_m_s=[0, 0, 0]).rest_time_s == 0.0


def test_waypoints_are_piecewise_linear_and_hold_the_last_point():
    m = Motion.waypoints([[0, 0, 0, 0], [1, 1, 0, 0], [3, 1, 2, 0]])
    p = m.position(None, [0.0, 0.5, 1.0, 2.0, 3.0, 10.0])
    assert np.allclose(p[:, 0], [0, 0.5, 1, 1, 1, 1])
    assert np.allclose(p[:, 1], [0, 0, 0, 1, 2, 2])
    assert m.rest_time_s == 3.0
    assert m == Motion.waypoints([[0, 0, 0, 0], [1, 1, 0, 0], [3, 1, 2, 0]])


@pytest.mark.parametrize("kwargs", [
    {}, {"velocity_m_s": [1, 2]}, {"velocity_m_s": [np.nan, 0, 0]}, {"times_s": [0, 1], "points_m": [[0, 0, 0]]},
    {"times_s": [1, 2], "points_m": [[0, 0, 0], [1, 1, 1]]}, {"times_s": [0, 0], "points_m": [[0, 0, 0], [1, 1, 1]]},
    {"velocity_m_s": [0, 0, 0], "times_s": [0], "points_m": [[0, 0, 0]]},
])
def test_a_malformed_motion_is_refused(kwargs):
    with pytest.raises(ValueError):
        Motion(**kwargs)


def test_compiled_place_matches_the_motion_and_gives_the_velocity():
    obstacles = (robots.Cylinder([0.5, 0.0, 0.15], [0, 0, 1], 0.04, 0.3), robots.Sphere([0.3, 0.3, 0.3], 0.05),
                 robots.Box([0.4, -0.3, 0.1], [0.1, 0.1, 0.2]))
    motions = (Motion(velocity_m_s=[0.0, 0.1, 0.0]), None,
               Motion.waypoints([[0, 0.4, -0.3, 0.1], [2, 0.4, -0.1, 0.1], [4, 0.6, -0.1, 0.1]]))
    arrays = obstacle_arrays(obstacles)
    motion = motion_arrays(obstacles, motions, Motion.waypoints([[0, 0.6, 0, 0.2], [1, 0.6, 0.1, 0.2]]), 0.025)
    target = np.zeros(3)
    assert motion.moving == 1 and motion.target_rest_step == 40 and motion.rest_step > 10**9
    for t in (0.0, 1.0, 3.0, 5.0):
        assert place(motion, arrays, target, t)
        assert np.allclose(arrays.center[0], [0.5, 0.1 * t, 0.15])
        assert np.allclose(arrays.p1[0] - arrays.p0[0], [0, 0, 0.3])
        assert np.allclose(arrays.center[1], [0.3, 0.3, 0.3]) and not arrays.velocity[1].any()
        assert np.allclose(arrays.center[2], motions[2].position(None, t))
        assert np.allclose(target, [0.6, 0.1 * min(t, 1.0), 0.2])
    assert np.allclose(arrays.velocity[0], [0, 0.1, 0]) and not arrays.velocity[2].any()  # t = 5: at rest
    place(motion, arrays, target, 1.0)
    assert np.allclose(arrays.velocity[2], [0, 0.1, 0])
    place(motion, arrays, target, 3.0)
    assert np.allclose(arrays.velocity[2], [0.1, 0, 0])


# ---------------------------------------------------------------------------- the scene file


@pytest.fixture(scope="module")
def base() -> dict:
    return scenes.load_bundled("default").to_dict()


def _with(base, obstacle_motion=None, target=None, drop_center=False):
    d = copy.deepcopy(base)
    if obstacle_motion is not None:
        d["obstacles"][0]["motion"] = obstacle_motion
    if drop_center:
        del d["obstacles"][0]["center"]
    if target is not None:
        d["target"] = target
    return d


def test_scene_file_motions_read_and_round_trip(base):
    d = _with(base, {"velocity": [0.0, 0.1, 0.0]})
    d["obstacles"].append({"shape": "sphere", "radius": 0.05,
                           "motion": {"waypoints": [[0, 0.4, 0.3, 0.3], [2.5, 0.4, 0.1, 0.3]]}})
    d["target"] = {"motion": {"waypoints": [[0, 0.6, 0.0, 0.2], [3, 0.6, 0.1, 0.2]]}}
    scene = from_dict(d)
    assert scene.moving and len(scene.obstacle_motions) == 2
    assert np.allclose(scene.obstacles[1].center, [0.4, 0.3, 0.3])
    assert scene.target_position == (0.6, 0.0, 0.2)
    again = scenes.loads(scenes.dumps(scene))
    assert again == scene and again.to_dict() == scene.to_dict()
    assert "center" not in again.to_dict()["obstacles"][1] and "position" not in again.to_dict()["target"]
    task = scene.task()
    assert task.moving and task.obstacle_motions == scene.obstacle_motions
    assert not scenes.load_bundled("default").moving and not scenes.load_bundled("default").task().moving


@pytest.mark.parametrize("motion, target, drop_center, key, words", [
    ({"velocity": [0, 0.1]}, None, False, "obstacles[0].motion.velocity", "3 numbers"),
    ({"velocity": [0, float("inf"), 0]}, None, False, "obstacles[0].motion.velocity[1]", "finite"),
    ({"velocity": [0, 20.0, 0]}, None, False, "obstacles[0].motion.velocity", "at most 10"),
    ({"velocity": [0, 0.1, 0], "waypoints": [[0, 0, 0, 0]]}, None, False, "obstacles[0].motion", "one of"),
    ({"speed": 1}, None, False, "obstacles[0].motion.speed", "unknown key"),
    ([0, 0.1, 0], None, False, "obstacles[0].motion", "mapping"),
    ({"waypoints": [[0, 0.5, 0, 0.1]]}, None, False, "obstacles[0].center", "must be omitted"),
    ({"waypoints": []}, None, True, "obstacles[0].motion.waypoints", "at least one"),
    ({"waypoints": [[1, 0.5, 0, 0.1]]}, None, True, "obstacles[0].motion.waypoints[0][0]", "must be 0"),
    ({"waypoints": [[0, 0.5, 0, 0.1], [2, 0.5, 0, 0.1], [1, 0.5, 0, 0.1]]}, None, True,
     "obstacles[0].motion.waypoints[2][0]", "ascend"),
    ({"waypoints": [[0, 0.5, 0, 0.1], [0, 0.5, 0, 0.1]]}, None, True, "obstacles[0].motion.waypoints[1][0]", "ascend"),
    ({"waypoints": [[0, 0.5, 0]]}, None, True, "obstacles[0].motion.waypoints[0]", "4 numbers"),
    ({"waypoints": [[0, 0.5, "a", 0.1]]}, None, True, "obstacles[0].motion.waypoints[0][2]", "number"),
    ({"waypoints": [[0, 0.5, 0, 500.0]]}, None, True, "obstacles[0].motion.waypoints[0][1:][2]", "within"),
    (None, {"position": [0.6, 0, 0.2], "motion": {"velocity": [0, 0.1, 0]}}, False, "target.motion.velocity",
     "waypoints only"),
    (None, {"position": [0.6, 0, 0.2], "motion": {"waypoints": [[0, 0.6, 0, 0.2]]}}, False, "target.position",
     "must be omitted"),
    (None, {"motion": {"waypoints": [[0, 0.6, 0, 0.2], [-1, 0.6, 0, 0.2]]}}, False,
     "target.motion.waypoints[1][0]", "ascend"),
    (None, {"axis": [0, 0, 1]}, False, "target.position", "required key missing"),
])
def test_a_malformed_motion_in_a_scene_file_names_its_key(base, motion, target, drop_center, key, words):
    with pytest.raises(SceneError) as err:
        from_dict(_with(base, motion, target, drop_center))
    assert err.value.key == key, str(err.value)
    assert words in err.value.problem, str(err.value)


def test_motions_must_be_one_per_obstacle_and_follow_a_drag():
    scene = scenes.load_bundled("default")
    with pytest.raises(SceneError, match="one motion"):
        scene.with_changes(obstacle_motions=(None, None))
    path = Motion.waypoints([[0, *scene.obstacles[0].center], [2, 0.5, 0.1, 0.15]])
    moving = scene.with_changes(obstacle_motions=(path,))
    dragged = moving.with_changes(obstacles=(robots.Cylinder([0.5, -0.2, 0.15], [0, 0, 1], 0.04, 0.3),))
    assert np.allclose(dragged.obstacle_motions[0].points_m, [[0.5, -0.2, 0.15], [0.5, 0.0, 0.15]])
    assert scene.with_changes(obstacle_motions=(None,)).obstacle_motions == ()


# ---------------------------------------------------------------------------- the dynamics


def _resting_scene(seen_speed_m_s: float = 0.1) -> scenes.Scene:
    """CoRA at rest at its default start, its target where its tool is (held there for 6 s), and a
    sphere moving at 0.1 m/s into its forearm from the side."""
    scene = scenes.load_bundled("default")
    robot = scene.load_robot()
    st = robot.new_state()
    st.q[:] = scene.start
    robot.kinematics(st.q, st.dq, out=st)
    p = st.p_world_tool.copy()
    return scene.with_changes(
        obstacles=(robots.Sphere([0.15, -0.75, 0.19], 0.05),),
        obstacle_motions=(Motion(velocity_m_s=[0.0, seen_speed_m_s, 0.0]),),
        target_position=tuple(p), target_motion=Motion(times_s=[0.0, 6.0], points_m=[p, p]), duration_s=6.0)


@pytest.fixture(scope="module")
def resting_runs():
    scene = _resting_scene()
    return scene, scenes.simulate(scene), scenes.simulate(scene, obstacle_velocity_seen=False)


def test_a_resting_arm_is_avoided_by_an_obstacle_moving_into_it(resting_runs):
    scene, seen, blind = resting_runs
    # the sphere passes where the forearm was: told how it moves, the arm gets out of its way ...
    assert seen.verdict.outcome != "collision" and seen.verdict.min_clearance_m > 0.005
    assert np.abs(seen.p_tool - seen.p_tool[0]).max() > 0.05
    # ... in the world frame (a resting segment has no approach speed) it is hit
    assert blind.verdict.outcome == "collision" and blind.verdict.collision_link == "forearm_roll_link"
    assert blind.verdict.time_s < 3.0


def test_the_trajectory_records_where_the_obstacles_and_target_were(resting_runs):
    scene, seen, _ = resting_runs
    assert seen.obstacle_positions.shape == (len(seen), 1, 3)
    assert np.allclose(seen.obstacle_positions[:, 0, 1], -0.75 + 0.1 * seen.t)
    cols = seen.columns()
    assert np.array_equal(cols["obstacle1_y"], seen.obstacle_positions[:, 0, 1])
    assert np.allclose(cols["target_x"], scene.target_position[0])
    assert "obstacle1_x" not in scenes.simulate(scene.with_changes(obstacle_motions=(), target_motion=None,
                                                                   duration_s=0.5)).columns()


def test_the_referee_judges_the_obstacle_where_it_is(cora):
    scene = scenes.load_bundled("default")
    ref = robots.CollisionReferee(cora, scene.obstacles)
    q = np.array(scene.start)
    here = ref.check(q).clearance_m
    ref.place_obstacles([[5.0, 5.0, 0.15]])
    assert ref.check(q).clearance_m > here + 4.0
    ref.place_obstacles([scene.obstacles[0].center])
    assert ref.check(q).clearance_m == pytest.approx(here, abs=1e-9)


def test_reached_is_judged_only_once_the_target_rests():
    scene = scenes.load_bundled("default")
    p = np.array(scene.target_position)
    path = Motion.waypoints([[0, *p], [4, *(p + [0.0, 0.08, 0.0])]])
    traj = scenes.simulate(scene.with_changes(target_motion=path, obstacles=()))
    assert traj.verdict.outcome == "reached" and traj.verdict.time_s >= 4.0
    assert np.linalg.norm(traj.p_tool[-1] - (p + [0.0, 0.08, 0.0])) <= 0.01


def test_both_loops_agree_with_moving_obstacles(cora):
    scene = _resting_scene().with_changes(duration_s=2.5)
    task = scene.task()
    a = forcelets.integrate(cora, task, scene.start, scene.gains(), scene.switches, duration_s=2.5)
    b = forcelets.integrate(cora, task, scene.start, scene.gains(), scene.switches, duration_s=2.5, path="reference")
    assert len(a) == len(b) and np.abs(a.q - b.q).max() < 1e-9
    assert np.abs(a.q - a.q[0]).max() > 0.01  # it moved: the obstacle came


def test_an_obstacle_moving_at_zero_velocity_gives_the_static_trajectory_bit_for_bit(cora):
    scene = scenes.load_bundled("default").with_changes(duration_s=3.0)
    still = scenes.simulate(scene)
    zero = scenes.simulate(scene.with_changes(obstacle_motions=(Motion(velocity_m_s=[0.0, 0.0, 0.0]),)))
    assert zero.obstacle_positions is not None  # the motion path ran
    for name in ("q", "dq", "scalars", "clearance"):
        assert np.array_equal(getattr(still, name), getattr(zero, name)), name

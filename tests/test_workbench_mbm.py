"""The workbench on real scenes (issue 27, point 6): *Open scene file…* takes a MoveIt planning scene (YAML, or
``.scene`` text) onto the robot shown; a MotionBenchMaker problem opens by ``mbm:<scenario>/<NNNN>`` from the
*Scene* tab, ``workbench serve`` and ``workbench run``; its shelves are drawn, dragged and turned like any
obstacle. Problems come from tests/fixtures/mbm/problems (never a download); the app is driven server-side
(tests/workbench_app.py).
"""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import viser.transforms as vtf
import workbench_app
from workbench_app import TIMEOUT, rerun, same_plots, snapshot

import robots
import scenes
from scenes.mbm.problems import ROBOT_DESCRIPTION
from scenes.uploaded import load_upload, upload_kind
from workbench import cli, cmd_serve, edits, gui
from workbench.app import App
from workbench.scene_refs import load_scene, mbm_scene, serve_target

FIXTURES = Path(__file__).resolve().parent / "fixtures"
PROBLEMS = FIXTURES / "mbm" / "problems"
MOVEIT = FIXTURES / "moveit"
SHELF = "mbm:bookshelf_small/0007"
SHELF_SCENE = PROBLEMS / "bookshelf_small_panda" / "scene0007.yaml"


@pytest.fixture(scope="module")
def panda_scene():
    return scenes.load_bundled("default-panda")


@pytest.fixture
def app():
    yield from workbench_app.started_app()


@pytest.fixture
def panda_app(panda_scene):
    a = App(scene=panda_scene, port=0, light=True, autoplay=False, mbm_problems=PROBLEMS)
    try:
        assert a.wait_results(1, TIMEOUT), "no first result"
        yield a
    finally:
        a.close()


# ---- the upload read (scenes/uploaded.py) -------------------------------------------------------------------


def test_a_planning_scene_yaml_brings_its_obstacles_and_its_start_onto_the_scene_shown(panda_scene):
    opened = load_upload("ros_scene.yaml", (MOVEIT / "ros_scene.yaml").read_bytes(), current=panda_scene,
                         robot_dir=None)
    imported = scenes.from_moveit(MOVEIT / "ros_scene.yaml", robot="panda")
    assert opened.obstacles == imported.obstacles and len(opened.obstacles) == 3
    # its robot_state names the Panda's seven joints within their limits: that is the start
    np.testing.assert_allclose(opened.start, [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    assert opened.start != panda_scene.start
    assert (opened.robot, opened.target_position, opened.target_axis) == \
        (panda_scene.robot, panda_scene.target_position, panda_scene.target_axis)
    assert opened.gains() == panda_scene.gains() and opened.switches == panda_scene.switches
    assert opened.name == "ros_table" and "robot_state" in opened.description


@pytest.mark.parametrize("name, fixture", [("rack_newer.scene", "rack_newer.scene"),
                                           ("rack.txt", "rack_older.scene")])  # by its name, or by its text
def test_a_scene_text_file_brings_its_obstacles_and_keeps_the_start(panda_scene, name, fixture):
    opened = load_upload(name, (MOVEIT / fixture).read_bytes(), current=panda_scene, robot_dir=None)
    assert opened.obstacles == scenes.from_moveit(MOVEIT / fixture, robot="panda").obstacles
    assert [o.kind for o in opened.obstacles] == ["box", "cylinder", "sphere"]
    assert opened.start == panda_scene.start and opened.target_position == panda_scene.target_position


def test_an_mbm_planning_scene_whose_robot_state_is_beyond_a_limit_keeps_the_start(panda_scene):
    opened = load_upload("scene0007.yaml", SHELF_SCENE.read_bytes(), current=panda_scene, robot_dir=None)
    assert len(opened.obstacles) == 7 and opened.start == panda_scene.start  # its robot_state is all zeros
    assert "outside the limits of joint 'panda_joint4'" in opened.description
    assert opened.name == "scene0007"  # the message's name is empty: the file's
    boxes = [o for o in opened.obstacles if isinstance(o, robots.Box)]
    assert len(boxes) == 4 and all(b.orientation is not None for b in boxes)  # the shelf turned about z


def test_a_scene_file_upload_is_read_as_before(panda_scene):
    text = scenes.dumps(scenes.load_bundled("default")).encode()
    assert load_upload("mine.yaml", text, current=panda_scene, robot_dir=None) == scenes.load_bundled("default")


@pytest.mark.parametrize("name, content, words", [
    ("mixed.yaml", b"robot: panda\nworld: {collision_objects: []}\n", "robot) and of a MoveIt PlanningScene (world"),
    ("request.yaml", (MOVEIT / "ros_request.yaml").read_bytes(), "MotionPlanRequest holds no obstacles"),
    ("cone.yaml", b"world:\n  collision_objects:\n    - id: c\n      primitives: [{type: cone, dimensions: [1, 1]}]\n"
                  b"      primitive_poses: [{position: [0, 0, 0], orientation: [0, 0, 0, 1]}]\n",
     "world.collision_objects[0].primitives[0].type: cone is not supported"),
    ("mesh.yaml", b"world:\n  collision_objects:\n    - id: m\n      meshes: [{}]\n",
     "world.collision_objects[0].meshes: meshes are not supported"),
    ("broken.scene", b"name\n* thing\nbox\n0.1 0.1\n.\n", "line 3: object 'thing''s shape count"),
    ("big.scene", b"x" * (scenes.MAX_FILE_BYTES + 1), f"larger than {scenes.MAX_FILE_BYTES} bytes"),
])
def test_a_bad_moveit_upload_names_the_problem(panda_scene, name, content, words):
    with pytest.raises(scenes.SceneError) as err:
        load_upload(name, content, current=panda_scene, robot_dir=None)
    assert words in str(err.value)


def test_upload_kind_by_keys():
    assert upload_kind({"world": {}, "name": "x"}) == "planning-scene"
    assert upload_kind({"robot_state": {}}) == "planning-scene"
    assert upload_kind({"robot": "panda", "name": "x"}) == "scene"
    assert upload_kind([1, 2]) == "scene"  # the scene reader says what is wrong with it


# ---- the upload in the app ------------------------------------------------------------------------------------


def test_the_open_button_takes_a_planning_scene_and_draws_its_obstacles(panda_app):
    start, target = panda_app.scene.start, panda_app.scene.target_position
    rerun(panda_app, lambda: panda_app.upload("ros_scene.yaml", (MOVEIT / "ros_scene.yaml").read_bytes()))
    assert len(panda_app.scene.obstacles) == 3 and panda_app.scene.start != start
    assert panda_app.scene.target_position == target and panda_app.shown.scene == panda_app.scene
    assert len(panda_app.stage.obstacles) == len(panda_app.controls.obstacles) == 3
    assert all(c.folder.expand_by_default for c in panda_app.controls.obstacles)  # a few: open
    rerun(panda_app, lambda: panda_app.upload("rack.scene", (MOVEIT / "rack_older.scene").read_bytes()))
    assert [o.kind for o in panda_app.scene.obstacles] == ["box", "cylinder", "sphere"]


def test_a_bad_planning_scene_upload_shows_the_error_and_changes_nothing(app):
    scene, generation, before = app.scene, app.runner.generation, snapshot(app)
    # CoRA has no panda_link0, which the scene's fixed frames name
    assert app.upload("ros_scene.yaml", (MOVEIT / "ros_scene.yaml").read_bytes()) is None
    assert app.scene is scene and app.runner.generation == generation and same_plots(before, snapshot(app))
    assert "ros_scene.yaml" in app.last_error and "unknown frame 'panda_link0'" in app.last_error
    assert app.controls.error_md.visible


def test_the_page_says_what_it_opens():
    assert ".scene" in gui.UPLOAD_TYPES
    assert "robot_state" in gui.HELP and "mbm:bookshelf_small/0007" in gui.HELP


# ---- MotionBenchMaker problems by id ---------------------------------------------------------------------------


def test_an_mbm_id_is_the_benchmark_s_scene():
    from scenes.mbm import open_problems
    from scenes.mbm.treatment import problem_scene

    scene = mbm_scene(SHELF, PROBLEMS)
    bench, exclusion, _ = problem_scene(open_problems(PROBLEMS), "bookshelf_small/0007", intermediate_goals=True)
    assert exclusion is None
    assert scene.name == SHELF and scene.robot == ROBOT_DESCRIPTION and scene.duration_s == 60.0  # MBM's Panda
    assert scene.with_changes(description="") == bench.with_changes(description="")
    assert mbm_scene("bookshelf_small/0007", PROBLEMS) == scene  # the prefix may be left out


@pytest.mark.parametrize("ref, words", [
    ("mbm:shelf/0007", "'shelf/0007' is not a MotionBenchMaker problem id"),
    ("mbm:bookshelf_small/7", "<scenario>/<NNNN>"),
    ("mbm:bookshelf_small/0002", "no MotionBenchMaker problem bookshelf_small/0002 in"),
])
def test_an_unknown_mbm_id_names_it_and_lists_the_scenarios(ref, words):
    with pytest.raises(scenes.SceneError) as err:
        mbm_scene(ref, PROBLEMS)
    assert words in str(err.value)
    assert "bookshelf_small, bookshelf_tall, bookshelf_thin, box, cage, table_pick, table_under_pick" in str(err.value)


def test_missing_problems_are_an_error_not_a_download(tmp_path):
    with pytest.raises(scenes.SceneError, match="no such file or directory"):
        mbm_scene(SHELF, tmp_path / "nowhere")


def test_serve_resolves_an_mbm_id_to_a_scene_without_a_file(tmp_path):
    target = serve_target(SHELF, PROBLEMS)
    assert target.path is None and target.scene == mbm_scene(SHELF, PROBLEMS)
    path = tmp_path / "mine.yaml"
    assert serve_target(str(path)) == (None, path)  # a new file: created from the default scene
    scenes.save(scenes.load_bundled("default"), path)
    assert serve_target(str(path)) == (scenes.load_bundled("default"), path)
    assert serve_target(None) == (None, None)


def test_serve_refuses_a_bad_id_before_it_starts(capsys):
    assert cmd_serve.serve("mbm:bookshelf_small/0002", port=0, problems=str(PROBLEMS)) == 2
    assert "cannot open mbm:bookshelf_small/0002" in capsys.readouterr().out
    args = cli.build_parser().parse_args(["serve", SHELF, "--problems", str(PROBLEMS)])
    assert (args.scene, args.problems) == (SHELF, str(PROBLEMS))


def test_run_takes_an_mbm_id(capsys):
    assert load_scene(SHELF, PROBLEMS) == mbm_scene(SHELF, PROBLEMS)
    code = cli.main(["run", SHELF, "--problems", str(PROBLEMS), "--json", "--no-intermediate-goals"])
    out = json.loads(capsys.readouterr().out)
    assert out["scene"] == SHELF and out["robot"] == ROBOT_DESCRIPTION  # MBM's Panda
    assert code == (0 if out["outcome"] == "reached" else 1)
    assert cli.main(["run", "mbm:nope/0001", "--problems", str(PROBLEMS)]) == 2
    assert "not a MotionBenchMaker problem id" in capsys.readouterr().err


def test_an_mbm_scene_s_route_is_seeded_by_the_request_s_goal(monkeypatch):
    """workbench run and the workbench pass an MBM problem's goal configuration as the route's first goal seed
    (as workbench benchmark mbm does); any other scene, or the switch off, none."""
    import dataclasses

    from scenes.mbm import open_problems
    from scenes.mbm.treatment import goal_configuration
    from workbench.scene_refs import goal_seeds

    scene = mbm_scene(SHELF, PROBLEMS)
    routed = scene.with_changes(switches=dataclasses.replace(scene.switches, global_route=True))
    q_goal = goal_configuration(open_problems(PROBLEMS).read("bookshelf_small/0007")[1], scene.load_robot().joint_names)
    (seed,) = goal_seeds(routed, PROBLEMS)
    np.testing.assert_array_equal(seed, q_goal)
    assert goal_seeds(scene, PROBLEMS) == ()  # the switch off
    assert goal_seeds(routed.with_changes(name="my shelf"), PROBLEMS) == ()
    passed = {}

    def simulate(scene, **kwargs):
        passed.update(kwargs)
        raise ValueError("stop here")

    monkeypatch.setattr(scenes, "simulate", simulate)
    assert cli.main(["run", SHELF, "--problems", str(PROBLEMS), "--global-route"]) == 2
    np.testing.assert_array_equal(passed["goal_seeds_rad"][0], q_goal)
    app = SimpleNamespace(mbm_problems=PROBLEMS)
    passed.clear()
    with pytest.raises(ValueError):
        App._work(app, routed, lambda: False)
    np.testing.assert_array_equal(passed["goal_seeds_rad"][0], q_goal)


def test_the_scene_tab_opens_an_mbm_problem_and_refuses_an_unknown_one(app):
    assert app.controls.case_text.label == "Case or MBM id" and "mbm:" in app.controls.case_text.hint
    app.mbm_problems = PROBLEMS
    scene = app.scene
    app.controls.case_text.value = "mbm:nope/0001"
    app.controls.case_button.value = True
    assert app.scene is scene and "'nope/0001' is not a MotionBenchMaker problem id" in app.last_error
    assert "bookshelf_small, bookshelf_tall" in app.controls.error_md.content
    app.controls.case_text.value = SHELF
    rerun(app, lambda: setattr(app.controls.case_button, "value", True))
    assert app.scene == mbm_scene(SHELF, PROBLEMS) and app.shown.scene == app.scene
    assert app.stage.arm.robot_ref == ROBOT_DESCRIPTION  # MBM's Panda, its fingers 0.065 m open
    assert app.controls.file_md.content == gui.file_note(None, True)  # no file of the user's: download it
    sent = []
    app.server.send_file_download = lambda name, content, **kw: sent.append((name, content))
    content = app.download()
    assert sent == [("mbm_bookshelf_small_0007.yaml", content)]  # the id's ':' and '/' are no path
    assert scenes.loads(content) == app.scene
    # the survey's ids still work
    app.controls.case_text.value = "s2-t17-o13"
    rerun(app, lambda: setattr(app.controls.case_button, "value", True))
    assert app.scene.name != SHELF


# ---- the shelves drawn, dragged and turned ---------------------------------------------------------------------


def test_the_shelves_are_drawn_dragged_and_turned_like_any_obstacle(panda_app):
    rerun(panda_app, lambda: panda_app.load_case(SHELF))
    scene = panda_app.scene
    assert len(panda_app.stage.obstacles) == len(panda_app.controls.obstacles) == len(scene.obstacles) == 7
    assert [c.folder.expand_by_default for c in panda_app.controls.obstacles] == [False] * 7  # > 6: collapsed
    for obs, nodes in zip(scene.obstacles, panda_app.stage.obstacles):
        np.testing.assert_allclose(nodes.gizmo.position, obs.center)
        np.testing.assert_allclose(vtf.SO3(np.array(nodes.gizmo.wxyz)).as_matrix(), obs.rotation, atol=1e-12)
        if isinstance(obs, robots.Box):
            np.testing.assert_allclose(nodes.shape.dimensions, obs.size)
    i = next(k for k, o in enumerate(scene.obstacles) if isinstance(o, robots.Box))  # shelf_bottom
    shelf = scene.obstacles[i]
    assert abs(shelf.rotation[0, 1]) > 0.5  # turned about z (0.77 rad): not the axis shorthand's frame
    # a drag moves it, and only it, and keeps its turn
    gizmo = panda_app.stage.obstacles[i].gizmo
    moved_to = tuple(np.array(shelf.center) + (0.05, -0.1, 0.0))
    gizmo.position = moved_to
    generation = rerun(panda_app, lambda: panda_app._on_obstacle_gizmo(
        i, panda_app._obstacle_version, SimpleNamespace(client=None, phase="end")))
    dragged = panda_app.scene.obstacles[i]
    np.testing.assert_allclose(dragged.center, moved_to)
    np.testing.assert_allclose(dragged.rotation, shelf.rotation, atol=1e-12)
    assert panda_app.scene.obstacles[:i] + panda_app.scene.obstacles[i + 1:] == \
        scene.obstacles[:i] + scene.obstacles[i + 1:]
    assert panda_app.shown.generation == generation and panda_app.shown.scene.obstacles[i] == dragged
    np.testing.assert_allclose(panda_app.controls.obstacles[i].center.value, moved_to)
    # a turn of 0.3 rad more about z: the box takes the whole frame, drawn and typed
    turned = vtf.SO3.from_z_radians(0.3) @ vtf.SO3(np.array(gizmo.wxyz))
    gizmo.wxyz = tuple(turned.wxyz)
    rerun(panda_app, lambda: panda_app._on_obstacle_gizmo(
        i, panda_app._obstacle_version, SimpleNamespace(client=None, phase="end")))
    box = panda_app.scene.obstacles[i]
    np.testing.assert_allclose(box.rotation, turned.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(box.size, shelf.size)
    np.testing.assert_allclose(box.center, moved_to)
    np.testing.assert_allclose(vtf.SO3(np.array(gizmo.wxyz)).as_matrix(), box.rotation, atol=1e-12)
    assert panda_app.controls.obstacles[i].orientation.value == edits.format_quaternion(box)
    assert panda_app.shown.scene.obstacles[i] == box

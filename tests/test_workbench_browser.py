"""The workbench in a real headless Chromium (Debian's; never a playwright download).

Marked ``browser``. Skipped when chromium or playwright is missing, unless CI=true.
The app runs in test mode (no shadows, no environment map: software WebGL).
"""

from __future__ import annotations

import os
import shutil

import numpy as np
import polling
import pytest
from viser import transforms as vtf

import scenes
from workbench import edits, plots
from workbench.app import App

pytestmark = pytest.mark.browser

CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None)
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
HIDE_NOTIFICATIONS = ".mantine-Notifications-root{display:none !important}"
TIMEOUT = 60.0


def wait_for(predicate, timeout=TIMEOUT, interval=0.02):
    return polling.wait_for(predicate, timeout, interval)


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        if os.environ.get("CI") == "true":
            raise
        pytest.skip("the playwright package is not installed")
    if CHROMIUM is None:
        if os.environ.get("CI") == "true":
            pytest.fail("CI=true and no chromium")
        pytest.skip("no chromium (apt-get install -y chromium)")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        yield b
        b.close()


@pytest.fixture
def app():
    a = App(port=0, light=True, autoplay=False)
    try:
        assert a.wait_results(1, TIMEOUT)
        yield a
    finally:
        a.close()


def open_page(browser, app, clients_before=0):
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    page.goto(app.url)
    assert wait_for(lambda: len(app.server.get_clients()) > clients_before), "the page never connected"
    page.add_style_tag(content=HIDE_NOTIFICATIONS)
    return page


def control_of(page, label: str):
    """The control a GUI label is for (a label's ``for`` is its control's id)."""
    lab = page.locator("label", has_text=label).first
    lab.wait_for(timeout=TIMEOUT * 1000)
    return page.locator(f"[id='{lab.get_attribute('for')}']")


def slider_number_box(page, label: str):
    return control_of(page, label).locator("xpath=..").locator("input:not([type=hidden])").first


def uplot_x_length(page) -> list[int]:
    return page.evaluate("Object.values(window.__viserTestpoints.uplots).map(u => u.chart.data[0].length)")


def uplot_series(page, title_fragment: str, series: int) -> list[float]:
    return page.evaluate(
        """([frag, k]) => {
            for (const u of Object.values(window.__viserTestpoints.uplots)) {
                const el = u.chart.root.querySelector(".u-title");
                const t = el ? el.textContent : "";
                if (t.includes(frag)) return Array.from(u.chart.data[k]);
            }
            return null; }""", [title_fragment, series])


def test_two_tabs_share_one_scene(browser, app):
    p1 = open_page(browser, app)
    p2 = open_page(browser, app, clients_before=1)
    try:
        for page in (p1, p2):
            page.get_by_role("tab", name="Gains").click()
            assert wait_for(lambda page=page: page.evaluate(
                "Object.keys((window.__viserTestpoints||{}).uplots||{}).length") == len(plots.PLOTS))
        before = uplot_series(p2, "Distance to target", 1)
        box = slider_number_box(p1, "v_des (m/s)")
        box.fill("0.3")
        box.press("Enter")
        # the server has the edit, and re-ran it
        assert wait_for(lambda: app.scene.gains().flat()["v_des"] == 0.3)
        assert app.wait_current(TIMEOUT)
        # the other tab shows the new value and the new plot
        other = slider_number_box(p2, "v_des (m/s)")
        assert wait_for(lambda: other.input_value() == "0.3", timeout=20)
        assert wait_for(lambda: uplot_series(p2, "Distance to target", 1) != before, timeout=20)
        # and the verdict text in both pages is the server's
        headline = app.controls.verdict_md.content.splitlines()[0].removeprefix("### ")
        for page in (p1, p2):
            page.get_by_text(headline).first.wait_for(timeout=20000)
    finally:
        p1.close()
        p2.close()


def test_a_malformed_upload_in_the_page_shows_the_error(browser, app, tmp_path):
    page = open_page(browser, app)
    try:
        scene, generation = app.scene, app.runner.generation
        bad = tmp_path / "bad.yaml"
        bad.write_text("robot: cora\nstart: [0, 0]\ntarget: {position: [0.6, 0, 0.2]}\n")
        page.locator("input[type=file]").set_input_files(str(bad))
        assert wait_for(lambda: app.controls.error_md.visible)
        page.get_by_text("bad.yaml: start").first.wait_for(timeout=20000)
        assert app.scene is scene and app.runner.generation == generation
        # a good file through the same button replaces the scene
        good = tmp_path / "good.yaml"
        scenes.save(scene.with_changes(name="good", target_position=(0.5, 0.1, 0.2)), good)
        page.locator("input[type=file]").set_input_files(str(good))
        assert wait_for(lambda: app.scene.name == "good")
        assert app.wait_current(TIMEOUT)
        assert wait_for(lambda: not app.controls.error_md.visible)
        np.testing.assert_allclose(app.stage.target_gizmo.position, (0.5, 0.1, 0.2))
    finally:
        page.close()


def _project(camera, box, point):
    """Pixel of a world point in the page (viser's camera: OpenCV axes, vertical fov)."""
    from viser import transforms as vtf

    R = vtf.SO3(np.asarray(camera.wxyz, dtype=float)).as_matrix()
    pc = R.T @ (np.asarray(point, dtype=float) - camera.position)
    f = 0.5 * box["height"] / np.tan(0.5 * camera.fov)
    return box["x"] + 0.5 * box["width"] + f * pc[0] / pc[2], box["y"] + 0.5 * box["height"] + f * pc[1] / pc[2]


def _drag(page, camera, box, grab, drop) -> None:
    """Mouse down at world point ``grab``, ten moves to ``drop``, mouse up."""
    x0, y0 = _project(camera, box, grab)
    x1, y1 = _project(camera, box, drop)
    page.mouse.move(x0, y0)
    page.mouse.down()
    for k in range(1, 11):
        page.mouse.move(x0 + (x1 - x0) * k / 10, y0 + (y1 - y0) * k / 10)
    page.mouse.up()


def test_dragging_the_target_gizmo_reruns_and_live_a_drag_of_the_obstacle_changes_the_running_movement(browser, app):
    """One page: the target dragged with the mouse re-runs the movement; then live mode (workbench/live.py)
    switched on in the page, the obstacle dragged while the movement runs, and the running movement,
    not a re-run, takes the drag at its next step, goes another way and still reaches."""
    app.stage.arm.urdf_view.show_visual = False  # the arm hidden: cheap software frames while it moves live
    page = open_page(browser, app)
    try:
        client = next(iter(app.server.get_clients().values()))
        assert wait_for(lambda: client.camera.image_width > 0)
        boxes = [c.bounding_box() for c in page.locator("canvas").all()]
        box = max((b for b in boxes if b), key=lambda b: b["width"] * b["height"])  # the 3D view, not a plot
        start = np.array(app.scene.target_position)
        axis = np.array(app.scene.target_axis)
        generation = app.runner.generation
        # grab the gizmo's x arrow and pull it 0.1 m along x
        _drag(page, client.camera, box, start + [0.6 * 0.18, 0.0, 0.0], start + [0.6 * 0.18 + 0.1, 0.0, 0.0])
        assert wait_for(lambda: app.scene.target_position[0] > start[0] + 0.07), app.scene.target_position
        assert app.wait_current(TIMEOUT)
        moved = np.array(app.scene.target_position)
        assert abs(moved[0] - (start[0] + 0.1)) < 0.03
        np.testing.assert_allclose(moved[1:], start[1:], atol=1e-6)
        np.testing.assert_allclose(app.scene.target_axis, axis, atol=1e-6)
        assert app.runner.generation > generation
        assert app.shown.scene.target_position == app.scene.target_position
        np.testing.assert_allclose(app.controls.target_pos.value, moved)  # the typed inputs follow the drag

        # live mode: the movement without the obstacle's drag is the one just run (live steps are the
        # batch integration's bit for bit: tests/test_workbench_live.py)
        undragged, generation = app.shown.traj, app.runner.generation
        center = np.array(app.scene.obstacles[0].center)
        control_of(page, "Live").click()  # the switch in the page
        assert wait_for(lambda: app.live.on and app.live.engine.steps >= 1, interval=0.002), "live mode never started"
        engine = app.live.engine
        app.live.toggle_pause()  # held still for the drag, early in the movement (a click in a loaded page is late)
        step_at_drag = engine.steps
        assert step_at_drag < len(undragged) // 2, (step_at_drag, len(undragged))
        page.get_by_role("button", name="Resume").wait_for(timeout=TIMEOUT * 1000)  # the page shows the pause
        # grab the obstacle gizmo's x arrow (a vertical cylinder's gizmo is turned: its x is the world's -y)
        # and pull it back 0.06 m, so the obstacle moves 0.06 m to the left, away from the reach
        x_gizmo = vtf.SO3(edits.obstacle_wxyz(app.scene.obstacles[0])).as_matrix()[:, 0]
        _drag(page, client.camera, box, center + 0.6 * 0.16 * x_gizmo, center + (0.6 * 0.16 - 0.06) * x_gizmo)
        assert wait_for(lambda: app.scene.obstacles[0].center[1] > center[1] + 0.03), app.scene.obstacles[0].center
        page.get_by_role("button", name="Resume").click()
        assert wait_for(lambda: engine.latencies_s), "no step of the running movement used the drag"
        assert engine.task.obstacles.center[0, 1] > center[1] + 0.03  # the running task has it
        assert wait_for(lambda: engine.reached or bool(engine.contact)), engine.t_s
        assert engine.reached and not engine.contact
        assert app.runner.generation == generation  # nothing was re-run from the start
        window = engine.window()  # the live movement from its start (shorter than the window)
        assert engine.steps == len(window) and step_at_drag >= 1
        np.testing.assert_array_equal(window.q[:step_at_drag], undragged.q[:step_at_drag])  # the same until the drag
        k = min(len(window), len(undragged))
        assert np.linalg.norm(window.p_tool[:k] - undragged.p_tool[:k], axis=1).max() > 0.02  # then another way
        # the plots scroll with the live clock: the page's charts end near the live time
        assert wait_for(lambda: max(page.evaluate(
            "Object.values(window.__viserTestpoints.uplots).map(u => u.chart.data[0].at(-1))")) > window.t[-1] - 1.0)
        control_of(page, "Live").click()
        assert wait_for(lambda: not app.live.on)
        assert app.wait_current(TIMEOUT)  # off again: the scene, with the drag, is run from its start
        assert app.runner.generation > generation and app.shown.scene.obstacles[0].center[1] > center[1] + 0.03
    finally:
        page.close()

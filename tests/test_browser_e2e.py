"""End-to-end: the workbench driven through a real page, as a person would (issue 6).

The recipe, fixtures and helpers are tests/test_workbench_browser.py's (Debian's chromium, never
a playwright download; skipped when it is missing, unless CI=true; the app in-process on a free
port in test mode). Covered there and in tests/test_robustness_uploads.py, and not repeated here: two
tabs editing one scene, a malformed upload showing its error, dragging the target gizmo.

Here: the 3D view shows the robot (its pixels go when it is hidden and come back when it is
shown), a gain typed into a slider's number box and a forcelet switched off with its checkbox
change the verdict and the plots in the page, and a scene file goes in through the upload button
and comes back out through the download button.
"""

from __future__ import annotations

import importlib.util
import io
from pathlib import Path

import numpy as np
import pytest

import scenes
from workbench import plots

HERE = Path(__file__).resolve().parent


def _recipe():
    """tests/test_workbench_browser.py, loaded by path (as tests/test_robustness_uploads.py does)."""
    spec = importlib.util.spec_from_file_location("workbench_browser_recipe_e2e", HERE / "test_workbench_browser.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


tb = _recipe()
browser = tb.browser  # fixtures: one chromium for this module, and a fresh app (light mode, port 0) per test
app = tb.app
wait_for, open_page, control_of, slider_number_box, uplot_series = (
    tb.wait_for, tb.open_page, tb.control_of, tb.slider_number_box, tb.uplot_series)
TIMEOUT = tb.TIMEOUT

pytestmark = pytest.mark.browser

GOAL_TITLE = next(p.title for p in plots.PLOTS if p.key == "goal")
DIFF_LEVEL = 24          # a pixel differs when a channel changes by more than this (of 255)


# ----------------------------------------------------------------------------------- page helpers


def page_headlines(page) -> list[str]:
    """The verdict headline(s) shown in the page (the verdict markdown's ``###`` line)."""
    return page.evaluate("Array.from(document.querySelectorAll('h3')).map(e => e.textContent.trim())")


def server_headline(app) -> str:
    return app.controls.verdict_md.content.splitlines()[0].removeprefix("### ").strip()


def wait_headline(page, text: str, timeout: float = 20.0) -> bool:
    return wait_for(lambda: text in page_headlines(page), timeout=timeout)


def page_goal_distance(page) -> np.ndarray | None:
    """The d(t) series of the goal plot, as the page's uPlot holds it (null → nan)."""
    data = uplot_series(page, GOAL_TITLE, 1)
    return None if data is None else np.array([np.nan if v is None else v for v in data], dtype=float)


def server_goal_distance(app) -> np.ndarray:
    """What the server drew for the shown run: d(t) with the playhead rows."""
    shown = app.shown
    return np.asarray(plots.with_playhead(shown.plot_data["goal"], app.playback.t_s)[1], dtype=float)


def same_series(a, b) -> bool:
    return a is not None and b is not None and len(a) == len(b) and \
        bool(np.allclose(a, b, rtol=1e-5, atol=1e-6, equal_nan=True))


def page_shows_the_server_plot(page, app) -> bool:
    return wait_for(lambda: same_series(page_goal_distance(page), server_goal_distance(app)), timeout=20)


def vector_boxes(page, label: str):
    """The three number boxes of a vector input (they share the label's row)."""
    lab = page.locator("label", has_text=label).first
    lab.wait_for(timeout=TIMEOUT * 1000)
    return lab.locator("xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]").locator(
        "input:not([type=hidden])")


def page_vector(page, label: str) -> list[float]:
    boxes = vector_boxes(page, label)
    return [float(boxes.nth(k).input_value()) for k in range(3)]


def view_box(page) -> dict:
    """The 3D view's box in the page: the largest canvas (the others are plots)."""
    boxes = [c.bounding_box() for c in page.locator("canvas").all()]
    return max((b for b in boxes if b), key=lambda b: b["width"] * b["height"])


def view_pixels(page, box) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(page.screenshot(clip=box))).convert("RGB"), dtype=np.int16)


def differing(a: np.ndarray, b: np.ndarray) -> int:
    return int((np.abs(a - b).max(axis=2) > DIFF_LEVEL).sum())


def wait_frame(page) -> None:
    """Two animation frames: whatever the page holds now has been drawn."""
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")

def settled_pixels(page, box, timeout: float = 20.0) -> np.ndarray:
    """The 3D view's pixels once two screenshots, frames apart, agree."""
    last = None

    def still():
        nonlocal last
        wait_frame(page)
        now = view_pixels(page, box)
        same = last is not None and differing(now, last) == 0
        last = now
        return same
    assert wait_for(still, timeout=timeout), "the 3D view never settled"
    return last


def wait_view(page, box, accept, timeout: float) -> tuple[bool, np.ndarray | None]:
    """Screenshots of the 3D view, a frame apart, until ``accept(pixels)``: (accepted, the last one)."""
    last = None

    def accepted():
        nonlocal last
        wait_frame(page)
        last = view_pixels(page, box)
        return accept(last)
    return wait_for(accepted, timeout=timeout), last


def robot_visibility_in_page(page) -> bool | None:
    return page.evaluate("""() => { const t = window.__viserSceneTree; if (!t) return null;
        const n = t.getState()['/robot/visual']; return n ? n.effectiveVisibility !== false : null; }""")


def robot_meshes_in_page(page, app) -> bool:
    names = [m.name for m in app.stage.arm.urdf_view._meshes]
    return page.evaluate("""names => { const t = window.__viserSceneTree; if (!t) return false;
        const s = t.getState(); return names.every(n => n in s); }""", names)


# ------------------------------------------------------------------------------------------ tests


def test_the_view_shows_the_robot_and_hiding_it_changes_the_pixels(browser, app):
    page = open_page(browser, app)
    try:
        # ready: every robot mesh is in the page's scene tree, and the view has settled
        assert wait_for(lambda: robot_meshes_in_page(page, app)), "the robot's meshes never reached the page"
        box = view_box(page)
        assert box["width"] > 200 and box["height"] > 200, box
        total = int(box["width"]) * int(box["height"])
        shown = settled_pixels(page, box)
        # the view is not blank: some pixels are far from the background colour of its corner
        assert (np.abs(shown - shown[2, 2]).max(axis=2) > DIFF_LEVEL).sum() > 0.05 * total

        app.stage.arm.urdf_view.show_visual = False  # the robot's visual scene nodes (/robot/visual), server side
        assert wait_for(lambda: robot_visibility_in_page(page) is False, timeout=20)
        gone, hidden = wait_view(page, box, lambda px: differing(px, shown) > 0.01 * total, timeout=20)
        assert gone, f"hiding the robot changed {differing(hidden, shown)} pixels"
        changed = differing(hidden, shown)

        app.stage.arm.urdf_view.show_visual = True
        assert wait_for(lambda: robot_visibility_in_page(page) is True, timeout=20)
        is_back, back = wait_view(page, box, lambda px: differing(px, shown) <= 0.002 * total, timeout=20)
        assert is_back, f"{differing(back, shown)} pixels differ after showing the robot again"
        assert differing(back, hidden) > 0.9 * changed  # the robot's pixels are back, not some other change
    finally:
        page.close()


def _open_gains(browser, app):
    page = open_page(browser, app)
    page.get_by_role("tab", name="Gains").click()
    assert wait_for(lambda: page.evaluate(
        "Object.keys((window.__viserTestpoints||{}).uplots||{}).length") == len(plots.PLOTS))
    assert app.wait_current(TIMEOUT)
    assert wait_headline(page, server_headline(app)), (page_headlines(page), server_headline(app))
    assert page_shows_the_server_plot(page, app)
    return page


def test_a_gain_typed_into_its_slider_changes_the_verdict_and_the_plot(browser, app):
    page = _open_gains(browser, app)
    try:
        before_headline = server_headline(app)
        before_plot = page_goal_distance(page)
        assert before_headline.startswith("reached in"), before_headline
        generation = app.runner.generation

        box = slider_number_box(page, "v_des (m/s)")
        box.fill("0.1")  # slower than the default 0.15 m/s: it still arrives, later
        box.press("Enter")
        assert wait_for(lambda: app.scene.gains().flat()["v_des"] == 0.1), app.scene.gains().flat()["v_des"]
        assert wait_for(lambda: app.runner.generation > generation)
        assert app.wait_current(TIMEOUT)
        assert app.controls.gain_sliders["v_des"].value == 0.1

        after_headline = server_headline(app)
        assert after_headline != before_headline and after_headline.startswith("reached in"), after_headline
        assert float(after_headline.split()[2]) > float(before_headline.split()[2])  # slower: later
        assert wait_headline(page, after_headline), page_headlines(page)
        assert before_headline not in page_headlines(page)
        assert page_shows_the_server_plot(page, app)
        after_plot = page_goal_distance(page)
        assert len(after_plot) > len(before_plot)  # a longer movement: more samples
    finally:
        page.close()


def test_switching_obstacle_avoidance_off_in_the_page_collides(browser, app):
    page = _open_gains(browser, app)
    try:
        before_headline = server_headline(app)
        before_plot = page_goal_distance(page)
        assert before_headline.startswith("reached in"), before_headline
        generation = app.runner.generation

        box = control_of(page, "Obstacle avoidance")
        assert box.is_checked()
        box.uncheck()  # a click, and playwright checks that the box went off
        assert wait_for(lambda: not app.scene.switches.obstacles)
        assert wait_for(lambda: app.runner.generation > generation)
        assert app.wait_current(TIMEOUT)
        assert app.controls.switch_boxes["obstacles"].value is False
        assert app.scene.switches.reaching and app.scene.switches.orientation  # only that one switched

        after_headline = server_headline(app)
        assert after_headline.startswith("collision at"), after_headline
        assert wait_headline(page, after_headline), page_headlines(page)
        assert before_headline not in page_headlines(page)
        assert page_shows_the_server_plot(page, app)
        assert not same_series(page_goal_distance(page), before_plot)
        assert not box.is_checked()
    finally:
        page.close()


def test_a_scene_goes_in_by_upload_and_comes_back_by_download(browser, app, tmp_path):
    page = open_page(browser, app)
    try:
        assert wait_for(lambda: np.allclose(page_vector(page, "Position (m)"), app.scene.target_position))
        before_headline = server_headline(app)
        original = app.scene
        uploaded = original.with_changes(name="uploaded", target_position=(0.45, 0.15, 0.25))
        path = tmp_path / "uploaded.yaml"
        scenes.save(uploaded, path)
        generation = app.runner.generation

        page.locator("input[type=file]").set_input_files(str(path))
        assert wait_for(lambda: app.scene.name == "uploaded"), app.last_error
        assert app.scene == scenes.load(path)  # the server's scene is the file's
        assert app.scene != original
        assert wait_for(lambda: app.runner.generation > generation)  # the scene is stored, then submitted
        assert app.wait_current(TIMEOUT)
        assert not app.controls.error_md.visible
        # the page shows it: the target's number boxes, and the new run's verdict for the new scene
        assert wait_for(lambda: np.allclose(page_vector(page, "Position (m)"), (0.45, 0.15, 0.25)), timeout=20), \
            page_vector(page, "Position (m)")
        headline = server_headline(app)
        assert headline != before_headline, headline
        assert wait_headline(page, headline), page_headlines(page)
        page.get_by_text("uploaded", exact=True).first.wait_for(timeout=20000)  # the verdict names the scene

        # an edit typed in the page, so that the download is the current scene, not the file
        x = vector_boxes(page, "Position (m)").nth(0)
        x.fill("0.4")
        x.press("Enter")
        assert wait_for(lambda: abs(app.scene.target_position[0] - 0.4) < 1e-9), app.scene.target_position
        assert app.wait_current(TIMEOUT)
        current = app.scene
        assert current != uploaded

        with page.expect_download(timeout=TIMEOUT * 1000) as info:
            page.get_by_role("button", name="Download scene").click()
        download = info.value
        assert download.suggested_filename == "uploaded.yaml"
        text = Path(download.path()).read_text(encoding="utf-8")
        assert scenes.loads(text) == current == app.scene
    finally:
        page.close()


def pick_in_dropdown(page, label: str, option: str) -> None:
    """Choose ``option`` in a dropdown as a person does: open it, click the option."""
    control_of(page, label).click()
    page.get_by_role("option", name=option, exact=True).click()


def _switch_robot_in_the_page(page, app, box, name: str) -> None:
    """Pick ``name`` in the Robot dropdown; check its movement, and that its pixels appear in the view."""
    total = int(box["width"]) * int(box["height"])
    generation = app.runner.generation
    pick_in_dropdown(page, "Robot", name)
    assert wait_for(lambda: app.scene.robot == name), (name, app.last_error)
    assert wait_for(lambda: app.runner.generation > generation)
    assert app.wait_current(TIMEOUT)
    assert app.scene == scenes.load_bundled(f"default-{name}")
    assert app.stage.arm.poser.fast  # locked joints (the Panda's fingers) keep playback fast
    headline = server_headline(app)
    assert headline.startswith("reached in"), (name, headline)
    assert wait_headline(page, headline), (name, page_headlines(page))
    assert wait_for(lambda: robot_meshes_in_page(page, app)), f"{name}'s meshes never reached the page"

    # the scene without the robot (table, target, obstacle, path), settled: cheap to render
    app.stage.arm.urdf_view.show_visual = False
    assert wait_for(lambda: robot_visibility_in_page(page) is False, timeout=20)
    empty = settled_pixels(page, box)
    app.stage.arm.urdf_view.show_visual = True
    assert wait_for(lambda: robot_visibility_in_page(page) is True, timeout=20)
    appeared, shown = wait_view(page, box, lambda px: differing(px, empty) > 0.01 * total, timeout=30)
    assert appeared, f"{name}: showing the robot changed only {differing(shown, empty)} of {total} pixels"


def test_switching_to_each_bundled_robot_shows_it_and_its_movement_reaches(browser, app):
    """One page, the Robot dropdown through panda, xarm7 and ur5: for each, its default scene's
    movement reaches (in the server and in the page), its meshes reach the page, and its pixels
    appear: showing it changes more than 1 % of the view against the scene without it."""
    page = open_page(browser, app)
    try:
        box = view_box(page)
        for name in ("panda", "xarm7", "ur5"):
            _switch_robot_in_the_page(page, app, box, name)
    finally:
        page.close()

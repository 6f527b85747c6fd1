"""Seeing the dynamics in a real browser (issue 16), in one page of one app: the forcelet arrows appear
and follow playback, a click on a plot seeks playback, hovering shows values, and the explanations of
the bundled failing scene and of a survey collision name the joint and the link, with the button to
the moment, and ticking *Compare with pink* draws pink's ghost path and verdict. Helpers and fixtures
are tests/test_browser_e2e.py's (one chromium per module)."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import numpy as np
import pytest

from workbench import arrows, plots

HERE = Path(__file__).resolve().parent


def _module(name: str, file: str):
    spec = importlib.util.spec_from_file_location(name, HERE / file)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


e2e = _module("browser_e2e_recipe_see", "test_browser_e2e.py")
browser, app = e2e.browser, e2e.app
wait_for, open_page, TIMEOUT = e2e.wait_for, e2e.open_page, e2e.TIMEOUT

pytestmark = pytest.mark.browser

GOAL_TITLE = next(p.title for p in plots.PLOTS if p.key == "goal")
COLLIDING_CASE = "s0-t4-o20"  # docs/results/survey.json: a collision of hand_link


def arrow_pixels(page, box, app, t_s: float, on: bool = True) -> np.ndarray:
    """The 3D view's settled pixels at time ``t_s``, the arrows on or off (the robot hidden: only the
    arrows move near the tool, and a software frame is cheap)."""
    app.playback.seek(t_s)
    for b in app.arrows.controls.boxes.values():
        b.value = on
    return e2e.settled_pixels(page, box)


def changed(a: np.ndarray, b: np.ndarray) -> int:
    return int((np.abs(a - b).max(axis=2) > e2e.DIFF_LEVEL).sum())


def page_text(page) -> str:
    return page.evaluate("() => document.body.innerText")


def test_arrows_follow_playback_plots_seek_and_failures_are_explained(browser, app):
    app.stage.arm.urdf_view.show_visual = False  # the arm hidden from the start: cheap software frames
    page = open_page(browser, app)
    try:
        assert wait_for(lambda: page.evaluate(
            "() => !!(window.__viserSceneTree && window.__viserSceneTree.getState()['/forcelet_arrows/tool'])"))
        box = e2e.view_box(page)
        early = arrow_pixels(page, box, app, 2.0)
        late = arrow_pixels(page, box, app, 6.0)
        late_off = arrow_pixels(page, box, app, 6.0, on=False)
        assert changed(late, late_off) > 100  # the arrows are drawn
        assert changed(early, late) > 100  # and they follow the time shown (the arm hidden, nothing else moves)

        # hovering a plot shows the values there; a click seeks playback to the time under the pointer
        over = page.locator(".u-over").first
        ob = over.bounding_box()
        page.mouse.move(ob["x"] + 0.3 * ob["width"], ob["y"] + 0.5 * ob["height"])
        assert wait_for(lambda: page.evaluate("""(title) => {
            for (const u of Object.values(window.__viserTestpoints.uplots)) {
                const el = u.chart.root.querySelector('.u-title');
                if (el && el.textContent === title) return u.chart.cursor.idx != null
                    && u.chart.root.querySelectorAll('.u-legend .u-value')[1].textContent.trim() !== '--';
            } return false; }""", GOAL_TITLE))
        before = app.playback.t_s
        expected = page.evaluate("""(w) => { const u = Object.values(window.__viserTestpoints.uplots)[0].chart;
            return u.posToVal(w, 'x'); }""", 0.4 * ob["width"])
        # at 0.4 of the plot's width: well before the 6.0 s shown (the default movement lasts about 9 s)
        page.mouse.click(ob["x"] + 0.4 * ob["width"], ob["y"] + 0.5 * ob["height"])
        assert wait_for(lambda: abs(app.playback.t_s - expected) < 0.05), (app.playback.t_s, expected)
        assert abs(app.playback.t_s - before) > 0.5

        # the bundled failing scene: the joint-limit forcelet on a joint near its limit (the shoulder pivot,
        # joint 3, or the elbow, joint 5: tests/test_explain.py)
        app.load_bundled("failure-elbow-limit")
        assert app.wait_current(TIMEOUT) and app.failure.done.wait(TIMEOUT)
        assert "joint_limits" in app.failure.explanation.forcelets
        assert wait_for(lambda: re.search(r"the joint-limit forcelet on joint (3 \(shoulder_pivot\)|5 \(elbow\))",
                                          page_text(page)) is not None)

        # a survey case that collides: the link and the obstacle, and the button to the moment
        app.load_case(COLLIDING_CASE)
        assert app.wait_current(TIMEOUT) and app.failure.done.wait(TIMEOUT)
        assert app.shown.traj.verdict.outcome == "collision"
        assert wait_for(lambda: "hand_link touched obstacle 1 (cylinder)" in page_text(page))
        page.get_by_role("button", name="Show the moment").click()
        assert wait_for(lambda: app.playback.t_s == pytest.approx(app.shown.traj.verdict.time_s))
        assert wait_for(lambda: tuple(app.stage.obstacles[0].shape.color) == arrows.HIGHLIGHT_COLOR)
        assert float(app.failure.highlight.line.points[0, 0, 2]) > -1.0  # the link's line is drawn

        # compare with pink (workbench/compare_view.py): on a free reach, which pink plans in a few dozen
        # steps, ticking the box in the page draws the ghost path and shows pink's verdict
        if app.compare.reason is None:
            app.load_bundled("default")
            app.remove_obstacle(0)
            assert app.wait_current(TIMEOUT)
            app.failure.highlight.clear()
            app.playback.seek(0.0)
            without = e2e.settled_pixels(page, box)
            page.get_by_text("Baseline: pink", exact=True).click()  # the folder opens
            e2e.control_of(page, "Compare with pink").check()
            assert app.compare.done.wait(TIMEOUT) and app.compare.path.visible
            assert wait_for(lambda: "pink (natural): reached in" in page_text(page))
            assert changed(without, e2e.settled_pixels(page, box)) > 50  # the ghost's pixels
    finally:
        page.close()

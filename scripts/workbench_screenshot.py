"""The README's workbench screenshots, taken the way the browser tests drive the page.

    python -m scripts.workbench_screenshot --robot panda --out docs/workbench-panda.png

Starts the workbench (in this process, on a free port) on the robot's default scene
(``scenes/bundled/default-NAME.yaml``, ``default.yaml`` for CoRA), waits for the movement,
pauses the playback at ``--at`` of the movement's duration, opens Debian's chromium headless
(docs/BROWSER_TESTING.md: never a playwright download) with a 1600 × 1000 page, waits until every
robot mesh is in the page and the view has settled, and saves the page as a PNG. Shadows are on
(``--light`` turns them off, as the tests do), so a frame takes about a second in software WebGL.
Needs the ``test`` extra (playwright, Pillow).

The README's pictures of issue 16 (the arrows at 2.5 s of the default scene, where the obstacle
forcelet pushes the hand aside; an explained failure), light mode:

    python -m scripts.workbench_screenshot --robot cora --at 0.26 --light --out docs/workbench-arrows.png
    python -m scripts.workbench_screenshot --case s0-t3-o10 --moment --light --out docs/workbench-failure.png

``--scene NAME`` or ``--case ID`` take a bundled scene or a survey case instead of the robot's
default; ``--at obstacle`` pauses where the obstacle forcelet acts most (its recorded Σ f_obs, after the first second);
``--moment`` presses *Show the moment* of the explained failure (workbench/failure_view.py).
"""

from __future__ import annotations

import argparse
import io
import shutil
import time
from pathlib import Path

import numpy as np

import scenes

ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
HIDE_NOTIFICATIONS = ".mantine-Notifications-root{display:none !important}"
VIEWPORT = {"width": 1600, "height": 1000}


def _wait(predicate, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise TimeoutError(f"timed out waiting for {what}")
        time.sleep(0.05)


def screenshot(robot: str, out: Path, at: float | str = 0.6, light: bool = False, timeout_s: float = 400.0,
               scene_name: str | None = None, case: str | None = None, moment: bool = False) -> Path:
    from PIL import Image
    from playwright.sync_api import sync_playwright

    from workbench.app import App

    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    if case is not None:
        from scenes import survey

        scene = survey.case(case)
    else:
        scene = scenes.load_bundled(scene_name or scenes.io.default_scene_name(robot))
    with App(scene=scene, port=0, light=light, autoplay=False) as app:
        if not app.wait_results(1, timeout_s):
            raise TimeoutError("no movement was drawn")
        traj = app.shown.traj
        if at == "obstacle":  # where the obstacle forcelet acts most, after the first second
            t_at = float(traj.t[int(np.argmax(np.where(traj.t >= 1.0, traj.mag_obstacles, -1.0)))])
        else:
            t_at = float(at) * float(traj.t[-1])
        app.controls.playback.time_slider.value = round(t_at / 0.025) * 0.025
        if moment:
            _wait(app.failure.done.is_set, timeout_s, "the explanation")
            app.failure.go_to_moment()
        meshes = [m.name for m in app.stage.arm.urdf_view._meshes]
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, headless=True, args=ARGS)
            try:
                page = browser.new_page(viewport=VIEWPORT)
                page.goto(app.url)
                _wait(lambda: len(app.server.get_clients()) > 0, timeout_s, "the page to connect")
                page.add_style_tag(content=HIDE_NOTIFICATIONS)
                _wait(lambda: page.evaluate("""names => { const t = window.__viserSceneTree; if (!t) return false;
                    const s = t.getState(); return names.every(n => n in s); }""", meshes), timeout_s,
                      "the robot's meshes in the page")
                headline = app.controls.verdict_md.content.splitlines()[0].removeprefix("### ").strip()
                page.get_by_text(headline).first.wait_for(timeout=timeout_s * 1000)
                last = None

                def settled() -> bool:
                    nonlocal last
                    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
                    now = np.asarray(Image.open(io.BytesIO(page.screenshot(timeout=timeout_s * 1000))).convert("RGB"),
                                     dtype=np.int16)
                    still = last is not None and int((np.abs(now - last).max(axis=2) > 8).sum()) == 0
                    last = now
                    return still
                _wait(settled, timeout_s, "the view to settle")
                out.parent.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(out), timeout=timeout_s * 1000)
            finally:
                browser.close()
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="panda", help="a bundled robot (default: panda)")
    parser.add_argument("--out", type=Path, default=Path("docs/workbench-panda.png"))
    parser.add_argument("--at", default="0.6", help="playback time as a share of the movement (0.6), or 'obstacle': "
                                                    "where the obstacle forcelet acts most")
    parser.add_argument("--scene", help="a bundled scene instead of the robot's default")
    parser.add_argument("--case", help="a survey case id instead of the robot's default scene")
    parser.add_argument("--moment", action="store_true", help="press 'Show the moment' of the explained failure")
    parser.add_argument("--light", action="store_true", help="no shadows, no environment map")
    parser.add_argument("--timeout", type=float, default=400.0, help="seconds each wait may take (400: a shadowed "
                                                                      "frame of the Panda in software WebGL is slow)")
    args = parser.parse_args(argv)
    at = args.at if args.at == "obstacle" else float(args.at)
    print(screenshot(args.robot, args.out, at, args.light, args.timeout, args.scene, args.case, args.moment))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

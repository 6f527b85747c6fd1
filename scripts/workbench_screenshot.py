"""The README's workbench screenshots, taken the way the browser tests drive the page.

    python -m scripts.workbench_screenshot --robot panda --out docs/workbench-panda.png

Starts the workbench (in this process, on a free port) on the robot's default scene
(``scenes/bundled/default-NAME.yaml``, ``default.yaml`` for CoRA), waits for the movement,
pauses the playback at ``--at`` of the movement's duration, opens Debian's chromium headless
(docs/BROWSER_TESTING.md: never a playwright download) with a 1600 × 1000 page, waits until every
robot mesh is in the page and the view has settled, and saves the page as a PNG. Shadows are on
(``--light`` turns them off, as the tests do), so a frame takes about a second in software WebGL.
Needs the ``test`` extra (playwright, Pillow).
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


def screenshot(robot: str, out: Path, at: float = 0.6, light: bool = False, timeout_s: float = 400.0) -> Path:
    from PIL import Image
    from playwright.sync_api import sync_playwright

    from workbench.app import App

    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    scene = scenes.load_bundled(scenes.io.default_scene_name(robot))
    with App(scene=scene, port=0, light=light, autoplay=False) as app:
        if not app.wait_results(1, timeout_s):
            raise TimeoutError("no movement was drawn")
        app.controls.playback.time_slider.value = round(at * float(app.shown.traj.t[-1]) / 0.025) * 0.025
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
    parser.add_argument("--at", type=float, default=0.6, help="playback time as a share of the movement (0.6)")
    parser.add_argument("--light", action="store_true", help="no shadows, no environment map")
    parser.add_argument("--timeout", type=float, default=400.0, help="seconds each wait may take (400: a shadowed "
                                                                      "frame of the Panda in software WebGL is slow)")
    args = parser.parse_args(argv)
    print(screenshot(args.robot, args.out, args.at, args.light, args.timeout))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

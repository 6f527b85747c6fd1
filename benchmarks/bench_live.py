"""Live mode's drag → step latency, server side (issue 18: at most one step, 25 ms, plus the network).

An in-process workbench (no browser) on the default scene with live mode on: its real-time thread
steps the movement every Δt. Every ``GAP_S`` the obstacle is moved 1 cm (back and forth along y,
through ``App.edit``, as a drag's update does), and ``LiveEngine.latencies_s`` holds, per edit that
a step took up, the time from the edit's arrival at the live engine to the end of the first step
that used it. Edits that arrive between the same two steps count once. Also the live clock's rate
(steps per Δt of wall time: 1 when it keeps up with real time).

    .venv/bin/python benchmarks/bench_live.py
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

if __package__ in (None, ""):  # run as a script from anywhere
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks import p90  # noqa: E402 - after the path, for a run as a script

MOVES = 40
GAP_S = 0.06  # s between two edits: a drag's updates, slower than a step so that each is its own
DURATION_S = 60.0  # s, the time limit: the movement must not end during the moves
V_DES_M_S = 0.05  # m/s, the reaching speed: slow, so that the movement outlasts the moves
STEP_M = 0.01  # m, each move of the obstacle (back and forth along y)


def run(moves: int = MOVES, gap_s: float = GAP_S) -> dict:
    import numpy as np

    import scenes
    from workbench import edits
    from workbench.app import App

    scene = scenes.load_bundled("default").with_changes(duration_s=DURATION_S).with_gains(v_des=V_DES_M_S)
    app = App(scene=scene, port=0, light=True, autoplay=False)
    try:
        if not app.wait_results(1, 60.0):
            raise RuntimeError("the workbench produced no first result")
        app.live.set_on(True)
        deadline = time.perf_counter() + 30.0
        while (app.live.engine is None or app.live.engine.steps < 10) and time.perf_counter() < deadline:
            time.sleep(0.01)
        engine = app.live.engine
        if engine is None or engine.steps < 10:
            raise RuntimeError("live mode did not start stepping")
        steps0, t0 = engine.steps, time.perf_counter()
        for k in range(moves):
            dy = STEP_M if k % 2 == 0 else -STEP_M
            app.edit(lambda s, dy=dy: edits.move_obstacle(s, 0, np.asarray(s.obstacles[0].center) + [0.0, dy, 0.0]))
            time.sleep(gap_s)
        wall = time.perf_counter() - t0
        rate = (engine.steps - steps0) * float(scene.dt_s) / wall
        lat_ms = sorted(1000.0 * x for x in engine.latencies_s)
        if engine.reached or engine.contact:
            raise RuntimeError("the movement ended during the moves: lower v_des or fewer moves")
        if not lat_ms:
            raise RuntimeError("no step used an edit")
        return {
            "live_drag_to_step_ms": statistics.median(lat_ms),
            "live_drag_to_step_p90_ms": p90(lat_ms),
            "live_drag_to_step_max_ms": lat_ms[-1],
            "live_drag_to_step_edits": len(lat_ms),
            "live_clock_rate": rate,
        }
    finally:
        app.live.set_on(False)
        app.close()


def main() -> int:
    r = run()
    print(f"live_drag_to_step_ms: {r['live_drag_to_step_ms']:.1f} (median of {r['live_drag_to_step_edits']} edits; "
          f"p90 {r['live_drag_to_step_p90_ms']:.1f} ms, max {r['live_drag_to_step_max_ms']:.1f} ms); "
          f"live clock at {r['live_clock_rate']:.2f} x real time")
    return 0


if __name__ == "__main__":
    sys.exit(main())

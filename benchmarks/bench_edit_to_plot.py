"""Edit → plot latency of the workbench, server side.

An in-process workbench (no browser) on the default scene with a 20 s time limit
and a slow transport speed, so each movement runs the whole ~20 s (800 steps).
Each edit sets a gain slider's value (as a browser edit would: the slider's
callback fires) and the clock stops when the re-run's new plot arrays have been
handed to viser. ``run()`` returns the median of 20 edits in ms.

    .venv/bin/python benchmarks/bench_edit_to_plot.py
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

if __package__ in (None, ""):  # run as a script from anywhere
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks import p90  # noqa: E402 - after the path, for a run as a script

EDITS = 20
WARMUP = 3
DURATION_S = 20.0
V_DES = (0.095, 0.1)  # m/s: slow enough that the movement takes the whole time limit


def run(edits: int = EDITS) -> dict:
    import scenes
    from workbench.app import App

    scene = scenes.load_bundled("default").with_changes(duration_s=DURATION_S).with_gains(v_des=V_DES[0])
    app = App(scene=scene, port=0, light=True, autoplay=False)
    try:
        if not app.wait_results(1, 60.0):
            raise RuntimeError("the workbench produced no first result")
        slider = app.controls.gain_sliders["v_des"]
        times_ms, rows, integrate_ms = [], [], []
        for k in range(WARMUP + edits):
            value = V_DES[(k + 1) % 2]
            before = app.results
            old = app.controls.plots["goal"].data
            t0 = time.perf_counter()
            slider.value = value
            if not app.wait_results(before + 1, 30.0):
                raise RuntimeError("no re-run after an edit")
            t1 = time.perf_counter()
            if app.controls.plots["goal"].data is old:
                raise RuntimeError("the plot data did not change")
            if k >= WARMUP:
                times_ms.append(1000.0 * (t1 - t0))
                rows.append(len(app.shown.traj))
                integrate_ms.append(1000.0 * app.shown.elapsed_s)
        return {
            "edit_to_plot_ms": statistics.median(times_ms),
            "edit_to_plot_p90_ms": p90(times_ms),
            "edit_to_plot_integrate_ms": statistics.median(integrate_ms),
            "edit_to_plot_movement_s": statistics.median(rows) * float(scene.dt_s),
            "edit_to_plot_edits": len(times_ms),
        }
    finally:
        app.close()


def main() -> int:
    result = run()
    print(f"edit_to_plot_ms: {result['edit_to_plot_ms']:.1f} (median of {result['edit_to_plot_edits']} edits; "
          f"p90 {result['edit_to_plot_p90_ms']:.1f} ms; integration alone "
          f"{result['edit_to_plot_integrate_ms']:.1f} ms; movement {result['edit_to_plot_movement_s']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

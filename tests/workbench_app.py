"""The served workbench in tests: an App on a free port with its first result drawn, and the helpers
that compare what it drew (tests/test_workbench_app_*.py)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import polling

from workbench.app import App

TIMEOUT = 30.0


def wait_for(predicate, timeout=TIMEOUT, interval=0.005):
    return polling.wait_for(predicate, timeout, interval)


def started_app() -> Iterator[App]:
    """A fixture's body: an App (light, no autoplay) once it drew its first result, closed afterwards."""
    a = App(port=0, light=True, autoplay=False)
    try:
        assert a.wait_results(1, TIMEOUT), "no first result"
        yield a
    finally:
        a.close()


def snapshot(app):
    """A copy of every plot's arrays as drawn."""
    return {k: tuple(np.array(a) for a in h.data) for k, h in app.controls.plots.items()}


def same_plots(a, b):
    for key in a:
        if len(a[key]) != len(b[key]):
            return False
        for x, y in zip(a[key], b[key]):
            if x.shape != y.shape or not np.array_equal(x, y, equal_nan=True):
                return False
    return True


def strip_playhead(arrays):
    """A plot's arrays without the playhead's two rows and series."""
    marker = arrays[-1]
    rows = np.flatnonzero(~np.isnan(marker))
    return tuple(np.delete(a, rows) for a in arrays[:-1])


def rerun(app, action):
    """Do ``action`` (a GUI edit) and wait until its result is drawn; returns the generation."""
    before = app.runner.generation
    action()
    assert app.runner.generation > before, "the edit did not submit a re-run"
    assert app.wait_current(TIMEOUT)
    return app.runner.generation

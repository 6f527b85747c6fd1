import arms
import numpy as np
import pytest

import robots
import scenes

pytest.register_assert_rewrite("forcelet_calls")  # its asserts on the obstacle it places report as a test's do


@pytest.fixture(scope="session")
def cora() -> robots.Robot:
    return robots.load("cora")


@pytest.fixture(scope="module", params=arms.ARMS)
def arm(request) -> robots.Robot:
    """Each bundled real arm in turn (tests/arms.py), loaded once per test process."""
    return arms.bundled_arm(request.param)


@pytest.fixture(scope="module")
def panda() -> robots.Robot:
    """The Panda (tests/arms.py), loaded once per test process."""
    return arms.bundled_arm("panda")


@pytest.fixture(scope="module")
def q_start() -> np.ndarray:
    """The default scene's start: a relaxed, non-singular posture of CoRA (σ_min(J_tool) ≈ 0.42 m)."""
    return np.array(scenes.load_bundled("default").start)


@pytest.fixture(scope="session", autouse=True)
def compiled_engine() -> None:
    """Before a test process's first test, one short movement: it compiles the step (or loads it from
    numba's cache), so that a fresh clone's compile (a minute or more, beside another worker compiling)
    happens here, under pytest's own timeout, and not inside a test's wait for a served workbench's
    first result, which would read it as a server that never drew (docs/CI.md § ci-cold-compile)."""
    scene = scenes.load_bundled("default")
    scenes.simulate(scene.with_changes(duration_s=1.0))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def pytest_collection_modifyitems(config, items):
    """Groups for ``--dist loadgroup`` (make test): each file is one group, so that its module fixtures
    are built once, except that every test driving chromium, and every test marked ``load`` (a real
    server under load), is in one group "browser": two software-rendering browsers at once slow each
    other about threefold on two cores, and a loaded server beside one misses its latency bounds
    (docs/CI.md § ci-browser-group)."""
    for item in items:
        serial = item.get_closest_marker("browser") or item.get_closest_marker("load")
        group = "browser" if serial else item.path.name
        item.add_marker(pytest.mark.xdist_group(group))

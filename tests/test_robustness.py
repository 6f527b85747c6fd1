"""Robustness (issue 8): bad input, extreme settings, many clients.

1. A property test (hypothesis) over random scenes: targets anywhere (unreachable too),
   obstacles anywhere (through the arm at the start too), gains across and beyond the slider
   ranges (their ends × [0, 3]), any switches and modes, dt up to 0.1 s, time limits up to 60 s.
   The engine never raises, never records a NaN (an infinity only in the state a diverged run
   stopped at; the clearance is +inf without obstacles), and always judges the movement with
   one of ``forcelets.OUTCOMES``. 50 examples in the quick tier, 1000 in the slow one.
2. Every file of the malformed corpus (tests/malformed/) uploaded to the workbench shows an
   error naming its problem, and the scene, the runs and the plots stay as they were: through
   the upload button's callback (server side), over a real websocket in parts as a browser
   sends a file (benchmarks/load_clients.py's client), and a few in a real browser (``browser``).
3. The server listens on 127.0.0.1 unless ``--host`` says otherwise; uploads are size-limited.
4. (slow) A short run of benchmarks/load_clients.py: five clients editing at once.

Two tests hold weaknesses found here and since fixed: an oversized upload is refused at its
announced size, before viser buffers it (workbench/uploads.py), and an error message shows as
text, not markup, in every tab.
"""

from __future__ import annotations

import atexit
import itertools
import json
import math
import os
import shutil
import socket
import tempfile
import time
import urllib.request
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import polling
import pytest
import repo_modules
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import forcelets
import robots
import scenes
from workbench import app as app_module
from workbench.app import App

HERE = Path(__file__).resolve().parent
TIMEOUT = 30.0


corpus = repo_modules.import_by_path("malformed_corpus", HERE / "malformed" / "corpus.py")


def load_clients():
    """benchmarks/load_clients.py: the websocket client and the server process."""
    return repo_modules.load_clients()


def wait_for(predicate, timeout=TIMEOUT, interval=0.005):
    return polling.wait_for(predicate, timeout, interval)


# =============================================================================== 1. random scenes

CORA = robots.load("cora")
GAIN_NAMES = tuple(forcelets.Gains.names())
MAX_STEPS_TESTED = 8000  # caps duration / dt so that 1000 movements fit in the slow tier's budget


def _finite(lo: float, hi: float):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def _gain_value(name: str):
    """A value across and beyond the slider range: the range's ends times [0, 3], with the ends,
    zero and the stretched ends themselves drawn often (where divisions by widths live)."""
    _, lo, hi = forcelets.gain_meta(name)
    a, b = min(0.0, 3.0 * lo), max(0.0, 3.0 * hi)
    return st.one_of(st.sampled_from(sorted({0.0, lo, hi, 3.0 * lo, 3.0 * hi})), _finite(a, b))


def _vec3(lo: float, hi: float):
    return st.tuples(_finite(lo, hi), _finite(lo, hi), _finite(lo, hi))


def _direction():
    return _vec3(-1.0, 1.0).filter(lambda v: math.sqrt(sum(x * x for x in v)) > 1e-3)


# where the arm is (so that obstacles often touch it), or anywhere in a 4 m box
_near_arm = _vec3(-0.8, 0.8).map(lambda v: (v[0] + 0.3, v[1] - 0.1, v[2] + 0.4))
_center = st.one_of(_near_arm, _vec3(-2.0, 2.0))
_size = st.one_of(_finite(1e-3, 0.3), _finite(0.3, 2.0))

_obstacle = st.one_of(
    st.fixed_dictionaries({"shape": st.just("cylinder"), "center": _center, "axis": _direction(),
                           "radius": _size, "length": _size}),
    st.fixed_dictionaries({"shape": st.just("sphere"), "center": _center, "radius": _size}),
    st.fixed_dictionaries({"shape": st.just("box"), "center": _center, "size": st.tuples(_size, _size, _size)},
                          optional={"axis": _direction()}),
)

_switches = st.fixed_dictionaries({
    "reaching": st.booleans(), "orientation": st.booleans(), "coupling": st.booleans(),
    "obstacles": st.booleans(), "damping": st.sampled_from(tuple(forcelets.DAMPING_MODES)),
    "joint_limits": st.sampled_from(tuple(forcelets.LIMIT_MODES))})


DEFAULT = scenes.load_bundled("default")


@st.composite
def random_scenes(draw) -> scenes.Scene:
    """Anything a scene file may say, within the ranges above; a third of them near the default
    scene (a start near its start, a target near the table), where movements run longer."""
    lower, upper = CORA.lower_rad, CORA.upper_rad
    if draw(st.integers(0, 2)) == 0:  # near the default scene
        offsets = draw(st.lists(_finite(-0.6, 0.6), min_size=8, max_size=8))
        start = [float(np.clip(q + o, lo, hi)) for q, o, lo, hi in zip(DEFAULT.start, offsets, lower, upper)]
        target = draw(_vec3(-0.3, 0.3).map(lambda v: (0.5 + v[0], -0.1 + v[1], 0.3 + v[2])))
    else:
        fractions = draw(st.lists(st.one_of(st.sampled_from([0.0, 1.0]), _finite(0.0, 1.0)), min_size=8,
                                  max_size=8))
        start = [float(min(max(lo + f * (hi - lo), lo), hi)) for f, lo, hi in zip(fractions, lower, upper)]
        target = draw(st.one_of(_vec3(-1.5, 1.5), _vec3(-100.0, 100.0)))  # far outside the reach too
    start_velocity = draw(st.one_of(st.none(), st.lists(_finite(-3.0, 3.0), min_size=8, max_size=8)))
    gain_names = draw(st.one_of(st.lists(st.sampled_from(GAIN_NAMES), unique=True, max_size=3),
                                st.lists(st.sampled_from(GAIN_NAMES), unique=True, max_size=len(GAIN_NAMES))))
    gains = {name: draw(_gain_value(name)) for name in gain_names}
    dt = draw(st.one_of(st.sampled_from([0.1, 0.025]), _finite(1e-3, 0.1)))
    duration = draw(st.one_of(st.sampled_from([60.0]), _finite(dt, 60.0)))
    duration = max(dt, min(duration, MAX_STEPS_TESTED * dt))
    data = {
        "robot": "cora", "start": start,
        "target": {"position": list(target), "axis": list(draw(_direction()))},
        "obstacles": draw(st.lists(_obstacle, max_size=4)),
        "forcelets": draw(_switches), "gains": gains, "duration": duration, "dt": dt,
    }
    if start_velocity is not None:
        data["start_velocity"] = start_velocity
    return scenes.from_dict(data)


def check_movement(scene: scenes.Scene) -> forcelets.Trajectory:
    """Simulate the scene and check the record and the verdict; returns the trajectory."""
    traj = scenes.simulate(scene)  # raises nothing
    v = traj.verdict
    assert v.outcome in forcelets.OUTCOMES, v
    n = len(traj)
    assert n >= 1 and traj.t.shape == (n,)
    # never NaN; an infinity only in the state a run diverged at (its last row: the run stops
    # there); every row before is finite
    for name in ("t", "q", "dq", "p_tool", "scalars", "margin_upper", "margin_lower"):
        arr = getattr(traj, name)
        assert arr.shape[0] == n
        assert not np.any(np.isnan(arr)), f"{name} has NaN: {v}"
        assert np.all(np.isfinite(arr[:-1])), f"{name} has an infinity before the last row: {v}"
        if v.outcome != "diverged":
            assert np.all(np.isfinite(arr[-1])), f"{name} has an infinity: {v}"
    # the clearance is +inf for a segment without an obstacle, never NaN (nor -inf)
    assert not np.any(np.isnan(traj.clearance)) and not np.any(traj.clearance == -np.inf), v
    assert np.all(np.diff(traj.t) > 0)
    assert traj.t[-1] <= scene.duration_s + 0.5 * scene.dt_s + 1e-9  # round(duration / dt) steps
    lo, hi = CORA.lower_rad, CORA.upper_rad
    assert np.all(traj.q >= lo - 1e-9) and np.all(traj.q <= hi + 1e-9), "the clamp let a joint out"
    for key, value in v.as_dict().items():
        if isinstance(value, float):
            assert not math.isnan(value), f"verdict {key} is NaN: {v}"
    assert math.isfinite(v.time_s) and v.time_s == traj.t[-1]
    assert v.steps == n - 1 and v.clamp_events >= 0
    if v.outcome == "reached":
        assert v.reached
    if v.outcome == "collision":
        assert v.collision_link and scene.obstacles
    else:
        assert v.collision_link == ""
    return traj


PROPERTY = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                                      HealthCheck.filter_too_much])


def _round_trip(scene: scenes.Scene) -> None:
    assert scenes.loads(scenes.dumps(scene)) == scene  # a scene that validates also survives its file


@settings(max_examples=50, **PROPERTY)
@given(random_scenes())
def test_random_scenes_never_break_the_engine(scene):
    _round_trip(scene)
    check_movement(scene)


@pytest.mark.slow
@settings(max_examples=1000, **PROPERTY)
@given(random_scenes())
def test_random_scenes_never_break_the_engine_1000(scene):
    _round_trip(scene)
    check_movement(scene)


@pytest.mark.parametrize("scene", [
    scenes.load_bundled("default").with_changes(obstacles=()),  # no obstacle: clearance +inf, not NaN
    scenes.load_bundled("default").with_changes(target_position=(5.0, 5.0, 5.0)),  # out of reach
    scenes.load_bundled("default").with_changes(  # a sphere through the arm at the start
        obstacles=(robots.Sphere([0.0, 0.0, 0.5], 0.5),), duration_s=5.0),
    scenes.load_bundled("default").with_changes(dt_s=0.1, duration_s=60.0),
    scenes.load_bundled("default").with_gains(**{n: 3.0 * forcelets.gain_meta(n)[2] for n in GAIN_NAMES}),
], ids=["no-obstacles", "unreachable", "intersecting", "dt-0.1", "all-gains-3x-max"])
def test_extreme_scenes_give_a_verdict(scene):
    traj = check_movement(scene)
    if not scene.obstacles:
        assert np.all(traj.clearance == np.inf) and traj.verdict.min_clearance_m == math.inf
    if scene.target_position == (5.0, 5.0, 5.0):
        assert traj.verdict.outcome != "reached"
    if scene.obstacles and scene.obstacles[0].kind == "sphere":
        assert traj.verdict.outcome == "collision" and traj.verdict.time_s == 0.0


@pytest.mark.parametrize("gain, start", [("v_des", "default"), ("rho_des", "default"),
                                         ("delta_floor_rad", "lower")])
def test_a_zero_divisor_gain_does_not_raise(gain, start):
    """The engine divides by these (the coupling's T_d = d / v_des and T_γ = γ / |ρ_des|, the
    combined joint-limit force's ν / max(δ, floor)); 0 lies in the slider ranges ×[0, 3] and a
    scene file may hold it. Found by the random scenes: a ZeroDivisionError out of the compiled
    loop (and a traceback from `workbench run`) before the guards."""
    scene = scenes.load_bundled("default").with_changes(duration_s=5.0)
    if start == "lower":  # a joint at its limit: the margin is 0 too
        scene = scene.with_changes(start=tuple(CORA.lower_rad))
    check_movement(scene.with_gains(**{gain: 0.0}))


# =============================================================================== 2. malformed uploads

_CORPUS_TMP = Path(tempfile.mkdtemp(prefix="malformed-"))  # for the oversized case (not committed)
atexit.register(shutil.rmtree, _CORPUS_TMP, ignore_errors=True)
CASES = corpus.cases(_CORPUS_TMP)
# The upload goes through the scene reader, so every corpus file gets the corpus's own words
# (the same as `workbench run`, tests/test_cmd_run.py), except where an upload is refused first:
# it may name no robot file on a server that serves no scene file (scenes.io.loads_uploaded).
UPLOAD_FRAGMENTS: dict[str, str] = {
    "missing_urdf.yaml": "robot: an uploaded scene may name a bundled robot (cora, panda, xarm7, ur5); "
                         "this server was not started with a scene file, so it names no robot files",
}
IDS = [p.name for p, _ in CASES]


def _fragment(path: Path, fragment: str) -> str:
    return UPLOAD_FRAGMENTS.get(path.name, fragment)


def test_the_corpus_has_at_least_20_files():
    assert len(CASES) >= 20
    assert all(path.exists() for path, _ in CASES)


def snapshot(app):
    return {k: tuple(np.array(a) for a in h.data) for k, h in app.controls.plots.items()}


def same_plots(a, b):
    return a.keys() == b.keys() and all(
        len(a[k]) == len(b[k]) and all(x.shape == y.shape and np.array_equal(x, y, equal_nan=True)
                                       for x, y in zip(a[k], b[k])) for k in a)


@pytest.fixture(scope="module")
def upload_app():
    a = App(port=0, light=True, autoplay=False)
    try:
        assert a.wait_results(1, TIMEOUT), "no first result"
        yield a
    finally:
        a.close()


def _unchanged(app, scene, generation, edits, plots_before):
    assert app.scene is scene, "the scene changed"
    assert app.runner.generation == generation and app.edits == edits, "a bad file started a run"
    assert same_plots(plots_before, snapshot(app)), "the plots changed"


@pytest.mark.parametrize("path, fragment", CASES, ids=IDS)
def test_a_malformed_upload_through_the_button_changes_nothing(upload_app, path, fragment):
    """Through the upload button's own callback, as viser calls it when a file arrived."""
    from viser._gui_handles import UploadedFile

    app = upload_app
    scene, generation, edits, before = app.scene, app.runner.generation, app.edits, snapshot(app)
    app.last_error = ""
    app.controls.upload_button._impl.value = UploadedFile(name=path.name, content=path.read_bytes())
    app._on_upload(SimpleNamespace(client=None))
    message = f"{path.name}: "
    assert app.last_error.startswith(message) and _fragment(path, fragment) in app.last_error, app.last_error
    assert app.controls.error_md.visible and _fragment(path, fragment) in app.controls.error_md.content
    _unchanged(app, scene, generation, edits, before)


@pytest.fixture(scope="module")
def wire_client(upload_app):
    """A real websocket client of the module's app (benchmarks/load_clients.py)."""
    lc = load_clients()
    c = lc.ViserClient(upload_app.url)
    try:
        assert c.replay_done.wait(TIMEOUT)
        assert wait_for(lambda: len(upload_app.server.get_clients()) >= 1), "the client was not registered"
        yield c
    finally:
        c.close()


_UPLOAD_NUMBER = itertools.count(1)


@pytest.mark.parametrize("path, fragment", CASES, ids=IDS)
def test_a_malformed_upload_over_the_websocket_shows_its_error(upload_app, wire_client, path, fragment):
    """The file goes over the wire in parts, as a browser sends it; the page (the client's
    mirror of the GUI) shows the error, and the scene stays."""
    app, client = upload_app, wire_client
    scene, generation, edits, before = app.scene, app.runner.generation, app.edits, snapshot(app)
    name = f"wire-{next(_UPLOAD_NUMBER)}-{path.name}"  # a message of its own, whatever came before (--count too)
    client.upload(client.find("Open scene file…"), name, path.read_bytes())
    want = f"{name}: "
    assert client.wait(lambda: want in client.error_text() and _fragment(path, fragment) in client.error_text(),
                       TIMEOUT), client.error_text()
    assert app.last_error.startswith(want)
    _unchanged(app, scene, generation, edits, before)


def test_the_server_lives_on_after_the_corpus(upload_app, wire_client):
    """After every bad file: a good upload over the wire replaces the scene and re-runs."""
    app, client = upload_app, wire_client
    good = app.scene.with_changes(name="good after bad", target_position=(0.5, 0.1, 0.2))
    generation = app.runner.generation
    client.upload(client.find("Open scene file…"), "good.yaml", scenes.dumps(good).encode())
    assert wait_for(lambda: app.scene == good and app.runner.generation == generation + 1), app.last_error
    assert app.wait_current(TIMEOUT)
    assert app.shown.scene == good and not app.controls.error_md.visible
    assert client.wait(lambda: client.error_text() == "", TIMEOUT)


@pytest.mark.parametrize("size, fragment", [
    (scenes.MAX_FILE_BYTES + 1, f"larger than {scenes.MAX_FILE_BYTES} bytes"),  # one limit for app and reader
], ids=["over-the-limit"])
def test_an_upload_over_the_size_limit_is_refused(upload_app, wire_client, size, fragment):
    app, client = upload_app, wire_client
    scene, generation, edits, before = app.scene, app.runner.generation, app.edits, snapshot(app)
    head = scenes.dumps(scene.with_changes(name="too big")).encode()
    content = head + b"#" * (size - len(head) - 1) + b"\n"
    assert len(content) == size
    name = f"big-{size}.yaml"
    client.upload(client.find("Open scene file…"), name, content)
    assert client.wait(lambda: name in client.error_text() and fragment in client.error_text(), TIMEOUT), \
        client.error_text()
    _unchanged(app, scene, generation, edits, before)


def test_an_oversized_upload_is_refused_before_it_is_buffered(upload_app, wire_client):
    app, client = upload_app, wire_client
    part = b"#" * (512 * 1024)
    parts = 8 * app_module.MAX_UPLOAD_BYTES // len(part)  # 8 times the limit, declared up front
    transfer = "robustness-oversized"
    button = client.find("Open scene file…")
    client.send({"type": "FileTransferStartUpload", "source_component_uuid": button, "transfer_uuid": transfer,
                 "filename": "huge.yaml", "mime_type": "text/yaml", "part_count": parts + 1,
                 "size_bytes": (parts + 1) * len(part)})
    for k in range(parts):
        client.send({"type": "FileTransferPart", "source_component_uuid": button, "transfer_uuid": transfer,
                     "part_index": k, "content": part})
    states = app.server.gui._current_file_upload_states

    def buffered() -> int:
        state = states.get(transfer)
        return 0 if state is None else int(state["transferred_bytes"])

    # the last part is still to come: the transfer is in flight; wait until the server read the rest
    wait_for(lambda: buffered() >= parts * len(part) or transfer not in states, timeout=10)
    try:
        assert buffered() <= app_module.MAX_UPLOAD_BYTES, f"{buffered()} bytes held for a refused upload"
    finally:
        states.pop(transfer, None)


@pytest.mark.browser
def test_malformed_uploads_in_a_real_browser(upload_app, tmp_path):
    """A few corpus files, and the oversized one, through the page's file input: the page shows
    each error, the scene stays, and the page keeps working (a good file loads after them)."""
    tb = _browser_helpers()
    app = upload_app
    picked = {"negative_radius.yaml", "broken.json", "billion_laughs.yaml", "not_utf8.yaml", corpus.OVERSIZED_NAME}
    cases = [(p, f) for p, f in CASES if p.name in picked]
    assert len(cases) == len(picked)
    with tb.chromium() as browser:
        page = tb.open_page(browser, app, clients_before=len(app.server.get_clients()))
        try:
            for path, fragment in cases:
                scene, generation, edits, before = app.scene, app.runner.generation, app.edits, snapshot(app)
                page.locator("input[type=file]").set_input_files(str(path))
                assert wait_for(lambda path=path: app.last_error.startswith(f"{path.name}: "), tb.TIMEOUT), app.last_error
                shown = page.locator("p", has_text=f"{path.name}:").filter(has_text=_fragment(path, fragment))
                shown.first.wait_for(timeout=20000)
                _unchanged(app, scene, generation, edits, before)
            good = tmp_path / "good.yaml"
            scenes.save(app.scene.with_changes(name="good in the page"), good)
            page.locator("input[type=file]").set_input_files(str(good))
            assert wait_for(lambda: app.scene.name == "good in the page", tb.TIMEOUT)
            assert app.wait_current(tb.TIMEOUT)
            assert wait_for(lambda: not app.controls.error_md.visible)
        finally:
            page.close()


@pytest.mark.browser
def test_an_error_message_is_shown_as_text_not_markup(upload_app):
    tb = _browser_helpers()
    app = upload_app
    content = (b'robot: "<b id=injected-robot>cora</b>"\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\n'
               b'target: {position: [0.6, 0.0, 0.2]}\n')
    with tb.chromium() as browser:
        page = tb.open_page(browser, app, clients_before=len(app.server.get_clients()))
        try:
            scene = app.scene
            page.locator("input[type=file]").set_input_files(
                files=[{"name": "<i id=injected-name>x</i>.yaml", "mimeType": "text/yaml", "buffer": content}])
            assert wait_for(lambda: "unknown robot" in app.last_error, tb.TIMEOUT), app.last_error
            page.locator("p", has_text="unknown robot").first.wait_for(timeout=20000)
            assert app.scene is scene
            injected = page.locator("#injected-robot").count() + page.locator("#injected-name").count()
            assert injected == 0, "markup from the uploaded file was rendered in the page"
        finally:
            page.close()


def _browser_helpers():
    """tests/test_workbench_browser.py's recipe (Debian's chromium; skips when it is missing)."""
    import contextlib

    tb = repo_modules.import_by_path("workbench_browser_recipe", HERE / "test_workbench_browser.py")

    @contextlib.contextmanager
    def chromium():
        try:
            from playwright.sync_api import sync_playwright
        except ImportError:
            if os.environ.get("CI") == "true":
                raise
            pytest.skip("the playwright package is not installed")
        if tb.CHROMIUM is None:
            if os.environ.get("CI") == "true":
                pytest.fail("CI=true and no chromium")
            pytest.skip("no chromium (apt-get install -y chromium)")
        with sync_playwright() as p:
            b = p.chromium.launch(executable_path=tb.CHROMIUM, headless=True, args=tb.ARGS)
            try:
                yield b
            finally:
                b.close()

    tb.chromium = chromium
    return tb


# =============================================================================== 3. where the server listens


def _listening_addresses(port: int) -> list[str]:
    """The local addresses of the sockets listening on ``port`` (Linux: /proc/net/tcp, tcp6)."""
    import ipaddress

    found = []
    for table, width in (("/proc/net/tcp", 4), ("/proc/net/tcp6", 16)):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            address, port_hex = fields[1].split(":")
            if fields[3] == "0A" and int(port_hex, 16) == port:  # 0A: LISTEN
                raw = bytes.fromhex(address)
                raw = b"".join(raw[i:i + 4][::-1] for i in range(0, width, 4))  # 32-bit words, host order
                found.append(str(ipaddress.ip_address(raw)))
    return found


def _outside_address() -> str | None:
    """This machine's address on its network (not loopback), if it has one."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(("192.0.2.123", 9))  # no packet is sent: this only picks the outgoing interface
            address = s.getsockname()[0]
        except OSError:
            return None
    return None if address.startswith("127.") or address == "0.0.0.0" else address


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _http_status(host: str, port: int) -> int:
    with urllib.request.urlopen(f"http://{host}:{port}/", timeout=10) as r:
        return r.status


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="reads Linux's socket table")
def test_the_server_binds_loopback_by_default():
    lc = load_clients()
    port = _free_port()
    with lc.ServerProcess(None, port=port) as server:
        assert server.url == f"http://127.0.0.1:{server.port}"
        assert server.port >= port  # the port asked for, or the next free one
        assert _listening_addresses(server.port) == ["127.0.0.1"]
        assert _http_status("127.0.0.1", server.port) == 200
        outside = _outside_address()
        if outside is not None:
            with pytest.raises(OSError):  # refused: nothing listens there
                socket.create_connection((outside, server.port), timeout=5).close()


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="reads Linux's socket table")
def test_host_option_listens_on_every_interface():
    lc = load_clients()
    with lc.ServerProcess(None, port=_free_port(), extra=("--host", "0.0.0.0")) as server:
        assert _listening_addresses(server.port) == ["0.0.0.0"]
        assert _http_status("127.0.0.1", server.port) == 200
        outside = _outside_address()
        if outside is not None:
            assert _http_status(outside, server.port) == 200


# =============================================================================== 4. many clients


@pytest.mark.slow
@pytest.mark.load
def test_five_clients_editing_at_once():
    """benchmarks/load_clients.py, short: 5 websocket clients, 100 edits/s for 8 s. Marked ``load``: it
    runs one at a time with the browser tests (tests/conftest.py), not beside a software-rendering
    chromium, which held the last plot back 5–9 s on two cores (docs/CI.md § ci-browser-group)."""
    r = load_clients().run(duration_s=8.0)  # halves of 4 s: a fresh tab's replay (every 2 s) stalls less
    figures = json.dumps({k: v for k, v in r.items() if not isinstance(v, dict)})  # every figure, untruncated
    assert r["load_server_alive"] and not r["load_client_errors"], figures
    assert r["load_edits_sent"] >= 790, figures
    assert r["load_newest_edit_won"], figures  # which part missed
    # the server kept drawing while the edits poured in, for every client: results in each half of the
    # window, none more than REDRAW_GAP_MAX_S apart (a count passed a server that drew a few and then stopped)
    assert not r["load_redraw_faults"], figures
    assert r["load_last_edit_to_plot_ms"] < 5000, figures
    assert r["load_rss_end_mb"] - r["load_rss_start_mb"] < 200, r
    assert r["load_fresh_connects"] >= 1 and r["load_fresh_connect_max_ms"] < 5000


def test_the_redraw_criterion_on_given_streams():
    lc = load_clients()
    steady = lc.redraw_stream([0.3 * k for k in range(1, 27)], 0.0, 8.0)
    assert steady.count == 26 and steady.per_half == (13, 13) and steady.gap_max_s == pytest.approx(0.3)
    assert lc.redraw_faults([steady]) == []
    stalled = lc.redraw_stream([0.3, 0.6, 4.5, 7.9], 0.0, 8.0)  # drawing in both halves, 3.9 s without
    assert stalled.per_half == (2, 2) and stalled.gap_max_s == pytest.approx(3.9)
    stopped = lc.redraw_stream([0.1, 0.2, 0.3, 0.4, 0.5, 9.0], 0.0, 8.0)  # five, then none (9.0: after the window)
    assert stopped.count == 5 and stopped.per_half == (5, 0)
    assert lc.redraw_faults([steady, stalled, stopped]) == [
        "client 1: 3.90 s without a result drawn while the edits came (at most 3.5 s)",
        "client 2: no result drawn in the second half of the edits",
        "client 2: 7.50 s without a result drawn while the edits came (at most 3.5 s)"]
    with pytest.raises(ValueError, match="must have a length"):
        lc.redraw_stream([], 1.0, 1.0)


def test_the_redraw_criterion_fails_a_server_that_stops_drawing(monkeypatch):
    """The load test's criterion against a server broken on purpose: its runner hands on three
    results and drops every later one, while a client edits v_des at 50 edits/s for 3 s. The
    criterion must say so (the old one, two reruns drawn, passed it)."""
    lc = load_clients()
    with App(port=0, light=True, autoplay=False) as app:
        assert app.wait_results(1, TIMEOUT)
        draw, handed = app.runner._on_done, []

        def three_then_none(*args) -> None:
            if len(handed) < 3:
                handed.append(args[0])
                draw(*args)

        monkeypatch.setattr(app.runner, "_on_done", three_then_none)
        with lc.ViserClient(app.url) as client:
            assert client.replay_done.wait(TIMEOUT)
            slider = client.find("v_des (m/s)", "GuiSliderMessage")
            t0 = time.monotonic()
            for i in range(150):
                time.sleep(max(0.0, t0 + 0.02 * i - time.monotonic()))  # the edit clock
                client.set_value(slider, 0.1 + 0.001 * i)
            t_stop = time.monotonic()
            assert wait_for(lambda: len(handed) == 3), "the broken server drew fewer than three"
            stream = lc.redraw_stream(client.redraw_times, t0, t_stop)
    faults = lc.redraw_faults([stream])
    assert stream.count >= 2  # what the old criterion asked, and it had it
    assert "client 0: no result drawn in the second half of the edits" in faults, (stream, faults)

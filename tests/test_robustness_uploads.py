"""Robustness (issue 8), malformed uploads: every file of the malformed corpus (tests/malformed/)
uploaded to the workbench shows an error naming its problem, and the scene, the runs and the plots
stay as they were: through the upload button's callback (server side), over a real websocket in
parts as a browser sends a file (benchmarks/load_clients.py's client), and a few in a real browser
(``browser``). Uploads are size-limited.

Two tests hold weaknesses found here and since fixed: an oversized upload is refused at its
announced size, before viser buffers it (workbench/uploads.py), and an error message shows as
text, not markup, in every tab.
"""

from __future__ import annotations

import atexit
import itertools
import os
import shutil
import tempfile
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import repo_modules
from polling import wait_for
from repo_modules import load_clients
from workbench_app import started_app

import scenes
from workbench import app as app_module

HERE = Path(__file__).resolve().parent
TIMEOUT = 30.0


corpus = repo_modules.import_by_path("malformed_corpus", HERE / "malformed" / "corpus.py")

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
    yield from started_app()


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

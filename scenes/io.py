"""Scene files: YAML (or JSON) text ⇄ :class:`~scenes.scene.Scene`, read safely, written atomically.

Reading is defensive, since a scene may come from a browser upload: files over
:data:`MAX_FILE_BYTES` are refused before parsing; YAML goes through a SafeLoader (no Python
objects) that refuses duplicate keys and alias bombs (a document whose aliases expand to more
than :data:`MAX_YAML_NODES` values, or refer to themselves); YAML floats follow YAML 1.2, so
``1e-3`` is a number, not a string. Every problem raises :class:`SceneError`, with the line
number for broken YAML or JSON.

Writing keeps floats exact (``repr``), so load → save → load gives an equal Scene.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import tempfile
from pathlib import Path
from typing import Any

import yaml

import robots
from scenes.scene import ROBOT_FILE_SUFFIXES, Scene, SceneError, from_dict

__all__ = ["BUNDLED_DIR", "MAX_FILE_BYTES", "MAX_YAML_NODES", "atomic_write", "bundled_names", "bundled_path",
           "check_uploaded_robot", "default_scene_name", "dump_data", "dumps", "load", "load_bundled", "load_data",
           "loads", "loads_uploaded", "save"]

MAX_FILE_BYTES = 1_000_000
MAX_YAML_NODES = 100_000  # values in a document with its aliases expanded
FORMATS = ("yaml", "json")


# ---------------------------------------------------------------------------- reading


class _Loader(yaml.SafeLoader):
    """yaml.SafeLoader plus: YAML 1.2 floats, no duplicate keys, no alias bombs."""

    def compose_document(self):
        node = super().compose_document()
        _check_expansion(node)
        return node

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue  # "<<: *base": explicit keys may override merged ones
                key = self.construct_object(key_node, deep=True)
                try:
                    if key in seen:
                        raise yaml.constructor.ConstructorError(
                            "while constructing a mapping", node.start_mark,
                            f"found duplicate key {key!r}", key_node.start_mark)
                    seen[key] = True
                except TypeError:
                    pass  # an unhashable key: the base class reports it
        return super().construct_mapping(node, deep=deep)


# YAML 1.2 core-schema floats and booleans. PyYAML follows YAML 1.1: there ``1e-3`` is a string
# (its floats want a dot and a signed exponent) and ``off``/``yes`` are booleans, which would make
# ``damping: off`` false instead of the mode "off".
_FLOAT_TAG, _BOOL_TAG = "tag:yaml.org,2002:float", "tag:yaml.org,2002:bool"
_FLOAT = re.compile(r"""^(?:[-+]?[0-9][0-9_]*\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?\.[0-9][0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", re.X)
_BOOL = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
_Loader.yaml_implicit_resolvers = {
    ch: [(tag, rx) for tag, rx in resolvers if tag not in (_FLOAT_TAG, _BOOL_TAG)]
    for ch, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver(_FLOAT_TAG, _FLOAT, list("-+0123456789."))
_Loader.add_implicit_resolver(_BOOL_TAG, _BOOL, list("tTfF"))


def _check_expansion(root) -> None:
    """Refuse a node graph that expands to more than MAX_YAML_NODES values, or contains itself."""
    if root is None:
        return
    sizes: dict[int, int] = {}
    active: set[int] = set()

    def size(node) -> int:
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in active:
            raise SceneError(f"a recursive alias at line {node.start_mark.line + 1}: "
                             "a scene cannot contain itself")
        total = 1
        if isinstance(node, (yaml.SequenceNode, yaml.MappingNode)):
            active.add(key)
            children = node.value if isinstance(node, yaml.SequenceNode) else \
                [part for pair in node.value for part in pair]
            for child in children:
                total += size(child)
                if total > MAX_YAML_NODES:
                    raise SceneError(f"the YAML aliases expand to more than {MAX_YAML_NODES} values "
                                     "(an alias bomb?); refusing to read it")
            active.discard(key)
        sizes[key] = total
        return total

    size(root)


def _yaml_error(exc: yaml.YAMLError) -> SceneError:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    text = f"{context}: {problem}" if context else problem
    return SceneError(f"invalid YAML{where}: {text}")


def _json_pairs(pairs: list[tuple[str, Any]]) -> dict:
    out: dict = {}
    for key, value in pairs:
        if key in out:
            raise SceneError(f"invalid JSON: duplicate key {key!r}")
        out[key] = value
    return out


def _decode(text: str | bytes) -> str:
    if isinstance(text, (bytes, bytearray)):
        if len(text) > MAX_FILE_BYTES:
            raise _too_large(len(text))
        try:
            return bytes(text).decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise SceneError(f"not UTF-8 text (byte {exc.start}): a scene file is YAML or JSON text") from None
    if not isinstance(text, str):
        raise SceneError(f"scene text must be str or bytes, got {type(text).__name__}")
    if len(text) > MAX_FILE_BYTES or len(text.encode("utf-8", "surrogatepass")) > MAX_FILE_BYTES:
        raise _too_large(len(text.encode("utf-8", "surrogatepass")))
    return text.removeprefix("\ufeff")


def _too_large(n_bytes: int | None) -> SceneError:
    size = f" ({n_bytes} bytes)" if n_bytes is not None else ""
    return SceneError(f"the file is larger than {MAX_FILE_BYTES} bytes{size}; a scene file is small")


file_too_large = _too_large  # public: the workbench refuses an oversized upload in these words


def load_data(text: str | bytes, fmt: str = "yaml") -> Any:
    """Parse scene text into plain Python data (safely; see the module docstring)."""
    if fmt not in FORMATS:
        raise SceneError(f"unknown format {fmt!r} (use {' or '.join(FORMATS)})")
    text = _decode(text)
    try:
        if fmt == "json":
            try:
                return json.loads(text, object_pairs_hook=_json_pairs)
            except json.JSONDecodeError as exc:
                raise SceneError(f"invalid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}") from None
        try:
            return yaml.load(text, Loader=_Loader)  # a yaml.SafeLoader subclass
        except yaml.YAMLError as exc:
            raise _yaml_error(exc) from None
    except RecursionError:
        raise SceneError("the document is nested too deeply") from None


def loads(text: str | bytes, fmt: str = "yaml", *, base_dir: str | Path | None = None) -> Scene:
    """A Scene from YAML or JSON text; ``base_dir`` resolves a relative robot path."""
    return from_dict(load_data(text, fmt), base_dir=base_dir)


def loads_uploaded(text: str | bytes, fmt: str = "yaml", *, robot_dir: str | Path | None) -> Scene:
    """A Scene from text that came over the network (a browser upload), read as :func:`loads` does.

    Its robot may be a bundled robot, or a robot file inside ``robot_dir`` (the folder of the
    scene file the server was started with; None: no robot file at all), named by a relative
    path; :func:`check_uploaded_robot` refuses every other path before any file is opened.
    """
    data = load_data(text, fmt)
    if isinstance(data, dict) and "robot" in data:
        check_uploaded_robot(data["robot"], robot_dir)
    return from_dict(data, base_dir=None if robot_dir is None else Path(robot_dir).resolve())


def check_uploaded_robot(robot: Any, robot_dir: str | Path | None) -> None:
    """Refuse (SceneError on ``robot``) an uploaded scene's robot that names a path on the server
    outside ``robot_dir``: an absolute path, ``~``, a ``..`` or hidden (dot) part, or a path that
    leads out of the folder through a symlink. Bundled names and non-strings pass (the scene's
    own validation judges them)."""
    if not isinstance(robot, str) or robot in robots.BUNDLED or Path(robot).suffix.lower() not in ROBOT_FILE_SUFFIXES:
        return  # a name: robots.load knows it or says that it does not
    allowed = f"an uploaded scene may name a bundled robot ({', '.join(robots.BUNDLED)})"
    if robot_dir is None:
        raise SceneError(f"{allowed}; this server was not started with a scene file, so it names no robot files, "
                         f"got {json.dumps(robot)}", "robot")
    allowed += " or a robot file in the folder of the served scene file, by a relative path"
    path = Path(robot)
    if path.is_absolute() or robot.startswith("~") or "\\" in robot:
        raise SceneError(f"{allowed}; {json.dumps(robot)} is an absolute path", "robot")
    if any(part == ".." or part.startswith(".") for part in path.parts):
        raise SceneError(f"{allowed}; {json.dumps(robot)} has a '..' or hidden part", "robot")
    try:
        folder = Path(robot_dir).resolve()
        real = (folder / path).resolve()  # follows symlinks
    except (OSError, ValueError, RuntimeError) as exc:
        raise SceneError(f"{allowed}; {json.dumps(robot)} is not a usable path ({exc})", "robot") from None
    if not real.is_relative_to(folder):
        raise SceneError(f"{allowed}; {json.dumps(robot)} leads out of that folder (a symlink)", "robot")


def _format_of(path: Path) -> str:
    return "json" if path.suffix.lower() == ".json" else "yaml"


def load(path: str | Path) -> Scene:
    """Read a scene file (``.json``: JSON, anything else: YAML). Every problem, an unreadable or
    missing file included, raises :class:`SceneError` whose message starts with the path."""
    path = Path(path)
    try:
        if path.is_dir():
            raise SceneError("is a folder, not a scene file", source=str(path))
        with open(path, "rb") as fh:
            size = os.fstat(fh.fileno()).st_size
            if size > MAX_FILE_BYTES:
                raise _too_large(size)
            data = fh.read(MAX_FILE_BYTES + 1)  # never more, whatever the file claims to be
        if len(data) > MAX_FILE_BYTES:
            raise _too_large(None)
        return loads(data, _format_of(path), base_dir=path.resolve().parent)
    except SceneError as exc:
        raise exc.with_source(str(path)) from None
    except FileNotFoundError:
        raise SceneError("no such scene file", source=str(path)) from None
    except OSError as exc:
        raise SceneError(f"cannot read the scene file: {exc.strerror or exc}", source=str(path)) from None


# ---------------------------------------------------------------------------- writing


class _Flow(list):
    """A list written in flow style: ``[0.6, 0.0, 0.2]``."""


class _FlowMap(dict):
    """A mapping written in flow style: ``{shape: sphere, center: [...], radius: 0.05}``."""


class _Dumper(yaml.SafeDumper):
    """Quotes every string that YAML 1.1 or our YAML 1.2 reading would take for something else."""


_Dumper.add_implicit_resolver(_FLOAT_TAG, _FLOAT, list("-+0123456789."))


def _represent_str(dumper: yaml.SafeDumper, value: str):
    # YAML folds line-break characters (\x85, \u2028, ...) in plain and block scalars;
    # a double-quoted scalar escapes them, so the text comes back as it was.
    style = None if value.isprintable() else '"'
    return dumper.represent_scalar("tag:yaml.org,2002:str", value, style=style)


_Dumper.add_representer(str, _represent_str)
_Dumper.add_representer(_Flow, lambda d, v: d.represent_sequence("tag:yaml.org,2002:seq", v, flow_style=True))
_Dumper.add_representer(_FlowMap, lambda d, v: d.represent_mapping("tag:yaml.org,2002:map", v.items(),
                                                                   flow_style=True))


def _styled(value: Any, depth: int = 0) -> Any:
    """Lists of scalars and obstacle mappings in flow style; the rest block style."""
    if isinstance(value, dict):
        if "shape" in value:
            return _FlowMap({k: _styled(v, depth + 1) for k, v in value.items()})
        return {k: _styled(v, depth + 1) for k, v in value.items()}
    if isinstance(value, list):
        if all(not isinstance(v, (dict, list)) for v in value):
            return _Flow(value)
        return [_styled(v, depth + 1) for v in value]
    return value


def _json(value: Any, indent: str = "") -> str:
    """Indented JSON with lists of scalars and obstacle mappings on one line."""
    flat = lambda v: json.dumps(v, ensure_ascii=False, allow_nan=False)  # noqa: E731
    inner = indent + "  "
    if isinstance(value, dict) and value and "shape" not in value:
        items = [f"{inner}{flat(k)}: {_json(v, inner)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + indent + "}"
    if isinstance(value, list) and value and any(isinstance(v, (dict, list)) for v in value):
        return "[\n" + ",\n".join(inner + _json(v, inner) for v in value) + "\n" + indent + "]"
    return flat(value)


def dump_data(data: dict, fmt: str = "yaml") -> str:
    """Scene-file data as YAML or JSON text."""
    if fmt == "json":
        return _json(data) + "\n"
    if fmt != "yaml":
        raise SceneError(f"unknown format {fmt!r} (use {' or '.join(FORMATS)})")
    return yaml.dump(_styled(data), Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100,
                     default_flow_style=False)


def dumps(scene: Scene, fmt: str = "yaml") -> str:
    """The scene as YAML (or JSON) text; floats are written exactly (repr)."""
    return dump_data(scene.to_dict(), fmt)


def _robot_for_folder(scene: Scene, folder: Path) -> str:
    """The scene's robot as it should be written into a file in ``folder``: a relative path stays
    relative, rewritten when the file moves to another folder."""
    if scene.robot_ref == scene.robot or Path(scene.robot).expanduser().is_absolute():
        return scene.robot  # a name, or an absolute path
    here = (scene.base_dir or Path.cwd()).resolve()
    if here == folder:
        return scene.robot
    return os.path.relpath(scene.robot_ref, folder)


def save(scene: Scene, path: str | Path) -> Path:
    """Write the scene to ``path`` (``.json``: JSON, else YAML), atomically: a temporary file in the
    same folder, flushed and fsynced, then renamed over the target. Raises OSError."""
    path = Path(path)
    folder = path.resolve().parent
    data = scene.to_dict()
    data["robot"] = _robot_for_folder(scene, folder)
    atomic_write(path, dump_data(data, _format_of(path)).encode("utf-8"))
    return path


def atomic_write(path: str | Path, data: bytes) -> None:
    """Replace ``path`` with ``data`` so that a reader sees the old file or the new one, never a
    part: write a temporary file next to it, fsync, ``os.replace``. An existing file keeps its
    permissions; on any failure the temporary file is removed and the old file is untouched."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        mode = os.stat(path).st_mode & 0o7777
    except FileNotFoundError:
        mode = 0o644
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    with contextlib.suppress(OSError):  # make the rename itself durable (not on every platform)
        dir_fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)


# ---------------------------------------------------------------------------- bundled scenes

BUNDLED_DIR = Path(__file__).resolve().parent / "bundled"


def bundled_names() -> list[str]:
    """The names of the scenes shipped in ``scenes/bundled/`` (file stems, sorted)."""
    return sorted(p.stem for p in BUNDLED_DIR.glob("*.yaml"))


def bundled_path(name: str) -> Path:
    path = BUNDLED_DIR / f"{name}.yaml"
    if "/" in name or "\\" in name or not path.is_file():
        raise SceneError(f"no bundled scene {name!r} (there are: {', '.join(bundled_names())})")
    return path


def load_bundled(name: str = "default") -> Scene:
    """A bundled scene by name, e.g. ``load_bundled("default")``."""
    return load(bundled_path(name))


def default_scene_name(robot: str) -> str:
    """The bundled scene a bundled robot starts from: ``default`` for CoRA, ``default-NAME`` for
    the others (its start is the robot description's start posture)."""
    name = "default" if robot == "cora" else f"default-{robot}"
    if robot not in robots.BUNDLED or not (BUNDLED_DIR / f"{name}.yaml").is_file():
        raise SceneError(f"no default scene for robot {robot!r} (bundled robots: {', '.join(robots.BUNDLED)})")
    return name

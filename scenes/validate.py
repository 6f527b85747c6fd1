"""The checks every scene value goes through: each returns the value or raises :class:`SceneError`, whose
message names the scene file's key path (``obstacles[1].radius: must be a positive number, got -0.1``),
with the value as a scene file would spell it (:func:`show`); and the sanity bounds they hold values to.
"""

from __future__ import annotations

import difflib
import json
import math
import numbers
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from robots.geometry import QUATERNION_UNIT_TOL

MAX_DURATION_S = 3600.0  # s, the longest time limit a scene may ask for
MAX_STEPS = 200_000  # integration steps (duration / dt): bounds the trajectory's memory
MAX_COORDINATE_M = 100.0  # m, |coordinate| of any position: a sanity bound, not a workspace
MAX_SIZE_M = 100.0  # m, the largest radius, length or edge
MAX_OBSTACLES = 100
MAX_INTERMEDIATE_GOALS = 16
MAX_TEXT_CHARS = 10_000  # name and description
MAX_WAYPOINTS = 256  # per motion
MAX_SPEED_M_S = 10.0  # |velocity| of a moving obstacle: a sanity bound


class SceneError(ValueError):
    """A scene that cannot be used. ``key`` is the offending key path ("" for the whole file),
    ``problem`` what is wrong with it, ``source`` the file (or "" when read from text)."""

    def __init__(self, problem: str, key: str = "", source: str = ""):
        self.problem = problem
        self.key = key
        self.source = source
        parts = [p for p in (source, key) if p]
        super().__init__(": ".join([*parts, problem]))

    def __reduce__(self):
        return (SceneError, (self.problem, self.key, self.source))

    def with_source(self, source: str) -> SceneError:
        return SceneError(self.problem, self.key, source)


def show(value: Any, limit: int = 60) -> str:
    """A value as a scene file would spell it, shortened."""
    if value is None:
        return "null"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        text = json.dumps(value, ensure_ascii=False)
    elif isinstance(value, Mapping):
        text = "a mapping"
    elif isinstance(value, (list, tuple)):
        text = f"a list of {len(value)} values" if len(value) > 8 else \
            "[" + ", ".join(show(v, 20) for v in value) + "]"
    else:
        text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def is_number(value: Any) -> bool:
    """A real number, not a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def number(key: str, value: Any) -> float:
    """``value`` as a finite float."""
    if not is_number(value):
        raise SceneError(f"must be a number, got {show(value)}", key)
    try:
        x = float(value)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x):
        raise SceneError(f"must be a finite number, got {show(value)}", key)
    return x


def positive(key: str, value: Any, unit: str, limit: float) -> float:
    """``value`` as a float in (0, ``limit``] (``unit`` names it in the message)."""
    x = number(key, value)
    if x <= 0.0:
        raise SceneError(f"must be a positive number, got {show(value)}", key)
    if x > limit:
        raise SceneError(f"must be at most {limit:g} {unit}, got {show(value)}", key)
    return x


def vector(key: str, value: Any, length: int | None, what: str = "numbers") -> tuple[float, ...]:
    """``value`` (a list, tuple or array) as a tuple of finite floats, of ``length`` where given."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)):
        want = f"a list of {length} {what}" if length is not None else f"a list of {what}"
        raise SceneError(f"must be {want}, got {show(value)}", key)
    if length is not None and len(value) != length:
        raise SceneError(f"must be a list of {length} {what}, got {len(value)} values", key)
    return tuple(number(f"{key}[{i}]", v) for i, v in enumerate(value))


def position(key: str, value: Any) -> tuple[float, float, float]:
    """A point (x, y, z in m) within ±MAX_COORDINATE_M."""
    p = vector(key, value, 3, "numbers (x, y, z in m)")
    for i, x in enumerate(p):
        if abs(x) > MAX_COORDINATE_M:
            raise SceneError(f"must be within ±{MAX_COORDINATE_M:g} m, got {show(x)}", f"{key}[{i}]")
    return p  # type: ignore[return-value]


def direction(key: str, value: Any) -> tuple[float, float, float]:
    """A non-zero 3-vector (any length)."""
    a = vector(key, value, 3, "numbers (a direction)")
    norm = math.sqrt(sum(x * x for x in a))
    if norm < 1e-9 or not math.isfinite(norm):
        raise SceneError(f"must be a non-zero direction, got {show(list(a))}", key)
    return a  # type: ignore[return-value]


def quaternion(key: str, value: Any) -> tuple[float, float, float, float]:
    """A unit quaternion [x, y, z, w] (the ROS/MoveIt order), norm 1 within QUATERNION_UNIT_TOL; kept as given."""
    q = vector(key, value, 4, "numbers (a unit quaternion x, y, z, w)")
    norm = math.sqrt(sum(x * x for x in q))
    if not abs(norm - 1.0) <= QUATERNION_UNIT_TOL:
        raise SceneError(f"must be a unit quaternion [x, y, z, w] (norm 1 within {QUATERNION_UNIT_TOL:g}), "
                         f"got norm {norm:.9g}", key)
    return q  # type: ignore[return-value]


def unit_axis(a: Iterable[float]) -> tuple[float, float, float]:
    """``a`` scaled to unit length, nudged by an ulp or two where needed so that its norm is
    exactly 1.0: normalising it again (as robots.geometry does) leaves it unchanged, so a scene
    saved and loaded again keeps its obstacle axes bit for bit."""
    v = np.asarray(tuple(a), dtype=float)
    v = v / float(np.linalg.norm(v))
    big = int(np.argmax(np.abs(v)))
    for _ in range(8):
        norm = float(np.linalg.norm(v))
        if norm == 1.0:
            break
        v[big] = np.nextafter(v[big], 0.0 if norm > 1.0 else math.copysign(2.0, v[big]))
    return tuple(float(x) for x in v)  # type: ignore[return-value]


def string(key: str, value: Any) -> str:
    """A string of at most MAX_TEXT_CHARS characters."""
    if not isinstance(value, str):
        raise SceneError(f"must be a string, got {show(value)}", key)
    if len(value) > MAX_TEXT_CHARS:
        raise SceneError(f"must be at most {MAX_TEXT_CHARS} characters, got {len(value)}", key)
    return value


def mapping(key: str, value: Any, what: str) -> Mapping:
    """A mapping (``what`` says of what, in the message)."""
    if not isinstance(value, Mapping):
        raise SceneError(f"must be a mapping ({what}), got {show(value)}", key)
    return value


def check_keys(prefix: str, data: Mapping, allowed: Iterable[str], required: Iterable[str] = (),
                kind: str = "key") -> None:
    """Every key of ``data`` a string among ``allowed``, every one of ``required`` present."""
    allowed = tuple(allowed)
    for k in data:
        if not isinstance(k, str):
            raise SceneError(f"keys must be strings, got {show(k)}", prefix)
        if k not in allowed:
            raise SceneError(unknown_name(k, allowed, kind), join_key(prefix, k))
    for k in required:
        if k not in data:
            raise SceneError("required key missing", join_key(prefix, k))


def unknown_name(name: str, allowed: Iterable[str], kind: str = "key") -> str:
    """The message for an unknown ``name``: the closest allowed one, and the list where it is short."""
    allowed = list(allowed)
    close = difflib.get_close_matches(name, allowed, n=1, cutoff=0.6)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    listing = f" (allowed: {', '.join(allowed)})" if len(allowed) <= 12 else ""
    return f"unknown {kind}{hint}{listing}"


def join_key(prefix: str, key: str) -> str:
    """The key path ``prefix.key`` (``key`` at the top)."""
    return f"{prefix}.{key}" if prefix else key


def bounded_list(value: Any, key: str, what: str, maximum: int, plural: str) -> list:
    """``value`` as a list (an array's rows too), refused when it is not a list or has more than
    ``maximum`` items: the error names ``key``."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (Mapping, str)) or not isinstance(value, Iterable):
        raise SceneError(f"must be {what}, got {show(value)}", key)
    value = list(value)
    if len(value) > maximum:
        raise SceneError(f"at most {maximum} {plural} are allowed, got {len(value)}", key)
    return value



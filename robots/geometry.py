"""Obstacle shapes, and the rotation that orients a cylinder or box by its axis.

Shapes are given in the world frame (metres). A cylinder or box is oriented
by ``axis``: the direction of its local z axis (a cylinder's symmetry axis).
Shapes are values: equal when of the same kind with the same numbers
(robots/records.py). The closest points of a segment and a shape are in
robots/distance.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robots.records import record_eq, record_hash


def _vec3(name: str, value) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}")
    return arr


def _positive(name: str, value) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


def _unit_axis(value) -> np.ndarray:
    axis = _vec3("axis", value)
    norm = float(np.linalg.norm(axis))
    if norm < 1e-9:
        raise ValueError(f"axis must not be zero, got {value!r}")
    return axis / norm


def rotation_from_z(axis) -> np.ndarray:
    """A rotation matrix whose third column is the unit vector along ``axis``.

    Written out by hand: the referee calls it for every link it places, and
    numpy's cross product costs tens of µs on 3-vectors.
    """
    z0, z1, z2 = (float(v) for v in axis)
    n = math.sqrt(z0 * z0 + z1 * z1 + z2 * z2)
    z0, z1, z2 = z0 / n, z1 / n, z2 / n
    if abs(z0) < 0.9:  # x = unit(e_x × z)
        x0, x1, x2 = 0.0, -z2, z1
    else:  # x = unit(e_y × z)
        x0, x1, x2 = z2, 0.0, -z0
    m = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
    x0, x1, x2 = x0 / m, x1 / m, x2 / m
    y0, y1, y2 = z1 * x2 - z2 * x1, z2 * x0 - z0 * x2, z0 * x1 - z1 * x0
    return np.array([[x0, y0, z0], [x1, y1, z1], [x2, y2, z2]])


@dataclass(frozen=True, eq=False)
class Cylinder:
    """A finite cylinder: centre (m), unit symmetry axis, radius (m), length (m)."""

    center: np.ndarray
    axis: np.ndarray
    radius: float
    length: float
    kind = "cylinder"
    __eq__ = record_eq
    __hash__ = record_hash

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vec3("center", self.center))
        object.__setattr__(self, "axis", _unit_axis(self.axis))
        object.__setattr__(self, "radius", _positive("radius", self.radius))
        object.__setattr__(self, "length", _positive("length", self.length))

    @property
    def segment(self) -> tuple[np.ndarray, np.ndarray]:
        half = 0.5 * self.length * self.axis
        return self.center - half, self.center + half


@dataclass(frozen=True, eq=False)
class Sphere:
    """A sphere: centre (m), radius (m)."""

    center: np.ndarray
    radius: float
    kind = "sphere"
    __eq__ = record_eq
    __hash__ = record_hash

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vec3("center", self.center))
        object.__setattr__(self, "radius", _positive("radius", self.radius))


@dataclass(frozen=True, eq=False)
class Box:
    """A box: centre (m), edge lengths ``size`` (m) along its local x, y, z; local z = ``axis``."""

    center: np.ndarray
    size: np.ndarray
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    kind = "box"
    __eq__ = record_eq
    __hash__ = record_hash

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vec3("center", self.center))
        size = _vec3("size", self.size)
        if np.any(size <= 0):
            raise ValueError(f"size must be positive, got {self.size!r}")
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "axis", _unit_axis(self.axis))

    @property
    def rotation(self) -> np.ndarray:
        return rotation_from_z(self.axis)


Obstacle = Cylinder | Sphere | Box

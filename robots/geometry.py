"""Obstacle shapes, and the rotations that orient a cylinder or box.

Shapes are given in the world frame (metres). A cylinder or box is oriented by
``orientation``, a unit quaternion [x, y, z, w] (the ROS/MoveIt order), or by the
shorthand ``axis``: the direction of its local z axis (a cylinder's symmetry
axis), the frame about it :func:`rotation_from_z`'s. ``rotation`` is the 3×3
matrix of the shape's frame either way; ``axis`` is its third column. Shapes are
values: equal when of the same kind with the same numbers (robots/records.py).
The closest points of a segment and a shape are in robots/distance.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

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


QUATERNION_UNIT_TOL = 1e-6  # |‖q‖ − 1| allowed of an orientation quaternion


def _positive_required(name: str, value) -> float:
    if value is None:
        raise ValueError(f"{name} is required")
    return _positive(name, value)


def unit_quaternion(value, name: str = "orientation") -> np.ndarray:
    """``value`` as a float array [x, y, z, w] (kept as given), checked: 4 finite numbers, norm 1 within
    :data:`QUATERNION_UNIT_TOL`."""
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (4,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be 4 finite numbers [x, y, z, w], got {value!r}")
    norm = math.sqrt(sum(float(v) * float(v) for v in arr))  # as scenes/validate.py's quaternion
    if abs(norm - 1.0) > QUATERNION_UNIT_TOL:
        raise ValueError(
            f"{name} must be a unit quaternion [x, y, z, w] (norm 1 within "
            f"{QUATERNION_UNIT_TOL:g}), got norm {norm:.9g}"
        )
    return arr


def rotation_from_quaternion(q) -> np.ndarray:
    """The rotation matrix of the quaternion [x, y, z, w] of any norm: the homogeneous form over ‖q‖²,
    exact for the quarter turns (±√½ components square to 0.5000000000000001, over a norm² that is too)."""
    x, y, z, w = (float(v) for v in q)
    xx, yy, zz, ww = x * x, y * y, z * z, w * w
    nn = xx + yy + zz + ww
    return np.array(
        [
            [(ww + xx - yy - zz) / nn, 2.0 * (x * y - z * w) / nn, 2.0 * (x * z + y * w) / nn],
            [2.0 * (x * y + z * w) / nn, (ww - xx + yy - zz) / nn, 2.0 * (y * z - x * w) / nn],
            [2.0 * (x * z - y * w) / nn, 2.0 * (y * z + x * w) / nn, (ww - xx - yy + zz) / nn],
        ]
    )


def quaternion_from_rotation(R) -> np.ndarray:
    """A unit quaternion [x, y, z, w] (w ≥ 0) of the rotation matrix ``R`` (pinocchio's, Eigen's)."""
    q = pin.Quaternion(np.asarray(R, dtype=float)).normalized().coeffs()  # [x, y, z, w]
    return -q if q[3] < 0.0 else q


def _oriented(shape, default_axis) -> None:
    """Check and set a cylinder's or box's ``axis`` and ``orientation`` (frozen: by object.__setattr__).
    With an orientation, ``axis`` becomes its z column; an axis given as well must be that one (as
    dataclasses.replace passes it back), else the two are contradictory."""
    if shape.orientation is None:
        object.__setattr__(shape, "axis", _unit_axis(default_axis if shape.axis is None else shape.axis))
        return
    q = unit_quaternion(shape.orientation)
    object.__setattr__(shape, "orientation", q)
    z = rotation_from_quaternion(q)[:, 2]
    if shape.axis is not None:
        given = _unit_axis(shape.axis)
        if not np.allclose(given, z, rtol=0.0, atol=1e-9):
            raise ValueError(
                f"give axis or orientation, not both: axis {given.tolist()} is not the "
                f"orientation's z axis {z.tolist()}"
            )
    object.__setattr__(shape, "axis", z)


def _rotation(shape) -> np.ndarray:
    if shape.orientation is None:
        return rotation_from_z(shape.axis)
    return rotation_from_quaternion(shape.orientation)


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
    """A finite cylinder: centre (m), unit symmetry axis, radius (m), length (m); or, in place of the
    axis, ``orientation`` [x, y, z, w] (its z axis the symmetry axis; ``axis`` then that one)."""

    center: np.ndarray
    # None in a call: not given (an axis or an orientation is; radius and length are required)
    axis: np.ndarray = None  # type: ignore[assignment]
    radius: float = None  # type: ignore[assignment]
    length: float = None  # type: ignore[assignment]
    orientation: np.ndarray | None = None
    kind = "cylinder"
    __eq__ = record_eq
    __hash__ = record_hash

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vec3("center", self.center))
        if self.axis is None and self.orientation is None:
            raise ValueError("a cylinder needs an axis or an orientation")
        _oriented(self, None)
        object.__setattr__(self, "radius", _positive_required("radius", self.radius))
        object.__setattr__(self, "length", _positive_required("length", self.length))

    @property
    def rotation(self) -> np.ndarray:
        """The cylinder's frame (world ← local, its z the symmetry axis)."""
        return _rotation(self)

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
    """A box: centre (m), edge lengths ``size`` (m) along its local x, y, z; its frame ``orientation``
    [x, y, z, w], or else local z = ``axis`` (default vertical) and x, y as :func:`rotation_from_z`'s."""

    center: np.ndarray
    size: np.ndarray
    axis: np.ndarray = None  # type: ignore[assignment]  # None: vertical, or the orientation's
    orientation: np.ndarray | None = None
    kind = "box"
    __eq__ = record_eq
    __hash__ = record_hash

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vec3("center", self.center))
        size = _vec3("size", self.size)
        if np.any(size <= 0):
            raise ValueError(f"size must be positive, got {self.size!r}")
        object.__setattr__(self, "size", size)
        _oriented(self, (0.0, 0.0, 1.0))

    @property
    def rotation(self) -> np.ndarray:
        """The box's frame (world ← local)."""
        return _rotation(self)


Obstacle = Cylinder | Sphere | Box

"""Equality and hashing by value for frozen records that hold numpy arrays.

A frozen dataclass or NamedTuple with array fields cannot use the generated
``==`` (numpy answers elementwise, and ``bool`` of that raises ValueError) nor
``hash`` (arrays are unhashable). Such a record declares ``eq=False`` (a
dataclass) and takes these functions as its ``__eq__`` / ``__ne__`` /
``__hash__``: two records are equal when they are of the same type and every
field holds the same value, arrays compared by dtype, shape and bytes.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Hashable

import numpy as np


def value_key(value) -> Hashable:
    """A hashable key that is equal for equal values: arrays by (dtype, shape, bytes), tuples and
    lists item by item, dataclass instances by type and fields, anything else as itself."""
    if isinstance(value, np.ndarray):
        return ("ndarray", value.dtype.str, value.shape, np.ascontiguousarray(value).tobytes())
    if isinstance(value, (tuple, list)):
        return (type(value).__name__, *(value_key(v) for v in value))
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (type(value).__qualname__, *(value_key(getattr(value, f.name)) for f in dataclasses.fields(value)))
    return value


def _fields_key(record) -> Hashable:
    if isinstance(record, tuple):  # a NamedTuple
        return (type(record).__qualname__, *(value_key(v) for v in record))
    return value_key(record)


def record_eq(self, other) -> bool:
    if type(other) is not type(self):
        return NotImplemented
    return self is other or _fields_key(self) == _fields_key(other)


def record_ne(self, other) -> bool:
    equal = record_eq(self, other)
    return equal if equal is NotImplemented else not equal


def record_hash(self) -> int:
    return hash(_fields_key(self))

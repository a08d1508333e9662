"""Pickling of the Python result classes (UrdfChain, UrdfModel, ModelInfo, ...).

They are frozen dataclasses whose arrays are read-only. The default pickling (which
copy.copy and copy.deepcopy use too) would give the arrays back writeable and skip the
checks of the constructor. Each class gets a reducer (``copyreg``, so that pickle, copy and
deepcopy all take it) that rebuilds the object through its constructor from its fields,
with every array that was read-only read-only again.
"""

from __future__ import annotations

import copyreg
import dataclasses
from types import ModuleType

import numpy as np


class _ReadOnly:
    """A read-only array inside a pickled state: rebuilt read-only."""

    __slots__ = ("array",)

    def __init__(self, array: np.ndarray) -> None:
        self.array = array

    def __reduce__(self):
        return (_ReadOnly, (self.array,))


def _encode(value):
    if isinstance(value, np.ndarray) and not value.flags.writeable:
        return _ReadOnly(value)
    if type(value) is tuple:
        return tuple(_encode(v) for v in value)
    if type(value) is list:
        return [_encode(v) for v in value]
    if type(value) is dict:
        return {k: _encode(v) for k, v in value.items()}
    return value


def _decode(value):
    if isinstance(value, _ReadOnly):
        # A fresh array after pickle.loads or deepcopy; the original (already read-only)
        # after copy.copy.
        value.array.flags.writeable = False
        return value.array
    if type(value) is tuple:
        return tuple(_decode(v) for v in value)
    if type(value) is list:
        return [_decode(v) for v in value]
    if type(value) is dict:
        return {k: _decode(v) for k, v in value.items()}
    return value


def _reduce(obj):
    fields = {f.name: _encode(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    return (_rebuild, (type(obj), fields))


def _rebuild(cls: type, fields: dict):
    """The object of class ``cls`` with these fields, through its constructor's checks."""
    name = getattr(cls, "__name__", repr(cls))
    if cls not in _REGISTERED:
        raise ValueError(f"{name} state: not a screwjet result class")
    if type(fields) is not dict:
        raise ValueError(f"{name} state: expected a dict of fields, got {type(fields).__name__}")
    expected = {f.name for f in dataclasses.fields(cls)}
    if set(fields) != expected:
        raise ValueError(
            f"{name} state: expected the fields {sorted(expected)}, got {sorted(map(str, fields))}"
        )
    values = _decode(fields)
    init = {f.name: values[f.name] for f in dataclasses.fields(cls) if f.init}
    try:
        obj = cls(**init)
    except TypeError as error:
        raise ValueError(f"{name} state: {error}") from error
    for f in dataclasses.fields(cls):
        if not f.init:
            object.__setattr__(obj, f.name, values[f.name])
    return obj


_REGISTERED: set[type] = set()


def register_dataclasses(*modules: ModuleType) -> None:
    """Registers every public dataclass defined in ``modules``."""
    for module in modules:
        for obj in vars(module).values():
            if (
                isinstance(obj, type)
                and dataclasses.is_dataclass(obj)
                and obj.__module__ == module.__name__
                and not obj.__name__.startswith("_")
            ):
                copyreg.pickle(obj, _reduce)
                _REGISTERED.add(obj)

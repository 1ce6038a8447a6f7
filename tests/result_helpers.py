"""Helpers shared by the result tests: exact equality of results and of model objects."""

import dataclasses
import math

import numpy as np


def assert_same(a, b, where="value"):
    """``a`` and ``b`` are equal: numpy arrays exactly (``np.array_equal``, NaN equal to NaN, same
    dtype), dataclasses field by field and of the same type, containers item by item."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        assert isinstance(a, np.ndarray) and isinstance(b, np.ndarray), where
        assert a.dtype == b.dtype and a.shape == b.shape, (where, a.dtype, b.dtype, a.shape, b.shape)
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), where
    elif dataclasses.is_dataclass(a) and not isinstance(a, type):
        assert type(a) is type(b), (where, type(a), type(b))
        for f in dataclasses.fields(a):
            assert_same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, (list, tuple)):
        assert type(a) is type(b) and len(a) == len(b), (where, a, b)
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), (where, list(a), list(b))
        for k in a:
            assert_same(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, float) and math.isnan(a):
        assert isinstance(b, float) and math.isnan(b), where
    elif a is None or isinstance(a, (bool, int, float, str, np.generic)):
        assert a == b, (where, a, b)
    else:  # objects without state (RigidJoints): same type
        assert type(a) is type(b) and vars(a) == vars(b), (where, a, b)

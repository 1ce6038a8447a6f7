"""Records of swimkit's model objects, to store them in files and rebuild them on load.

``to_record(obj)`` returns a JSON-serialisable dict ``{"type": "CableJoints", "params": {...}}``
holding the object's constructor parameters (the ``__init__`` fields of a frozen dataclass, numpy
arrays with their dtype and shape, tuples kept as tuples); ``from_record(record)`` calls the
registered class with them, so that the rebuilt object equals the original (field by field for
numpy arrays). Registered: :class:`~swimkit.geometry.body.Body`, the media
:class:`~swimkit.media.ViscousMedium` and :class:`~swimkit.media.GranularMedium`, the joint models
:class:`~swimkit.joints.RigidJoints`, :class:`~swimkit.joints.LinearSpring` and
:class:`~swimkit.joints.CableJoints`, and the gaits :class:`~swimkit.gaits.CircleGait`,
:class:`~swimkit.gaits.FourierGait`, :class:`~swimkit.gaits.SampledGait` and
``ReversedGait``. :func:`register` adds a class of one's own (a frozen dataclass whose fields are
numbers, strings, arrays, tuples, lists, dicts or registered objects).

Objects that hold code cannot be stored: :class:`~swimkit.media.CustomMedium` (a force-law
callable), :class:`~swimkit.joints.CustomJoint` and :class:`~swimkit.joints.StateDependentSpring`
(torque or stiffness callables), and any unregistered class. Their record is
``{"type": ..., "params": None, "restorable": False, "description": ...}`` (the object's
``describe()``), and :func:`from_record` returns ``None`` for it with a :class:`NotRestoredWarning`
that names the object and says why.
"""

from __future__ import annotations

import dataclasses
import json
import warnings
from typing import Any

import numpy as np

from ..gaits.base import ReversedGait
from ..gaits.circle import CircleGait
from ..gaits.fourier import FourierGait
from ..gaits.sampled import SampledGait
from ..gaits.serpenoid import SerpenoidGait
from ..geometry.body import Body
from ..joints.base import RigidJoints
from ..joints.cable import CableJoints
from ..joints.servo import SpoolServo
from ..joints.springs import LinearSpring
from ..environment.terms import Tether, WorldForce
from ..media.granular import GranularMedium
from ..media.viscous import ViscousMedium


class NotRestoredWarning(UserWarning):
    """An object stored only as a description (it holds a callable, or its class is unknown) was
    loaded as ``None``."""


_REGISTRY: dict[str, type] = {}


def register(cls: type, name: str | None = None) -> type:
    """Register ``cls`` (a frozen dataclass, or a class without state) under ``name`` (default: its
    ``__name__``) so that :func:`to_record` stores it and :func:`from_record` rebuilds it. Returns
    ``cls`` (usable as a decorator)."""
    key = name or cls.__name__
    existing = _REGISTRY.get(key)
    if existing is not None and existing is not cls:
        raise ValueError(f"record type {key!r} is already registered for {existing.__module__}.{existing.__qualname__}")
    _REGISTRY[key] = cls
    return cls


def registered() -> dict[str, type]:
    """The registered record types (a copy)."""
    return dict(_REGISTRY)


for _cls in (Body, ViscousMedium, GranularMedium, RigidJoints, LinearSpring, CableJoints, CircleGait, FourierGait,
             SampledGait, SerpenoidGait, ReversedGait, WorldForce, Tether, SpoolServo):
    register(_cls)


class _NotStorable(Exception):
    """A value that has no record (a callable, an unregistered object)."""


def _type_name(obj: Any) -> str | None:
    for key, cls in _REGISTRY.items():
        if type(obj) is cls:
            return key
    return None


def _encode(value: Any) -> Any:
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, float)):
        return value
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        if value.dtype == object:
            raise _NotStorable("an object array")
        return {"__ndarray__": value.tolist(), "dtype": value.dtype.str, "shape": list(value.shape)}
    if isinstance(value, tuple):
        return {"__tuple__": [_encode(v) for v in value]}
    if isinstance(value, list):
        return [_encode(v) for v in value]
    if isinstance(value, dict):
        if not all(isinstance(k, str) for k in value):
            raise _NotStorable("a dict with non-string keys")
        return {k: _encode(v) for k, v in value.items()}
    if _type_name(value) is not None:
        record = to_record(value)
        if not record.get("restorable", True):
            raise _NotStorable(f"a {record['type']} ({record.get('reason', 'not storable')})")
        return {"__object__": record}
    if callable(value):
        raise _NotStorable(f"the callable {getattr(value, '__qualname__', repr(value))}")
    raise _NotStorable(f"a value of type {type(value).__name__}")


def _decode(value: Any) -> Any:
    if isinstance(value, list):
        return [_decode(v) for v in value]
    if isinstance(value, dict):
        if "__ndarray__" in value:
            return np.array(value["__ndarray__"], dtype=np.dtype(value["dtype"])).reshape(value["shape"])
        if "__tuple__" in value:
            return tuple(_decode(v) for v in value["__tuple__"])
        if "__object__" in value:
            obj = from_record(value["__object__"])
            if obj is None:
                raise _NotStorable(f"the nested {value['__object__'].get('type')} could not be rebuilt")
            return obj
        return {k: _decode(v) for k, v in value.items()}
    return value


def _description(obj: Any) -> Any:
    from ..provenance import _plain

    if hasattr(obj, "describe"):
        try:
            return _plain(obj.describe())
        except Exception:  # a description is best effort
            pass
    return repr(obj)


def to_record(obj: Any) -> dict | None:
    """``{"type": name, "params": {...}}`` for a registered object (``None`` for ``None``).

    An object that cannot be stored gives ``{"type", "params": None, "restorable": False,
    "reason", "description"}`` instead of raising: it loads as ``None``.
    """
    if obj is None:
        return None
    name = _type_name(obj)
    reason = None
    if name is None:
        reason = f"{type(obj).__module__}.{type(obj).__qualname__} is not a registered record type"
    else:
        try:
            if dataclasses.is_dataclass(obj):
                params = {f.name: _encode(getattr(obj, f.name)) for f in dataclasses.fields(obj) if f.init}
            elif getattr(obj, "__dict__", None):
                raise _NotStorable(f"{name} has state but is not a dataclass")
            else:
                params = {}
            return {"type": name, "params": params}
        except _NotStorable as exc:
            reason = f"it holds {exc}"
    return {"type": type(obj).__name__, "params": None, "restorable": False, "reason": reason,
            "description": _description(obj)}


def from_record(record: dict | None, warn: bool = True) -> Any:
    """Rebuild the object of a :func:`to_record` record; ``None`` (with a :class:`NotRestoredWarning`
    unless ``warn`` is False) when the record holds only a description or names an unknown type."""
    if record is None:
        return None
    name = record.get("type")
    problem = None
    if not record.get("restorable", True) or record.get("params") is None:
        problem = record.get("reason") or "it was stored as a description only"
    elif name not in _REGISTRY:
        problem = (f"the type {name!r} is not registered (swimkit.io.objects.register it before loading)")
    else:
        try:
            params = {k: _decode(v) for k, v in record["params"].items()}
            return _REGISTRY[name](**params)
        except _NotStorable as exc:
            problem = str(exc)
    if warn:
        warnings.warn(f"{name} could not be rebuilt and is loaded as None: {problem}; stored description: "
                      f"{json.dumps(record.get('description'), default=str)}", NotRestoredWarning, stacklevel=2)
    return None


def encode_value(value: Any) -> Any:
    """A JSON-serialisable form of ``value`` (numbers, strings, None, numpy arrays, tuples, lists,
    dicts with string keys, registered objects, nested); :func:`decode_value` inverts it. Raises
    ``TypeError`` for anything else (e.g. a callable)."""
    try:
        return _encode(value)
    except _NotStorable as exc:
        raise TypeError(f"cannot store {exc}") from None


def decode_value(value: Any) -> Any:
    """Inverse of :func:`encode_value` (``TypeError`` if a nested object cannot be rebuilt)."""
    try:
        return _decode(value)
    except _NotStorable as exc:
        raise TypeError(str(exc)) from None


def to_json(obj: Any) -> str:
    """:func:`to_record` as a JSON string (a list of records for a list or tuple of objects)."""
    if isinstance(obj, (list, tuple)):
        return json.dumps([to_record(o) for o in obj])
    return json.dumps(to_record(obj))


def from_json(text: str, warn: bool = True) -> Any:
    """Inverse of :func:`to_json` (a tuple of objects for a list of records)."""
    data = json.loads(text)
    if isinstance(data, list):
        return tuple(from_record(r, warn) for r in data)
    return from_record(data, warn)


def is_restorable(record: dict | None) -> bool:
    """Whether :func:`from_record` can rebuild ``record`` (``None`` counts as restorable)."""
    return record is None or (record.get("restorable", True) and record.get("params") is not None
                              and record.get("type") in _REGISTRY)


__all__ = ["to_record", "from_record", "to_json", "from_json", "encode_value", "decode_value", "register",
           "registered", "is_restorable", "NotRestoredWarning"]

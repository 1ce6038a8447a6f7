"""Provenance records attached to every result: parameters, swimkit version, frame and units."""

from __future__ import annotations

import dataclasses
import datetime as _dt
import json
import platform
from typing import Any

import numpy as np

from ._version import __version__


def _plain(value: Any) -> Any:
    """Turn numpy and dataclass values into JSON-serialisable ones."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        if hasattr(value, "describe"):
            return _plain(value.describe())
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if not isinstance(value, type) and callable(getattr(value, "describe", None)):
        return _plain(value.describe())  # e.g. RigidJoints, which is not a dataclass
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if callable(value):
        return getattr(value, "__qualname__", repr(value))
    return value


def provenance(**parameters: Any) -> dict:
    """A provenance dict: the given parameters plus version, time and platform."""
    return {
        "swimkit_version": __version__,
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "units": "SI inside (m, s, rad, N); displacements reported in body lengths (BL)",
        "parameters": _plain(parameters),
    }


def to_json(record: dict) -> str:
    """Serialise a provenance or result record (numpy-aware)."""
    return json.dumps(_plain(record), indent=2, sort_keys=False)

"""Small checks that turn bad input into an :class:`InputError` naming the parameter."""

from __future__ import annotations

import math

import numpy as np

from .errors import ConvergenceError, InputError


def check_positive(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` as float if it is finite and > 0, else raise :class:`InputError`."""
    v = float(value)
    if not math.isfinite(v) or v <= 0.0:
        raise InputError(f"{name} must be a finite number > 0{' ' + unit if unit else ''}, got {value!r}", name)
    return v


def check_nonnegative(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` as float if it is finite and >= 0, else raise :class:`InputError`."""
    v = float(value)
    if not math.isfinite(v) or v < 0.0:
        raise InputError(f"{name} must be a finite number >= 0{' ' + unit if unit else ''}, got {value!r}", name)
    return v


def check_range(name: str, value: float, low: float, high: float, unit: str = "",
                low_open: bool = False, high_open: bool = False) -> float:
    """Return ``value`` as float if it lies in the interval, else raise :class:`InputError`."""
    v = float(value)
    bad = not math.isfinite(v)
    bad = bad or (v <= low if low_open else v < low) or (v >= high if high_open else v > high)
    if bad:
        lb = "(" if low_open else "["
        rb = ")" if high_open else "]"
        raise InputError(f"{name} must be in {lb}{low:g}, {high:g}{rb}{' ' + unit if unit else ''}, got {value!r}",
                         name)
    return v


def check_int(name: str, value: int, low: int, high: int | None = None) -> int:
    """Return ``value`` as int if it is an integer in [low, high], else raise :class:`InputError`."""
    try:
        iv = int(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an integer, got {value!r}", name) from None
    if iv != value or iv < low or (high is not None and iv > high):
        hi = "inf" if high is None else str(high)
        raise InputError(f"{name} must be an integer in [{low}, {hi}], got {value!r}", name)
    return iv


def check_finite_result(name: str, array: np.ndarray) -> np.ndarray:
    """Raise :class:`ConvergenceError` if a computed result holds NaN or inf (NaN never leaves)."""
    if not np.all(np.isfinite(array)):
        raise ConvergenceError(f"{name} contains non-finite values; the computation failed")
    return array

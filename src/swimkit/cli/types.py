"""Value types of the command-line options.

Each type parses one option's text and raises :class:`argparse.ArgumentTypeError` with the unit
and the allowed range; argparse prefixes the option's name, so the message names what the user
typed. The ranges here are the single statement of each option's range: the option's help text
quotes them (:func:`range_text`).
"""

from __future__ import annotations

import argparse
import math
from typing import Callable

from ..runs.params import interval_text  # the range as the help and the errors state it

#: Most values one swept axis may have (a batched computation of this many rows).
MAX_SWEEP_VALUES = 1000


def finite(text: str) -> float:
    """A finite number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


def number_in(low: float | None, high: float | None, unit: str = "", low_open: bool = True,
              high_open: bool = False) -> Callable[[str], float]:
    """A finite number in the interval from ``low`` to ``high`` (None: unbounded on that side)."""
    text_range = interval_text(low, high, unit, low_open, high_open)

    def parse(text: str) -> float:
        v = finite(text)
        bad_low = low is not None and (v < low or (low_open and v == low))
        bad_high = high is not None and (v > high or (high_open and v == high))
        if bad_low or bad_high:
            raise argparse.ArgumentTypeError(f"must be {text_range}, got {text!r}")
        return v
    parse.__name__ = "number"
    parse.range_text = text_range  # type: ignore[attr-defined]
    return parse


def integer_in(low: int, high: int | None = None) -> Callable[[str], int]:
    """An integer in [low, high] (high None: unbounded)."""
    text_range = f">= {low}" if high is None else f"in [{low}, {high}]"

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if v < low or (high is not None and v > high):
            raise argparse.ArgumentTypeError(f"must be an integer {text_range}, got {text!r}")
        return v
    parse.__name__ = "integer"
    parse.range_text = text_range  # type: ignore[attr-defined]
    return parse


def range_text(value_type) -> str:
    """The range a value type accepts, for help texts."""
    return getattr(value_type, "range_text", "")


def value_range(low: float, strict_low: bool, unit: str, name: str = "range") -> Callable[[str], tuple[float, ...]]:
    """``START:STOP:STEP`` -> the values ``START, START + STEP, ...`` up to and including STOP
    (within 1e-9 of a step), every value ``>= low`` (``> low`` if ``strict_low``); a single
    number is a one-value range."""
    bound = f"{'>' if strict_low else '>='} {low:g}{' ' + unit if unit else ''}"

    def parse(text: str) -> tuple[float, ...]:
        parts = text.split(":")
        if len(parts) == 1:
            v = finite(text)
            parts = [text, text, "1"]
        if len(parts) != 3:
            raise argparse.ArgumentTypeError(f"expected START:STOP:STEP (e.g. 0:1.25:0.25) or one number, got {text!r}")
        try:
            start, stop, step = (float(x) for x in parts)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected START:STOP:STEP of numbers (e.g. 0:1.25:0.25), "
                                             f"got {text!r}") from None
        if not all(math.isfinite(v) for v in (start, stop, step)):
            raise argparse.ArgumentTypeError(f"expected finite numbers, got {text!r}")
        for v in (start, stop):
            if v < low or (strict_low and v == low):
                raise argparse.ArgumentTypeError(f"values must be {bound}, got {text!r}")
        if step <= 0:
            raise argparse.ArgumentTypeError(f"STEP must be > 0, got {text!r}")
        if stop < start:
            raise argparse.ArgumentTypeError(f"STOP must be >= START, got {text!r}")
        n = int(math.floor((stop - start + 1e-9) / step)) + 1
        if n > MAX_SWEEP_VALUES:
            raise argparse.ArgumentTypeError(f"at most {MAX_SWEEP_VALUES} values, {text!r} gives {n}")
        return tuple(round(start + k * step, 12) for k in range(n))
    parse.__name__ = name
    parse.range_text = f"START:STOP:STEP, values {bound}"  # type: ignore[attr-defined]
    return parse


def slack_ratio(text: str) -> float:
    """The cable slack ratio l0 / r, > 1."""
    v = finite(text)
    if v <= 1:
        raise argparse.ArgumentTypeError(f"must be > 1 (no slack otherwise), got {text!r}")
    return v


slack_ratio.range_text = "> 1"  # type: ignore[attr-defined]

#: ``START:STOP:STEP`` of G values (>= 0).
parse_G_range = value_range(0.0, False, "", "G range")


def G_value_list(text: str) -> tuple[float, ...]:
    """``0,0.5,1`` -> (0.0, 0.5, 1.0): compliance values, each >= 0 (one per tracked trial)."""
    out = []
    for part in text.split(","):
        v = finite(part.strip())
        if v < 0:
            raise argparse.ArgumentTypeError(f"G must be >= 0 (dimensionless), got {part.strip()!r}")
        out.append(v)
    return tuple(out)


G_value_list.__name__ = "G list"
G_VALUE_LIST = G_value_list

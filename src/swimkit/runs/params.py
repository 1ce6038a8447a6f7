"""Declaring a spec field once: its unit, allowed range, default, command-line flag and help text.

A spec (:mod:`swimkit.runs.specs`) is a frozen dataclass whose fields are made with
:func:`param`. The declaration is stored in the field's metadata as a :class:`Param`, and every
front end reads it from there: the command line builds its option, value type, range text and
help from it (``cli/options.py``), ``cli/options.DEFAULTS`` is the table of the declared defaults,
and the spec checks its own values against the declared range (:func:`check_fields`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from ..errors import InputError


def interval_text(low: float | None, high: float | None, unit: str = "", low_open: bool = True,
                  high_open: bool = False) -> str:
    """``'in (0, 90] deg'``, ``'> 0 s'``, ``'>= 0'``: a range as the help texts and the errors state it.

    Parameters
    ----------
    low, high : float or None
        Bounds in the value's unit (None: unbounded on that side).
    unit : str
        Unit appended after the range ("" for none).
    low_open, high_open : bool
        Whether the bound itself is excluded.
    """
    u = f" {unit}" if unit else ""
    if low is not None and high is not None:
        return f"in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}{u}"
    if low is not None:
        return f"{'>' if low_open else '>='} {low:g}{u}"
    if high is not None:
        return f"{'<' if high_open else '<='} {high:g}{u}"
    return "any finite number" + u


@dataclass(frozen=True)
class Param:
    """The declaration of one spec field.

    Attributes
    ----------
    name : str
        The field's name; also the option's destination on the command line.
    default : object
        The default value, in ``unit`` (None: derived at build time, e.g. from the medium's
        torque scale; ``default_text`` then says how).
    flag : str
        The command-line option, e.g. ``"--G"``.
    unit : str
        Unit of the value (``"deg"``, ``"N m/rad"``, ``"dimensionless"``, ``""`` for a count or a
        choice).
    kind : {"number", "integer", "choice", "bool"}
        The value's type.
    low, high : float or None
        Allowed range (None: unbounded on that side); ``low_open``, ``high_open`` exclude the bound.
    choices : tuple of str
        Allowed values of a ``"choice"``.
    help : str
        The help text, with ``{range}`` for the range text and ``{default}`` for the default.
    metavar : str or None
        The option's value placeholder in the usage line.
    default_text : str or None
        How the help states the default (None: ``format(default, "g")`` for numbers).
    range_override : str or None
        The range text, where it is not an interval (e.g. ``"> 1"`` of the slack ratio, whose
        value must exceed 1 with the message of :func:`swimkit.cli.types.slack_ratio`).
    """

    name: str
    default: Any
    flag: str
    unit: str = ""
    kind: str = "number"
    low: float | None = None
    high: float | None = None
    low_open: bool = True
    high_open: bool = False
    choices: tuple = ()
    help: str = ""
    metavar: str | None = None
    default_text: str | None = None
    range_override: str | None = None

    @property
    def range_text(self) -> str:
        """The allowed range in words (``'in (0, 90] deg'``, ``'a count in [1, 1000]'`` reads
        ``'in [1, 1000]'``; a choice lists its values)."""
        if self.range_override is not None:
            return self.range_override
        if self.kind == "integer":
            return f">= {self.low}" if self.high is None else f"in [{self.low}, {self.high}]"
        if self.kind == "choice":
            return "one of " + ", ".join(self.choices)
        if self.kind == "bool":
            return "true or false"
        return interval_text(self.low, self.high, self.unit, self.low_open, self.high_open)

    @property
    def default_str(self) -> str:
        """The default as the help states it."""
        if self.default_text is not None:
            return self.default_text
        if self.kind == "number" and self.default is not None:
            return format(self.default, "g")
        return str(self.default)

    def help_text(self, **extra: str) -> str:
        """The help text with its ``{range}`` and ``{default}`` (and ``extra``) filled in."""
        return self.help.format(range=self.range_text, default=self.default_str, **extra)

    def contains(self, value: Any) -> bool:
        """Whether ``value`` is allowed (a finite number in range, an integer in range, a choice)."""
        if self.kind == "choice":
            return value in self.choices
        if self.kind == "bool":
            return isinstance(value, bool)
        if self.kind == "integer":
            if isinstance(value, bool) or int(value) != value:
                return False
        try:
            v = float(value)
        except (TypeError, ValueError):
            return False
        if not math.isfinite(v):
            return False
        if self.low is not None and (v < self.low or (self.low_open and v == self.low)):
            return False
        if self.high is not None and (v > self.high or (self.high_open and v == self.high)):
            return False
        return True

    def check(self, value: Any, owner: str = "") -> Any:
        """``value`` if :meth:`contains` it, else an :class:`InputError` naming the field, its range
        and its unit (``owner``: the spec, in the message)."""
        if not self.contains(value):
            where = f" ({owner})" if owner else ""
            raise InputError(f"{self.name}{where} must be {self.range_text}, got {value!r}", self.name)
        return value


def param(default: Any, *, flag: str, help: str, unit: str = "", kind: str = "number",
          low: float | None = None, high: float | None = None, low_open: bool = True, high_open: bool = False,
          choices: tuple = (), metavar: str | None = None, default_text: str | None = None,
          range_override: str | None = None) -> Any:
    """A dataclass field declared once: default, flag, unit, range and help (see :class:`Param`).

    The field's name is filled in by :func:`params` (a dataclass field does not know its name
    when it is made).
    """
    p = Param(name="", default=default, flag=flag, unit=unit, kind=kind, low=low, high=high, low_open=low_open,
              high_open=high_open, choices=tuple(choices), help=help, metavar=metavar, default_text=default_text,
              range_override=range_override)
    return dataclasses.field(default=default, metadata={"param": p})


def params(spec: Any) -> dict[str, Param]:
    """The declared fields of a spec class (or instance): name -> :class:`Param`, in field order."""
    out = {}
    for f in dataclasses.fields(spec):
        p = f.metadata.get("param")
        if p is not None:
            out[f.name] = dataclasses.replace(p, name=f.name)
    return out


def check_fields(spec: Any, names: tuple[str, ...] | None = None) -> None:
    """Check the declared fields of a spec instance against their ranges (None values are the
    derived defaults and pass; a tuple is checked value by value)."""
    owner = type(spec).__name__
    for name, p in params(spec).items():
        if names is not None and name not in names:
            continue
        value = getattr(spec, name)
        if value is None:
            continue
        for v in (value if isinstance(value, tuple) else (value,)):
            p.check(v, owner)

"""The rows of a small CSV table file, as the readers of measured data take them."""

from __future__ import annotations

import csv

from ..errors import InputError


def read_rows(path) -> list[list[str]]:
    """The rows of the CSV file ``path`` without blank rows and ``#`` comment rows (a UTF-8 byte
    order mark is ignored); a file that cannot be read is an :class:`InputError` naming it."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            return [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None

"""Read or write a tracked trial in any supported format: Motive CSV, C3D, plain CSV.

``format="auto"`` picks the reader from the file: ``.c3d`` is C3D; a ``.csv`` whose first cell is
``Format Version`` (or that has a ``Type`` row) is a Motive export; otherwise a plain CSV.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from ..errors import InputError
from .c3dfile import read_c3d, write_c3d
from .markers import DEFAULT_MARKERS, MarkerTrial
from .motive import read_motive, write_motive
from .plaincsv import read_csv, write_csv

FORMATS = ("motive", "c3d", "csv")


def detect_format(path) -> str:
    """``"motive"``, ``"c3d"`` or ``"csv"`` for the file at ``path`` (see the module docstring)."""
    p = Path(path)
    if p.suffix.lower() == ".c3d":
        return "c3d"
    try:
        with open(p, encoding="utf-8-sig", errors="replace") as fh:
            head = [fh.readline() for _ in range(8)]
    except OSError as exc:
        raise InputError(f"{p}: cannot read ({exc.strerror})") from None
    if head[0].lower().startswith("format version") or any(
            line.lstrip(",").lower().startswith("type,") for line in head):
        return "motive"
    return "csv"


def read_trial(path, file_format: str = "auto", markers: Sequence[str] = DEFAULT_MARKERS) -> MarkerTrial:
    """Read the four body markers of a trial file (``file_format`` one of auto, motive, c3d, csv)."""
    if file_format not in ("auto",) + FORMATS:
        raise InputError(f"format must be one of auto, {', '.join(FORMATS)}; got {file_format!r}", "file_format")
    if not Path(path).is_file():
        raise InputError(f"{path}: no such file")
    kind = detect_format(path) if file_format == "auto" else file_format
    reader = {"motive": read_motive, "c3d": read_c3d, "csv": read_csv}[kind]
    return reader(path, markers)


def write_trial(trial: MarkerTrial, path, file_format: str, force: bool = False) -> None:
    """Write ``trial`` as ``file_format`` (motive, c3d, csv); an existing file needs ``force``.

    The positions are written as they are (the synthetic trials put Motive files Y up and C3D
    files Z up, as those systems do).
    """
    if file_format not in FORMATS:
        raise InputError(f"trial format must be one of {', '.join(FORMATS)}; got {file_format!r}", "file_format")
    if Path(path).exists() and not force:
        raise InputError(f"{path} exists; set force to overwrite it", "force")
    {"motive": write_motive, "c3d": write_c3d, "csv": write_csv}[file_format](trial, path)

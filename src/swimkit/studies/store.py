"""The result store of a study: a pre-allocated Zarr group, a status mask, one region per point.

Layout (Zarr format 2, readable by ``xarray.open_zarr``):

- one coordinate per axis (a zipped group: one dimension, its axes as coordinates on it);
- ``status`` (int8, the dims): 0 pending, 1 done, 2 failed; ``error`` (fixed-width text): the
  failure's ``Type: message``;
- one float64 variable per numeric scalar key of the task's JSON object (booleans as 0/1, ``null``
  as NaN), one per fixed-length list of numbers (an extra dimension ``<key>_index``) and one
  fixed-width text variable per string key; NaN / empty where a point is not done. Keys that name
  an axis are not repeated (the coordinate is the value), and wall times (``elapsed_s``) are left
  out: a store's data do not depend on when or where it was computed.
- attributes: the study (``swimkit_study``: task, base, axes, zip as JSON; ``swimkit_study_digest``),
  the variables' schema (``swimkit_schema``) and the provenance (swimkit version, python, numpy,
  the task's command).

The data variables are created when the first point is done (their names come from its JSON
object). One process writes (the coordinator of ``study run``): each result goes to its own region
(the point's index), data first and then the status, and Zarr replaces each chunk file atomically,
so a run killed at any moment leaves every point either done with all its values or not done;
``study status`` can read the store while a run writes it.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ..errors import InputError
from .spec import StudySpec

PENDING, DONE, FAILED = 0, 1, 2
ERROR_WIDTH = 400
TEXT_WIDTH = 120
#: Points per chunk (about; whole trailing dimensions first).
CHUNK_POINTS = 1024
ZARR_FORMAT = 2
STORE_FORMAT = "swimkit.StudyStore/1"
#: Record keys never stored: timings differ from run to run.
SKIPPED_KEYS = ("elapsed_s",)


def _units(key: str) -> tuple[str, str]:
    """``(units, long_name)`` of a record key: the compliance table's when it has the key, else
    from the key's unit suffix (``_bl`` body lengths, ``_deg``, ``_rad``, ``_j``, ``_m``, ``_s``, ...)."""
    from ..runs.compliance import TABLE_VARIABLES

    if key in TABLE_VARIABLES:
        return TABLE_VARIABLES[key]
    suffixes = (("_n_m_per_rad", "N m rad-1"), ("_bl", "1"), ("_deg", "degree"), ("_rad", "rad"), ("_j", "J"),
                ("_kg", "kg"), ("_m", "m"), ("_s", "s"))
    for suffix, units in suffixes:
        if key.endswith(suffix):
            extra = " / body length" if suffix == "_bl" else ""
            return units, key.replace("_", " ") + extra
    return "1", key.replace("_", " ")


def schema_of(record: dict, skip: set[str]) -> list[dict]:
    """The variables of a task's JSON object: ``{"name", "kind": "number"|"text", "length"}``
    (``length``: of a list of numbers, else None), in the object's order."""
    out = []
    for key, v in record.items():
        if key in skip or key in SKIPPED_KEYS:
            continue
        if v is None or isinstance(v, (bool, int, float)):
            out.append({"name": key, "kind": "number", "length": None})
        elif isinstance(v, str):
            out.append({"name": key, "kind": "text", "length": None})
        elif (isinstance(v, list) and v and all(isinstance(x, (int, float)) and not isinstance(x, bool) or x is None
                                                for x in v)):
            out.append({"name": key, "kind": "number", "length": len(v)})
    return out


def _number(v) -> float:
    if v is None:
        return math.nan
    return float(v)


def _chunks(shape: tuple[int, ...]) -> tuple[int, ...]:
    """Chunk sizes of about :data:`CHUNK_POINTS` points, whole trailing dimensions first."""
    chunks, budget = [], CHUNK_POINTS
    for n in reversed(shape):
        c = max(1, min(n, budget))
        chunks.append(c)
        budget = max(1, budget // max(c, 1))
    return tuple(reversed(chunks))


class StudyMismatch(InputError):
    """The store holds another study (``difference`` says what differs)."""

    def __init__(self, path: Path, difference: str) -> None:
        super().__init__(f"store {path} holds another study ({difference}); pass force=True to discard it")
        self.difference = difference


def _is_store(path: Path) -> bool:
    return (path / ".zattrs").is_file() and "swimkit_study" in json.loads((path / ".zattrs").read_text() or "{}")


class StudyStore:
    """A study's Zarr store on disk (see the module docstring).

    Open one with :meth:`create` (a new store, or an existing one of the same study) or
    :meth:`open` (an existing one, e.g. for ``study status``).
    """

    def __init__(self, path: Path, spec: StudySpec) -> None:
        self.path = Path(path)
        self.spec = spec
        self._group = None

    # -- opening --------------------------------------------------------------------------------
    @classmethod
    def open(cls, path: str | os.PathLike, option: str = "STORE") -> "StudyStore":
        """An existing store (an :class:`InputError` if ``path`` is not one)."""
        p = Path(path)
        if not p.exists():
            raise InputError(f"{option} {p} does not exist")
        if not p.is_dir() or not _is_store(p):
            raise InputError(f"{option} {p} is not a swimkit study store")
        attrs = json.loads((p / ".zattrs").read_text())
        spec = StudySpec.from_dict(json.loads(attrs["swimkit_study"]), source=str(p))
        return cls(p, spec)

    @classmethod
    def create(cls, path: str | os.PathLike, spec: StudySpec, force: bool = False) -> tuple["StudyStore", bool]:
        """The store of ``spec`` at ``path``: ``(store, resumed)``. An existing store of the same
        study is resumed; one of another study is refused (an :class:`InputError` naming what
        differs) unless ``force``, which starts it anew; a path that is not a study store is
        never replaced."""
        p = Path(path)
        if p.exists():
            if not p.is_dir() or not _is_store(p):
                raise InputError(f"{p} exists and is not a swimkit study store; give a new path")
            old = cls.open(p, "store")
            if old.spec.digest() == spec.digest():
                return cls(p, spec), True
            if not force:
                raise StudyMismatch(p, _difference(old.spec, spec))
            shutil.rmtree(p)
        cls._allocate(p, spec)
        return cls(p, spec), False

    @staticmethod
    def _allocate(p: Path, spec: StudySpec) -> None:
        """Write the empty store to a temporary directory beside ``p``, then rename it into place."""
        import xarray as xr

        from ..provenance import provenance

        parent = p.parent if str(p.parent) else Path(".")
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".swimkit-tmp-", suffix=".zarr", dir=parent))
        try:
            ds = xr.Dataset(coords=_coords(spec))
            ds["status"] = (spec.dims, np.zeros(spec.shape, np.int8),
                            {"long_name": "state of the point", "flag_values": [PENDING, DONE, FAILED],
                             "flag_meanings": "pending done failed"})
            ds["error"] = (spec.dims, np.full(spec.shape, "", dtype=f"<U{ERROR_WIDTH}"),
                           {"long_name": "error of a failed point (Type: message)"})
            cli = _command_line(spec)
            ds.attrs.update({
                "swimkit_format": STORE_FORMAT, "task": spec.task, "description": spec.description,
                "swimkit_study": json.dumps(spec.to_dict()), "swimkit_study_digest": spec.digest(),
                "command": cli,
                "provenance_json": json.dumps(provenance(study=spec.to_dict(), command=cli),
                                              default=str)})
            chunks = _chunks(spec.shape)
            encoding = {v: {"chunks": chunks} for v in ("status", "error")}
            shutil.rmtree(tmp)
            ds.to_zarr(str(tmp), mode="w-", zarr_format=ZARR_FORMAT, consolidated=True, encoding=encoding)
            os.replace(tmp, p)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise

    # -- reading --------------------------------------------------------------------------------
    def group(self, mode: str = "r"):
        import zarr

        if self._group is None or mode != "r":
            self._group = zarr.open_group(str(self.path), mode=mode, zarr_format=ZARR_FORMAT)
        return self._group

    def status(self) -> np.ndarray:
        """The status array (read from disk now)."""
        import zarr

        return np.asarray(zarr.open_array(str(self.path / "status"), mode="r", zarr_format=ZARR_FORMAT)[...])

    def counts(self) -> dict:
        s = self.status()
        return {"total": int(s.size), "done": int((s == DONE).sum()), "failed": int((s == FAILED).sum()),
                "pending": int((s == PENDING).sum())}

    def failures(self) -> list[dict]:
        """``[{"point": {axis: value}, "error": message}]`` of the failed points."""
        import zarr

        s = self.status().reshape(-1)
        flat = np.flatnonzero(s == FAILED)
        if flat.size == 0:
            return []
        err = np.asarray(zarr.open_array(str(self.path / "error"), mode="r", zarr_format=ZARR_FORMAT)[...]).reshape(-1)
        return [{"point": self.spec.point(int(i)), "error": str(err[i])} for i in flat]

    def schema(self) -> list[dict] | None:
        attrs = self.group().attrs.asdict()
        return json.loads(attrs["swimkit_schema"]) if "swimkit_schema" in attrs else None

    # -- writing --------------------------------------------------------------------------------
    def ensure_schema(self, record: dict) -> list[dict]:
        """The data variables (created from ``record``, a task's JSON object, if not yet there)."""
        import xarray as xr
        import zarr

        schema = self.schema()
        if schema is not None:
            return schema
        skip = set(self.spec.dims) | {a.name for a in self.spec.axes}
        schema = schema_of(record, skip)
        data, chunks = {}, _chunks(self.spec.shape)
        encoding = {}
        for var in schema:
            units, long_name = _units(var["name"])
            attrs = {"units": units, "long_name": long_name}
            if var["kind"] == "text":
                arr = np.full(self.spec.shape, "", dtype=f"<U{TEXT_WIDTH}")
                attrs = {"long_name": long_name}
                dims, ch = self.spec.dims, chunks
            elif var["length"] is None:
                arr, dims, ch = np.full(self.spec.shape, np.nan), self.spec.dims, chunks
            else:
                n = var["length"]
                arr, dims, ch = (np.full(self.spec.shape + (n,), np.nan), self.spec.dims + (f"{var['name']}_index",),
                                 chunks + (n,))
            data[var["name"]] = (dims, arr, attrs)
            encoding[var["name"]] = {"chunks": ch}
        attrs = zarr.open_group(str(self.path), mode="r", zarr_format=ZARR_FORMAT).attrs.asdict()
        # xarray's append writes the group's attributes too: give it the store's own
        xr.Dataset(data, attrs={**attrs, "swimkit_schema": json.dumps(schema)}).to_zarr(
            str(self.path), mode="a", zarr_format=ZARR_FORMAT, consolidated=False, encoding=encoding)
        zarr.consolidate_metadata(str(self.path), zarr_format=ZARR_FORMAT)
        self._group = None
        return schema

    def write(self, results: list[tuple[int, dict]]) -> None:
        """Store ``results`` (``(flat index, run_point's answer)``): every done point's values,
        then the status and errors of all of them."""
        import zarr

        if not results:
            return
        done = [(i, r["record"]) for i, r in results if r.get("ok")]
        failed = [(i, r["error"]) for i, r in results if not r.get("ok")]
        g = zarr.open_group(str(self.path), mode="r+", zarr_format=ZARR_FORMAT)
        if done:
            schema = self.ensure_schema(done[0][1])
            g = zarr.open_group(str(self.path), mode="r+", zarr_format=ZARR_FORMAT)
            idx = tuple(np.array(c) for c in zip(*[self.spec.index(i) for i, _ in done]))
            for var in schema:
                name, arr = var["name"], g[var["name"]]
                if var["kind"] == "text":
                    arr.vindex[idx] = np.array([str(rec.get(name, ""))[:TEXT_WIDTH] for _, rec in done],
                                               dtype=f"<U{TEXT_WIDTH}")
                elif var["length"] is None:
                    arr.vindex[idx] = np.array([_scalar(rec.get(name)) for _, rec in done], float)
                else:
                    for (i, rec) in done:
                        arr[self.spec.index(i)] = _vector(rec.get(name), var["length"])
        status = [(i, DONE, "") for i, _ in done] + [(i, FAILED, e[:ERROR_WIDTH]) for i, e in failed]
        idx = tuple(np.array(c) for c in zip(*[self.spec.index(i) for i, _, _ in status]))
        g["error"].vindex[idx] = np.array([e for _, _, e in status], dtype=f"<U{ERROR_WIDTH}")
        g["status"].vindex[idx] = np.array([s for _, s, _ in status], np.int8)

    # -- export ---------------------------------------------------------------------------------
    def to_dataset(self):
        """The store as one in-memory :class:`xarray.Dataset` (dims = axes, one variable per key)."""
        import xarray as xr

        ds = xr.open_zarr(str(self.path), consolidated=True, zarr_format=ZARR_FORMAT).load()
        ds.attrs.pop("swimkit_schema", None)
        return ds


def _scalar(v) -> float:
    if isinstance(v, (bool, int, float)) or v is None:
        return _number(v)
    return math.nan


def _vector(v, n: int) -> np.ndarray:
    if isinstance(v, list) and len(v) == n:
        return np.array([_number(x) for x in v], float)
    return np.full(n, np.nan)


def _coords(spec: StudySpec) -> dict:
    coords = {}
    for d, g in zip(spec.dims, spec.groups):
        for i in g:
            ax = spec.axes[i]
            values = np.array(ax.values)
            if values.dtype.kind == "i":
                values = values.astype(float) if any(isinstance(v, float) for v in ax.values) else values
            attrs = {"long_name": f"--{ax.option} of swimkit {_command(spec)}"}
            units = _option_units(ax.option)
            if units:
                attrs["units"] = units
            coords[ax.name] = (d, values, attrs)
    return coords


def _command(spec: StudySpec) -> str:
    from . import tasks

    return tasks.get(spec.task).command


#: Units of the command-line options a study may sweep (the CLI's units: degrees, s, m, ...).
OPTION_UNITS = {"amplitude": "degree", "period": "s", "link-length": "m", "joint-limit": "degree",
                "stiffness": "N m rad-1", "k-skin": "N m rad-1", "k-cable": "N m rad-1", "G": "1",
                "slack-ratio": "1", "drag-ratio": "1", "drag-coefficient": "N s m-2", "mass": "kg"}


def _option_units(option: str) -> str:
    return OPTION_UNITS.get(option, "")


def _command_line(spec: StudySpec) -> str:
    """The command of the study's first point, for the record."""
    return f"swimkit {_command(spec)} " + " ".join(spec.argv(0))


def _difference(old: StudySpec, new: StudySpec) -> str:
    """What differs between two studies, in words."""
    a, b = old.to_dict(), new.to_dict()
    diffs = []
    for key in ("task", "zip"):
        if a[key] != b[key]:
            diffs.append(key)
    for table in ("base", "axes"):
        keys = sorted(set(a[table]) | set(b[table]))
        diffs += [f"{table}.{k}" for k in keys if a[table].get(k) != b[table].get(k)]
    return "differs in " + ", ".join(diffs) if diffs else "differs"

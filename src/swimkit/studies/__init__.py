"""Studies at scale: a study file (one task, fixed and swept options), a resumable Zarr store of
its results, and the executors that compute it (serial, local processes, Dask).

- :mod:`~swimkit.studies.spec`: the study file (``task``, ``[base]``, ``[axes]``, ``zip``);
- :mod:`~swimkit.studies.tasks`: the registry of tasks (commands with ``record(args)``);
- :mod:`~swimkit.studies.store`: the store (status mask, one region per point, export);
- :mod:`~swimkit.studies.executors`: where points are computed;
- :mod:`~swimkit.studies.runner`: compute what is missing.

The command line is ``swimkit study run|status|export`` (:mod:`swimkit.cli.study`); see
docs/studies.md.
"""

from .spec import StudySpec, load
from .store import StudyStore
from .tasks import TASKS, Task

__all__ = ["StudySpec", "StudyStore", "TASKS", "Task", "load"]

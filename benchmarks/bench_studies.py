"""Benchmark of ``swimkit study``: serial against local worker processes, and the dask overhead.

Run on its own: ``python benchmarks/bench_studies.py [--quick] [--workers 2]``. The study is the
issue's: the granular preset, the cable scheme, 26 G values in [0, 1.25] x 4 amplitudes
(30, 45, 60, 75 deg) = 104 points of ``swimkit simulate`` (the paper's robot and settings unless
``--quick``: 4 elements per link, 64 steps per cycle, 3 cycles, a 15 x 15 prediction grid).

Figures printed:

* serial wall time, ``processes`` wall time with ``--workers`` workers, and the speed-up (the
  issue expects >= 1.7 with 2 workers on an idle 2-core machine; other processes on the machine
  share its cores, so the figure is what this machine gave at the time);
* the same study on a local dask cluster of ``--workers`` processes, and its overhead per point
  against ``processes`` ((t_dask - t_processes) / points, s);
* the round trip of a no-op through dask.distributed (submit, run, gather), per task.

Each executor's store is compared value for value with the serial one (they must be identical).
The first point of each run computes alone (kernels loaded once), as ``study run`` does.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np


def study_table(quick: bool) -> dict:
    base = {"medium": "granular", "compliance": "cable"}
    if quick:
        base.update({"elements": 4, "steps-per-cycle": 64, "cycles": 3, "discard": 1, "prediction-grid": 15})
    return {"task": "simulate", "base": base,
            "axes": {"G": [round(g, 12) for g in np.linspace(0.0, 1.25, 26)], "amplitude": [30, 45, 60, 75]}}


def timed_run(spec, path: Path, executor: str, workers: int | None):
    from swimkit.studies import executors, runner
    from swimkit.studies.store import StudyStore

    store, _ = StudyStore.create(path, spec)
    t0 = time.perf_counter()
    with executors.make(executor, workers) as ex:
        report = runner.run(store, ex)
    elapsed = time.perf_counter() - t0
    assert report.failed == 0, report.failures
    return elapsed, store.to_dataset()


def _noop(x):
    return x


def dask_round_trip(n: int = 200) -> float:
    from distributed import Client, LocalCluster, as_completed

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        client.submit(_noop, -1, pure=False).result()
        t0 = time.perf_counter()
        futures = [client.submit(_noop, i, pure=False) for i in range(n)]
        for f in as_completed(futures):
            f.result()
        return (time.perf_counter() - t0) / n


def main() -> None:
    import xarray as xr

    from swimkit.studies.spec import from_table

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarse settings (elements 4, 64 steps, 3 cycles)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-dask", action="store_true")
    a = ap.parse_args()
    spec = from_table(study_table(a.quick), "bench study")
    print(f"study: {spec.size} points ({' x '.join(map(str, spec.shape))}), granular cable, "
          f"{'quick' if a.quick else 'paper'} settings; {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.2f} at start")
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        t_serial, ref = timed_run(spec, d / "serial.zarr", "serial", None)
        print(f"serial:               {t_serial:8.1f} s  ({t_serial / spec.size:.3f} s per point)")
        t_proc, ds = timed_run(spec, d / "proc.zarr", "processes", a.workers)
        xr.testing.assert_identical(ds, ref)
        print(f"processes x{a.workers}:         {t_proc:8.1f} s  speed-up {t_serial / t_proc:.2f}x "
              f"(identical values)")
        if not a.no_dask:
            t_dask, ds = timed_run(spec, d / "dask.zarr", "dask", a.workers)
            xr.testing.assert_identical(ds, ref)
            print(f"dask local x{a.workers}:        {t_dask:8.1f} s  speed-up {t_serial / t_dask:.2f}x; overhead "
                  f"against processes {(t_dask - t_proc) / spec.size * 1e3:+.0f} ms per point (identical values)")
            print(f"dask no-op round trip: {dask_round_trip() * 1e3:.2f} ms per task")
    print(f"load average at the end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()

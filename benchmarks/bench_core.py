"""Speed figures of the swimkit kernel. Run on its own: ``python benchmarks/bench_core.py``.

* a 101 x 101 shape grid with connection and height functions (viscous and granular, T head on,
  default element counts, every core): targets 0.1 s (viscous) and 0.5 s (granular, target 1 of
  the speed work) on a 2-core machine;
* one cycle of a prescribed circular gait (the paper's command: A = pi/3, T = 10 s), exact SE(2)
  displacement (128 Magnus steps), viscous and granular, target 20 ms;
* start-up (target 4, <= 1 s): ``python -c "import swimkit.cli; <one tiny compiled call>"`` in a
  fresh process (import plus loading the cached compiled code), best of 3, reported as is; and
  ``swimkit simulate --medium granular --amplitude 60 --compliance cable --G 0.5 --cycles 1
  --discard 0 --json`` in a fresh process minus its compute (the same command run again warm in
  one process).

Each in-process figure is the best of ``repeats`` runs (wall clock, ``time.perf_counter``), after
a first call that loads the compiled kernels. Other processes on the machine share its cores:
read the figures as upper bounds. The numba figure printed last is the floor every command that
runs compiled code pays: ``import numba`` and the first call of a one-line cached function.
"""

from __future__ import annotations

import contextlib
import io
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import swimkit as sk
from swimkit.mechanics.displacement import exact_motion
from swimkit.mechanics.fields import ShapeGrid, compute_field

#: seconds; "field granular" is target 1 and TARGET_STARTUP target 4 of the speed work
#: (benchmarks/bench_dynamics.py prints targets 2 and 3)
TARGETS = {"field viscous": 0.1, "field granular": 0.5, "cycle viscous": 0.02, "cycle granular": 0.02}
TARGET_STARTUP = 1.0

TINY_CALL = ("import swimkit.cli; import swimkit as sk; "
             "sk.balance(sk.Body.paper_robot(), sk.preset('granular'), [0.3, -0.2], [1.0, 0.5])")
SIMULATE = ["simulate", "--medium", "granular", "--amplitude", "60", "--compliance", "cable", "--G", "0.5",
            "--cycles", "1", "--discard", "0", "--json"]
NUMBA_FLOOR = ("import numpy as np\nfrom numba import njit\n\n\n@njit(cache=True)\ndef f(x):\n"
               "    return x[0] + 1.0\n\n\nf(np.zeros(2))\n")


def best_of(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def fresh_process(args: list[str], repeats: int = 3, cwd: str | None = None) -> float:
    """Best wall time of ``python args`` in a fresh process (stdout discarded)."""
    env = dict(os.environ)
    times = []
    for _ in range(repeats + 1):  # the first run may write caches; it is not counted
        t0 = time.perf_counter()
        subprocess.run([sys.executable, *args], check=True, stdout=subprocess.DEVNULL, env=env, cwd=cwd)
        times.append(time.perf_counter() - t0)
    return min(times[1:])


def simulate_compute(repeats: int = 3) -> float:
    """The compute of the simulate command: the command run warm in this process."""
    from swimkit import cli

    def run():
        with contextlib.redirect_stdout(io.StringIO()):
            cli.main(list(SIMULATE))

    run()
    return best_of(run, repeats)


def main() -> None:
    body = sk.Body.paper_robot()  # 3 links, T head, average frame, default elements (12 + 6)
    grid = ShapeGrid(101, np.pi / 2)
    gait = sk.CircleGait(np.pi / 3, 10.0)
    print(f"swimkit {sk.__version__}, numpy {np.__version__}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores; body: {body.n_elements} elements")
    results = {}
    for name in ("viscous", "granular"):
        medium = sk.preset(name)
        compute_field(body, medium, ShapeGrid(5, 0.5))  # loads the compiled kernels
        results[f"field {name}"] = best_of(lambda: compute_field(body, medium, grid), 3)
        exact_motion(body, medium, gait)
        results[f"cycle {name}"] = best_of(lambda: exact_motion(body, medium, gait), 5)
    startup = fresh_process(["-c", TINY_CALL])
    simulate_wall = fresh_process(["-m", "swimkit.cli", *SIMULATE])
    compute = simulate_compute()
    with tempfile.TemporaryDirectory() as tmp:
        Path(tmp, "floor.py").write_text(NUMBA_FLOOR)
        floor = fresh_process(["floor.py"], cwd=tmp)

    print(f"{'case':<16} {'time (s)':>10} {'target (s)':>11}  status")
    for key, value in results.items():
        status = "ok" if value <= TARGETS[key] else "OVER"
        print(f"{key:<16} {value:>10.4f} {TARGETS[key]:>11.3f}  {status}")
    print("\nstart-up (fresh process, best of 3)             time (s)  target (s)")
    print(f"  import swimkit.cli + one tiny compiled call   {startup:8.3f}  {TARGET_STARTUP:10.3f}  "
          f"{'ok' if startup <= TARGET_STARTUP else 'OVER'}")
    print(f"  swimkit simulate ... --json minus its compute {simulate_wall - compute:8.3f}  {TARGET_STARTUP:10.3f}  "
          f"{'ok' if simulate_wall - compute <= TARGET_STARTUP else 'OVER'}  "
          f"(wall {simulate_wall:.3f} s, compute {compute:.3f} s)")
    print(f"  floor: import numba + one cached one-line function  {floor:.3f}")


if __name__ == "__main__":
    main()

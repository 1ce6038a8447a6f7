"""Benchmark of the forward dynamics: the compiled kernels (and, on request, the generic driver).

Run on its own: ``python benchmarks/bench_dynamics.py [--generic]``. Cases (paper robot, preset
'granular', circle command A = 60 deg, T = 10 s, cable joints from ``CableJoints.for_command`` with
the joint limit at 75 deg):

* target 3: one unbatched compliant cycle (G = 0.5, 200 steps), <= 4 ms (the whole ``simulate``
  call: packing, the kernel, the outputs, the Trajectory);
* target 2: the sweep of 26 G values in [0, 1.25] x 7 cycles as one batch on every core,
  <= 2 ms per batch member and cycle (whole call / 26 / 7); also on one thread;
* the spool servos (the paper robot's actuators, docs/actuator.md): target 3's cycle with a servo
  on every cable, <= 1.25 x the ideal spools' (the spools' local solves must not cost more than a
  quarter of a step).

Compiled timings exclude the first call (loading the cached kernels or compiling them, printed
apart) and are the best of several runs; other processes on the machine share its cores.
``--generic`` also times one cycle of the generic numpy driver (slow). Targets 1 and 4 (the
granular field, start-up): benchmarks/bench_core.py.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

from swimkit.dynamics.forward import simulate
from swimkit.engine import SolverSettings
from swimkit.gaits.circle import CircleGait
from swimkit.geometry.body import Body
from swimkit.joints.cable import CableJoints
from swimkit.media.presets import preset

TARGET_CYCLE = 0.004  # s, target 3
TARGET_MEMBER_CYCLE = 0.002  # s per batch member and cycle, target 2
TARGET_SERVO_RATIO = 1.25  # spool servos / ideal spools, one cycle
G_SWEEP = np.linspace(0.0, 1.25, 26)
CYCLES = 7


def _best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generic", action="store_true", help="also time one cycle of the generic driver (slow)")
    args = parser.parse_args()
    body = Body.paper_robot()
    medium = preset("granular")
    command = CircleGait(amplitude=math.radians(60), period=10.0)
    limit = math.radians(75)
    one = CableJoints.for_command(command, 0.5, medium, 0.1, joint_limit=limit)
    sweep = CableJoints.for_command(command, G_SWEEP, medium, 0.1, joint_limit=limit)
    print(f"{os.cpu_count()} cores")

    t0 = time.perf_counter()
    simulate(body, medium, one, command, cycles=1)
    print(f"first call (load the cached kernels, or compile them): {time.perf_counter() - t0:8.2f} s")

    t_cycle = _best(lambda: simulate(body, medium, one, command, cycles=1), 20)
    print(f"target 3: one compliant cycle (G = 0.5, 200 steps)        {t_cycle * 1e3:7.2f} ms   target "
          f"{TARGET_CYCLE * 1e3:.1f} ms   {'ok' if t_cycle <= TARGET_CYCLE else 'OVER'}")

    simulate(body, medium, sweep, command, cycles=1)
    t_sweep = _best(lambda: simulate(body, medium, sweep, command, cycles=CYCLES), 3)
    per = t_sweep / G_SWEEP.size / CYCLES
    status = "ok" if per <= TARGET_MEMBER_CYCLE else "OVER"
    print(f"target 2: sweep 26 G x {CYCLES} cycles, every core               {t_sweep:7.3f} s  = {per * 1e3:.2f} ms "
          f"per member-cycle   target {TARGET_MEMBER_CYCLE * 1e3:.1f} ms   {status}")
    one_thread = SolverSettings(threads=1)
    t_serial = _best(lambda: simulate(body, medium, sweep, command, cycles=CYCLES, settings=one_thread), 2)
    print(f"          the same on one thread                          {t_serial:7.3f} s  = "
          f"{t_serial / G_SWEEP.size / CYCLES * 1e3:.2f} ms per member-cycle")
    progress = []
    t_prog = _best(lambda: simulate(body, medium, sweep, command, cycles=CYCLES,
                                    progress=lambda s, n: progress.append(s)), 2)
    print(f"          with a progress callback (50-step chunks)       {t_prog:7.3f} s")

    from swimkit.joints.servo import SpoolServo

    servo = CableJoints.for_command(command, 0.5, medium, 0.1, joint_limit=limit, servo=SpoolServo.xl430())
    simulate(body, medium, servo, command, cycles=1)
    # interleaved, so that the load of other processes falls on both alike
    pairs = [(_best(lambda: simulate(body, medium, one, command, cycles=1), 1),
              _best(lambda: simulate(body, medium, servo, command, cycles=1), 1)) for _ in range(30)]
    t_ideal, t_servo = min(p[0] for p in pairs), min(p[1] for p in pairs)
    ratio = t_servo / t_ideal
    print(f"spool servos: one compliant cycle (G = 0.5, 200 steps)    {t_servo * 1e3:7.2f} ms = x{ratio:.2f} the ideal "
          f"spools' ({t_ideal * 1e3:.2f} ms, interleaved)   target x{TARGET_SERVO_RATIO:.2f}   {'ok' if ratio <= TARGET_SERVO_RATIO else 'OVER'}")

    if args.generic:
        t0 = time.perf_counter()
        simulate(body, medium, one, command, cycles=1, engine="generic")
        t_gen = time.perf_counter() - t0
        print(f"generic driver, one cycle: {t_gen:.2f} s (x{t_gen / t_cycle:.0f} the compiled one)")


if __name__ == "__main__":
    main()

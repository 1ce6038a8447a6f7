"""Cost of an obstacle cycle against a free cycle (target: at most 3x).

The circular command at G = 0 on the paper's row (granular preset), 8 trials batched: the same runs
with and without the pillars, timed over the cycles in contact (after a first compiling run).
Prints both per-cycle costs and their ratio."""

import time

import numpy as np

from swimkit.runs import obstacles as ob
from swimkit.dynamics.forward import simulate
from swimkit.gaits.shifted import PhaseShifted


def main():
    cfg = ob.ObstacleConfig(G=0.0)
    body, medium, layout = cfg.build()
    n, cycles = 8, 24
    cmds = [PhaseShifted(cfg.command, p) for p in np.linspace(0, 2 * np.pi, n, endpoint=False)]
    pose0 = np.column_stack([np.zeros(n), np.linspace(-0.08, 0.08, n), np.zeros(n)])
    contact = cfg.contact(layout, medium)
    kw = dict(cycles=cycles, steps_per_cycle=cfg.steps_per_cycle, pose0=pose0)
    simulate(body, medium, cfg.joints(medium, body, n), cmds, terms=[contact], **kw)  # compile
    t0 = time.perf_counter()
    free = simulate(body, medium, cfg.joints(medium, body, n), cmds, **kw)
    t_free = time.perf_counter() - t0
    t0 = time.perf_counter()
    obst = simulate(body, medium, cfg.joints(medium, body, n), cmds, terms=[contact], **kw)
    t_obst = time.perf_counter() - t0
    c = contact.contacts(body, obst.pose.reshape(-1, 3), obst.alpha.reshape(-1, 2))
    frac = float(np.mean(np.min(c["gap"], axis=(1, 2)) < 0.0))
    per_free = t_free / (n * cycles) * 1e3
    per_obst = t_obst / (n * cycles) * 1e3
    print(f"free cycle      {per_free:.2f} ms per trial-cycle")
    print(f"obstacle cycle  {per_obst:.2f} ms per trial-cycle ({100 * frac:.0f}% of the states in contact)")
    print(f"ratio           {per_obst / per_free:.2f}   (target <= 3)")


if __name__ == "__main__":
    main()

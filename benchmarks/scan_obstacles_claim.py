"""Where does "G = 1 traverses more often than G = 0 with the optimised command" hold?

Usage: python benchmarks/scan_obstacles_claim.py OPT_DIR [N]
OPT_DIR holds G0/command.csv and G1/command.csv written by
`swimkit optimize --medium granular --G <value> --out OPT_DIR/G<value>`.
One parameter at a time from the default (paper row: pillar diameter 0.05 m, spacing 0.17 m,
torque limit 1.4 N m, friction 0.3; joint stops at 75 deg), N x N trials per cell (default 4),
seeded (seed 0), auto window (twice the free crossing time). The pillar-size scan keeps the
opening (spacing - diameter = 0.12 m) fixed. Prints one JSON line per (parameter, value, G).
"""

import json
import sys
import time
from pathlib import Path

import numpy as np

from swimkit.analysis import obstacles as ob
from swimkit.errors import ConvergenceError

SCAN = [("default", None, {}),
        *[("gap_m", s - 0.05, {"spacing": s}) for s in (0.13, 0.145, 0.21)],
        *[("pillar_diameter_m", d, {"pillar_diameter": d, "spacing": d + 0.12}) for d in (0.025, 0.10, 0.15)],
        *[("torque_limit_n_m", t, {"torque_limit": t}) for t in (0.5, 0.8, 3.0, None)],
        *[("friction", m, {"friction": m}) for m in (0.0, 0.6, 1.0)]]


def main():
    opt_dir = Path(sys.argv[1])
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 4
    cmds = {G: (ob.read_command_csv(opt_dir / f"G{G:g}" / "command.csv"),
                ob.read_command_target(opt_dir / f"G{G:g}" / "command.csv")) for G in (0.0, 1.0)}
    for name, value, kw in SCAN:
        for G in (0.0, 1.0):
            cfg = ob.ObstacleConfig(G=G, command=cmds[G][0], cable_reference=cmds[G][1], window_cycles=None, **kw)
            t0 = time.perf_counter()
            try:
                res = ob.run_trials(cfg, n)
            except ConvergenceError as exc:  # every trial of the cell failed
                print(json.dumps({"parameter": name, "value": value, "G": G, "n": 0, "failed": n * n,
                                  "error": str(exc)[:200], "elapsed_s": time.perf_counter() - t0}), flush=True)
                continue
            runs = res.runs
            out = {"parameter": name, "value": value, "G": G, "n": len(runs), "failed": len(res.failures),
                   "traversal_probability": res.traversal_probability,
                   "stderr": res.traversal_probability_stderr, "jam_probability": res.jam_probability,
                   "escape_probability": float(np.mean([r.outcome == "escaped" for r in runs])),
                   "saturated_fraction": float(np.mean([r.saturated for r in runs])),
                   "mean_progress_bl": float(np.mean([r.forward_progress_bl for r in runs])),
                   "free_bl_per_cycle": runs[0].free_displacement_per_cycle_bl,
                   "cycles": res.config.cycles, "elapsed_s": time.perf_counter() - t0}
            print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()

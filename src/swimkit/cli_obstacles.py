"""``swimkit obstacles``: a compliant swimmer among rigid pillars (one run or a grid of trials).

``add_arguments(parser)`` and ``run(args) -> int`` (the CLI's registration calls them).
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path

from .errors import InputError

OUT_FILES = ("trajectory.nc", "pillars.csv", "obstacles.png")


def add_arguments(p: argparse.ArgumentParser) -> None:
    from . import cli

    cli._add_swimmer_options(p)
    p.set_defaults(medium="granular")
    g = p.add_argument_group("command and compliance (the cable scheme)")
    g.add_argument("--gait", choices=("circle",), default="circle", help="commanded gait (default circle)")
    g.add_argument("--amplitude", type=cli._angle(120.0), default=60.0, metavar="DEG",
                   help="circle amplitude, deg (default 60)")
    g.add_argument("--period", type=cli._positive("s"), default=10.0, metavar="S", help="period, s (default 10)")
    g.add_argument("--command", default=None, metavar="FILE.csv", dest="command_file",
                   help="the command.csv of `swimkit optimize --out` instead of --gait (path)")
    g.add_argument("--G", type=cli._nonnegative(""), default=1.0, metavar="G", help="compliance G, dimensionless (default 1)")
    g.add_argument("--k-skin", type=cli._nonnegative("N m/rad"), default=None, metavar="NM_PER_RAD",
                   help="skin stiffness, N m/rad (default: the cable scheme's)")
    g.add_argument("--k-cable", type=cli._positive("N m/rad"), default=None, metavar="NM_PER_RAD",
                   help="cable stiffness, N m/rad (default: the cable scheme's)")
    g.add_argument("--slack-ratio", type=cli._slack_ratio, default=1.5, metavar="C",
                   help="cable slack ratio l0/r, dimensionless (default 1.5)")
    g.add_argument("--steps-per-cycle", type=cli._int_at_least(16, 100000), default=200, metavar="N",
                   help="time steps per cycle, count (default 200)")
    g.add_argument("--torque-limit", type=cli._nonnegative("N m"), default=1.4, metavar="NM",
                   help="actuator stall torque, N m (default 1.4; 0: no limit)")
    g = p.add_argument_group("pillars and contact")
    g.add_argument("--layout", default="paper-row", metavar="paper-row|square|hex|random|FILE.csv",
                   help="pillar layout (default paper-row) or a CSV x_m,y_m,radius_m (name or path)")
    g.add_argument("--pillar-diameter", type=cli._positive("m"), default=0.05, metavar="M",
                   help="pillar diameter, m (default 0.05)")
    g.add_argument("--spacing", type=cli._positive("m"), default=0.17, metavar="M",
                   help="pillar centre spacing, m (default 0.17)")
    g.add_argument("--offset", type=cli._finite, default=0.0, metavar="M", help="lateral start offset, m")
    g.add_argument("--phase", type=cli._finite, default=0.0, metavar="DEG", help="gait phase at the start, deg")
    g.add_argument("--trials", type=cli._int_at_least(1, 100), default=None, metavar="N",
                   help="an N x N seeded grid of offset x phase (count)")
    g.add_argument("--seed", type=cli._int_at_least(0), default=0, metavar="N",
                   help="seed of the trial grid and of a random layout (count, default 0)")
    g.add_argument("--cycles", type=cli._int_at_least(1, 10000), default=None, metavar="N",
                   help="cycles to simulate, count (default: enough to reach the pillars, plus the window)")
    g.add_argument("--window-cycles", type=cli._int_at_least(1, 10000), default=10, metavar="N",
                   help="cycles after entry within which the body must cross, count (default 10)")
    g.add_argument("--auto-window", action="store_true",
                   help="window = twice the cycles the free speed needs to pass the layout")
    g.add_argument("--contact-stiffness", type=cli._positive("N/m"), default=1e4, metavar="N_PER_M",
                   help="contact stiffness k, N/m (default 1e4)")
    g.add_argument("--friction", type=cli._nonnegative(""), default=0.3, metavar="MU",
                   help="Coulomb friction coefficient, dimensionless (default 0.3)")
    p.add_argument("--json", action="store_true", help="print one JSON object (keys documented in README)")
    p.add_argument("--out", default=None, metavar="DIR", help="write trajectory.nc, pillars.csv, obstacles.png here (path; created if missing)")
    p.add_argument("--animate", default=None, metavar="FILE.gif", help="write a GIF of the (first) run (path)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _atomic(path: Path, write) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=path.suffix)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def config_from_args(args):
    from .analysis import obstacles as ob
    from .environment.pillars import LAYOUTS, read_csv
    from .gaits.circle import CircleGait

    if args.command_file is not None:
        command = ob.read_command_csv(args.command_file)
    else:
        command = CircleGait(math.radians(args.amplitude), args.period)
    layout = args.layout if args.layout in LAYOUTS else read_csv(args.layout)
    return ob.ObstacleConfig(
        swimmer=__import__("swimkit.cli", fromlist=["_swimmer"])._swimmer(args), command=command, G=args.G,
        layout=layout, pillar_diameter=args.pillar_diameter, spacing=args.spacing, seed=args.seed,
        cycles=args.cycles, steps_per_cycle=args.steps_per_cycle,
        torque_limit=args.torque_limit if args.torque_limit > 0 else None, stiffness=args.contact_stiffness,
        friction=args.friction, k_skin=args.k_skin, k_cable=args.k_cable, slack_ratio=args.slack_ratio,
        window_cycles=None if args.auto_window else args.window_cycles)


def run(args) -> int:
    from . import cli
    from .analysis import obstacles as ob
    from .provenance import to_json

    out = Path(args.out) if args.out else None
    gif = Path(args.animate) if args.animate else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        cli._refuse_overwrite([out / f for f in OUT_FILES], args.force)
    if gif is not None:
        cli._check_parent(gif, "--animate")
        if gif.suffix.lower() != ".gif":
            raise InputError(f"--animate must end in .gif, got {gif.name!r}")
        cli._refuse_overwrite([gif], args.force)
    config = config_from_args(args)
    with cli._StepBar(cli._show_progress(args), 1, "obstacles") as bar:
        if args.trials:
            result = ob.run_trials(config, args.trials, progress=bar)
        else:
            result = ob.run(config, (args.offset,), (args.phase,), progress=bar)
    files = []
    if out is not None:
        from .plotting._figure import close
        from .plotting.obstacles import plot_obstacle_run

        _atomic(out / "trajectory.nc", result.trajectory.to_netcdf)
        _atomic(out / "pillars.csv", result.layout.to_csv)
        ax = plot_obstacle_run(result.trajectory, result.layout, title=(
            f"{config.swimmer.medium}, G = {config.G:g}: {result.runs[0].outcome} (first run; world frame)"))
        _atomic(out / "obstacles.png", lambda p: ax.figure.savefig(p, dpi=130, format="png"))
        close(ax.figure)
        files += [str(out / f) for f in OUT_FILES]
    if gif is not None:
        from .plotting.obstacles import animate_obstacle_run

        with cli._StepBar(cli._show_progress(args), 120, "animation") as bar:
            _atomic(gif, lambda p: animate_obstacle_run(result.trajectory, result.layout, p, progress=bar))
        files.append(str(gif))
    d = result.to_dict()
    d["files"] = files
    if args.json:
        print(to_json(d, stamp=True))
    else:
        r = result.runs[0]
        line = (f"{r.outcome} (saturated: {r.saturated}); progress {r.forward_progress_bl:.3f} BL, "
                f"{r.displacement_per_cycle_bl:.4f} BL/cycle (free {r.free_displacement_per_cycle_bl:.4f}); "
                f"peak contact force {r.peak_contact_force_n:.2f} N, max penetration {1e3 * r.max_penetration_m:.2f} mm")
        print(line)
        if len(result.runs) > 1:
            print(f"traversal probability {result.traversal_probability:.3f} +- "
                  f"{result.traversal_probability_stderr:.3f}, jam probability {result.jam_probability:.3f} "
                  f"over {len(result.runs)} trials")
        for f in files:
            print(f"wrote {f}")
        print(f"({result.elapsed_s:.1f} s)")
    return 0

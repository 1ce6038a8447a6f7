"""``swimkit analyze``: tracked trials (Motive CSV, C3D, plain CSV) -> shapes and displacement per cycle.

``add_arguments(parser)`` and ``run(args) -> int`` (the lead moves this module into the CLI
package). The ``--json`` keys are a contract documented in README.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .errors import InputError

OUT_FILES = ("tracking.nc", "summary.json", "shape.png")


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not v > 0 or v == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return v


def _nonnegative(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0 <= v < float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return v


def _count(low: int):
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if v < low:
            raise argparse.ArgumentTypeError(f"must be an integer >= {low}, got {text!r}")
        return v
    parse.__name__ = "integer"
    return parse


def G_list(text: str) -> tuple[float, ...]:
    """``0,0.5,1`` -> (0.0, 0.5, 1.0), each >= 0."""
    out = []
    for part in text.split(","):
        out.append(_nonnegative(part.strip()))
    return tuple(out)


G_list.__name__ = "G list"


def add_trial_options(p: argparse.ArgumentParser, model_options: bool = True) -> None:
    """The options that say how to read and cut trials (shared with ``calibrate``, which takes
    the period, cycles, discard, frame and link length from its model options:
    ``model_options=False``)."""
    g = p.add_argument_group("trials")
    g.add_argument("trials", nargs="+", metavar="TRIAL", help="tracked trial files (Motive CSV, C3D or plain CSV)")
    g.add_argument("--format", choices=("auto", "motive", "c3d", "csv"), default="auto", dest="file_format",
                   help="file format (default auto: .c3d is C3D, a CSV with a Motive header is Motive, else plain)")
    g.add_argument("--markers", default=None, metavar="HEAD,J1,J2,TAIL",
                   help="labels of the head-tip, joint-1, joint-2 and tail-tip markers, Asset:marker or the "
                        "marker part, dimensionless names (default head,j1,j2,tail)")
    g.add_argument("--vertical-axis", choices=("x", "y", "z"), default=None,
                   help="the lab's vertical axis (default: the swimming plane is fitted by SVD and oriented "
                        "by the file's up axis: Y for Motive)")
    g.add_argument("--max-gap", type=_positive, default=0.1, metavar="S",
                   help="longest occlusion filled (PCHIP on angles and pose), s (default 0.1); a cycle with "
                        "a longer gap is invalid")
    g.add_argument("--start", type=_nonnegative, default=None, metavar="S",
                   help="time in the file at which the first command cycle starts, s (default: the first sample)")
    if not model_options:
        return
    g.add_argument("--period", type=_positive, default=None, metavar="S",
                   help="command period in s: cycles from the command clock (default: from the phase of "
                        "the shape loop)")
    g.add_argument("--cycles", type=_count(1), default=None, metavar="N",
                   help="cycles the trial ran, a count; the first N full cycles are analysed (default: all full cycles)")
    g.add_argument("--discard", type=_count(0), default=2, metavar="N",
                   help="initial cycles dropped as transient, a count (default 2, the paper's: last 5 of 7 kept)")
    g.add_argument("--frame", choices=("average", "middle"), default="average",
                   help="body frame of the pose, the simulator's (default average)")
    g.add_argument("--link-length", type=_positive, default=None, metavar="M",
                   help="link length in m (default: the median marker spacing; BL = 3 x this)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_trial_options(p)
    p.add_argument("--G", type=G_list, default=None, metavar="G[,G...]",
                   help="compliance G of the trials, dimensionless: one value, or one per trial (for the figures with "
                        "--model; trials with equal G are grouped)")
    p.add_argument("--model", default=None, metavar="SWEEP.nc",
                   help="a compliance study written by 'swimkit sweep' (its sweep.nc) to draw the measured "
                        "loops and displacements over (path; needs --G)")
    p.add_argument("--json", action="store_true", help="print one JSON object (keys documented in README)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="write tracking.nc, summary.json and shape.png (and velo.png with --model) here "
                        "(path; created if missing)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress lines")


def options_from(args):
    from .analysis.tracking import TrackingOptions

    return TrackingOptions(period=args.period, start=args.start, cycles=args.cycles, discard=args.discard,
                           frame=args.frame, link_length=args.link_length, vertical_axis=args.vertical_axis,
                           max_gap=args.max_gap)


def read_trials(args) -> list:
    from .io import parse_marker_names, read_trial

    markers = parse_marker_names(args.markers)
    return [read_trial(path, args.file_format, markers) for path in args.trials]


def per_trial_G(args, n: int) -> tuple | None:
    if args.G is None:
        return None
    if len(args.G) == 1:
        return args.G * n
    if len(args.G) != n:
        raise InputError(f"--G: give one value or one per trial ({n}), got {len(args.G)}")
    return args.G


def _atomic_write_text(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text)
    tmp.replace(path)


def run(args) -> int:
    from .analysis.tracking import analyse
    from .provenance import to_json

    options = options_from(args)
    out = Path(args.out) if args.out else None
    if out is not None:
        if out.exists() and not out.is_dir():
            raise InputError(f"--out {out} exists and is not a directory")
        files = [out / f for f in OUT_FILES] + ([out / "velo.png"] if args.model else [])
        existing = [str(f) for f in files if f.exists()]
        if existing and not args.force:
            raise InputError(f"{existing[0]} exists; use --force to overwrite")
    if args.model and args.G is None:
        raise InputError("--model needs --G (the compliance of the trials)")
    trials = read_trials(args)
    G = per_trial_G(args, len(trials))
    result = analyse(trials, options)
    record = result.summary()
    if G is not None:
        groups = sorted(set(G))
        record["G"] = list(G)
        if len(groups) > 1:  # one gait per G: the summary of each group
            record["by_G"] = [{"G": g, **{k: v for k, v in analyse([t for t, gg in zip(trials, G) if gg == g],
                                                                       options).summary().items()
                                          if k not in ("trials", "parameters", "provenance")}} for g in groups]
    written = []
    if out is not None:
        import matplotlib
        matplotlib.use("Agg")
        from .plotting.tracking import save_measured_displacement_vs_G, save_measured_loops

        out.mkdir(parents=True, exist_ok=True)
        tmp = out / "tracking.nc.part"
        result.to_netcdf(tmp)
        tmp.replace(out / "tracking.nc")
        _atomic_write_text(out / "summary.json", to_json(record))
        written += [out / "tracking.nc", out / "summary.json"]
        model = None
        row = 0
        if args.model:
            from .experiments.compliance import CompliantRunResult

            model = CompliantRunResult.from_netcdf(args.model)
            import numpy as np
            row = int(np.argmin(np.abs(model.G - G[0])))
        names = [Path(t).name for t in args.trials]
        title = ("tracked: " + ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")
                 + (f"; G = {G[0]:g}" if G is not None and len(set(G)) == 1 else ""))
        save_measured_loops(result, out / "shape.png", simulated=None if model is None else model.trajectory,
                            row=row, title=title)
        written.append(out / "shape.png")
        if model is not None:
            groups = sorted(set(G))
            res_g = [analyse([t for t, gg in zip(trials, G) if gg == g], options) for g in groups]
            save_measured_displacement_vs_G(groups, res_g, out / "velo.png", model=model, title="measured vs model")
            written.append(out / "velo.png")
        record["written"] = [str(p) for p in written]
    if args.json:
        print(to_json(record, stamp=True))
    else:
        print(format_summary(record))
        if written:
            print("wrote " + ", ".join(str(p) for p in written))
    return 0


def format_summary(record: dict) -> str:
    """A few lines for the terminal."""
    lines = [f"{len(record['trials'])} trial(s), body frame {record['frame']}, BL = "
             f"{100 * record['body_length_m']:.2f} cm",
             f"  displacement per cycle: {record['displacement_per_cycle_bl']:.4f} +- "
             f"{record['displacement_per_cycle_std_bl']:.4f} BL (std over {record['std_over']})",
             f"  translation per cycle:  {record['translation_per_cycle_bl']:.4f} BL; rotation per cycle "
             f"{record['rotation_per_cycle_rad']:+.4f} rad",
             "  emergent amplitude:     " + ", ".join(f"{a:.1f}" for a in record["emergent_amplitude_deg"]) + " deg"]
    for tr in record["trials"]:
        ncyc = len(tr["cycles"])
        lines.append(f"  {tr['file']}: {tr['displacement_per_cycle_bl']:.4f} BL/cycle over cycles "
                     f"{tr['valid_cycles']} of {ncyc}; {tr['gaps_filled']} gap(s) filled"
                     + (f"; {len(tr['label_fixes'])} relabelling(s)" if tr["label_fixes"] else ""))
        for c in tr["cycles"]:
            if "invalid_reason" in c and c["kept"]:
                lines.append(f"    cycle {c['index']} invalid: {c['invalid_reason']}")
    return "\n".join(lines)


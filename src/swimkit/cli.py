"""The ``swimkit`` command: thin — parse, call :mod:`swimkit.experiments`, write files.

Angles are in degrees at the command line (radians inside the library); lengths in m; the
viscous drag coefficient in N s/m^2; displacements are reported in body lengths (BL).

Exit codes: 0 success; 2 a user's mistake (bad option value, :class:`~swimkit.errors.InputError`,
an output file that exists without ``--force``), reported as one line on stderr; 1 a numerical
failure (:class:`~swimkit.errors.SwimkitError`), also one line.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from ._version import __version__
from .errors import InputError, SwimkitError

EXIT_USAGE = 2
EXIT_FAILURE = 1


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit code 2."""

    def error(self, message: str):  # noqa: D401
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


# ---- option value types (their messages name the unit; argparse adds the option name) -------

def _finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


def _number_from(low: float, strict: bool, unit: str, name: str):
    """An argparse type: a finite number > low (strict) or >= low."""
    def parse(text: str) -> float:
        v = _finite(text)
        if v < low or (strict and v == low):
            raise argparse.ArgumentTypeError(f"must be {'>' if strict else '>='} {low:g}"
                                             f"{' ' + unit if unit else ''}, got {text!r}")
        return v
    parse.__name__ = name
    return parse


def _positive(unit: str):
    return _number_from(0.0, True, unit, "positive number")


def _angle(high: float):
    def parse(text: str) -> float:
        v = _finite(text)
        if not 0 < v <= high:
            raise argparse.ArgumentTypeError(f"must be in (0, {high:g}] deg, got {text!r}")
        return v
    parse.__name__ = "angle"
    return parse


def _int_at_least(low: int, high: int | None = None):
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if v < low or (high is not None and v > high):
            rng = f">= {low}" if high is None else f"in [{low}, {high}]"
            raise argparse.ArgumentTypeError(f"must be an integer {rng}, got {text!r}")
        return v
    parse.__name__ = "integer"
    return parse


def _nonnegative(unit: str):
    return _number_from(0.0, False, unit, "non-negative number")


def _slack_ratio(text: str) -> float:
    v = _finite(text)
    if v <= 1:
        raise argparse.ArgumentTypeError(f"must be > 1 (no slack otherwise), got {text!r}")
    return v


#: Most G values one sweep may have (a batched computation of this many rows).
MAX_SWEEP_VALUES = 1000


def parse_G_range(text: str) -> tuple[float, ...]:
    """``START:STOP:STEP`` -> the G values ``START, START + STEP, ...`` up to and including STOP
    (within 1e-9); all >= 0, STEP > 0, STOP >= START."""
    parts = text.split(":")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected START:STOP:STEP (e.g. 0:1.25:0.25), got {text!r}")
    try:
        start, stop, step = (float(x) for x in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START:STOP:STEP of numbers (e.g. 0:1.25:0.25), got {text!r}") from None
    if not all(math.isfinite(v) for v in (start, stop, step)):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got {text!r}")
    if start < 0 or stop < 0:
        raise argparse.ArgumentTypeError(f"G must be >= 0 (dimensionless), got {text!r}")
    if step <= 0:
        raise argparse.ArgumentTypeError(f"STEP must be > 0, got {text!r}")
    if stop < start:
        raise argparse.ArgumentTypeError(f"STOP must be >= START, got {text!r}")
    n = int(math.floor((stop - start + 1e-9) / step)) + 1
    if n > MAX_SWEEP_VALUES:
        raise argparse.ArgumentTypeError(f"at most {MAX_SWEEP_VALUES} values, {text!r} gives {n}")
    return tuple(round(start + k * step, 12) for k in range(n))


parse_G_range.__name__ = "G range"


# ---- parser ---------------------------------------------------------------------------------

def _add_swimmer_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("medium and body")
    g.add_argument("--medium", choices=("viscous", "granular"), default="viscous",
                   help="RFT medium: viscous (slender-body drag) or granular (the paper's 6 mm plastic "
                        "spheres preset) (default: viscous)")
    g.add_argument("--drag-ratio", type=_positive(""), default=None, metavar="R",
                   help="viscous only: c_perp / c_par, dimensionless (default 2, the slender-body limit; "
                        "1 = isotropic, no net motion)")
    g.add_argument("--drag-coefficient", type=_positive("N s/m^2"), default=None, metavar="C",
                   help="viscous only: tangential drag coefficient c_par in N s/m^2 (default 1; kinematics "
                        "do not depend on it)")
    g.add_argument("--head", action=argparse.BooleanOptionalAction, default=True,
                   help="T-shaped head element of length = diameter (0.075 m) on link 1 (default: on, "
                        "the paper's robot)")
    g.add_argument("--frame", choices=("average", "middle"), default="average",
                   help="body frame: 'average' (the paper's weighted average of link positions and "
                        "angles) or 'middle' (middle link) (default: average)")
    g.add_argument("--link-length", type=_positive("m"), default=0.10, metavar="M",
                   help="length of each of the 3 links in m (default 0.10; body length BL = 3 x this)")
    g.add_argument("--elements", type=_int_at_least(1, 10000), default=12, metavar="N",
                   help="RFT elements per link, a count (default 12)")


def _add_compliance_options(p: argparse.ArgumentParser, sweep: bool) -> None:
    g = p.add_argument_group("compliant joints" + (" (the cable scheme)" if sweep else ""))
    cab = "" if sweep else "cable only: "
    com = "" if sweep else "compliant only: "
    if not sweep:
        g.add_argument("--compliance", choices=("rigid", "spring", "cable"), default="rigid",
                       help="joint model: rigid (the shape is the command; the default), spring (linear "
                            "series spring, --stiffness) or cable (the paper's cable scheme, --G)")
        g.add_argument("--stiffness", type=_positive("N m/rad"), default=None, metavar="NM_PER_RAD",
                       help="spring only: series spring stiffness in N m/rad (default 2 tau_ref, the "
                            "medium's torque scale (C_S + C_F) L^2 for granular media, at the command's peak "
                            "speed)")
        g.add_argument("--G", type=_nonnegative(""), default=None, metavar="G",
                       help="cable only: generalized compliance, dimensionless, >= 0 (default 0.5; 0 rigid, "
                            "0.5 directionally, 1 bidirectionally compliant)")
    g.add_argument("--k-skin", type=_nonnegative("N m/rad"), default=None, metavar="NM_PER_RAD",
                   help=f"{cab}skin stiffness in N m/rad (default 0.05 tau_ref)")
    g.add_argument("--k-cable", type=_positive("N m/rad"), default=None, metavar="NM_PER_RAD",
                   help=f"{cab}stiffness of a taut cable in N m/rad (default 50 tau_ref)")
    g.add_argument("--slack-ratio", type=_slack_ratio, default=None, metavar="C",
                   help=f"{cab}slack ratio l0/r, dimensionless, > 1 (default 1.5)")
    g.add_argument("--joint-limit", type=_angle(179.0), default=None, metavar="DEG",
                   help=f"{cab}hard joint stops at +-DEG degrees, the robot's range (default 75, the paper's)")
    g.add_argument("--no-joint-limit", action="store_true",
                   help=f"{cab}no joint stops (the joints may rotate past the robot's range)")
    g.add_argument("--steps-per-cycle", type=_int_at_least(16, 100000), default=None, metavar="N",
                   help=f"{com}implicit time steps per cycle, a count (default 200)")
    g.add_argument("--discard", type=_int_at_least(0), default=None, metavar="N",
                   help=f"{com}initial cycles dropped as transient, a count (default 2)")
    g.add_argument("--grid", type=_int_at_least(5, 401), default=None, metavar="N",
                   help=f"{com}points per axis of the connection field behind the height-function "
                        "predictions, a count (default 41)")
    if not sweep:
        g.add_argument("--commands-out", default=None, metavar="FILE.csv",
                       help="cable only: write the robot's commanded cable lengths (mm) and spool motor angles "
                            "(deg, 9.5 mm spools) over one cycle to this CSV (path)")


def _add_preset_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", default=None, metavar="FILE.toml",
                   help="a fitted model from swimkit calibrate or drag (path): its granular coefficients (with "
                        "--medium granular) and joint stiffnesses, slack ratio and joint limit, unless given here")


def _add_trial_out_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("synthetic tracked trial (a dry run of the lab pipeline)")
    g.add_argument("--trial-out", default=None, metavar="FILE",
                   help="write the run as a motion-capture trial: markers at the head tip, joints and tail tip "
                        "(path; .csv or .c3d)")
    g.add_argument("--trial-format", choices=("motive", "c3d", "csv"), default=None,
                   help="format of --trial-out (default: c3d for a .c3d file, else motive); Motive files are Y "
                        "up in mm, C3D and plain CSV Z up")
    g.add_argument("--noise-mm", type=_nonnegative("mm"), default=0.0, metavar="MM",
                   help="Gaussian noise on every marker coordinate in mm (default 0)")
    g.add_argument("--dropouts", type=_int_at_least(0, 100000), default=0, metavar="N",
                   help="number of occlusions of one marker each, up to 0.08 s long, a count (default 0)")
    g.add_argument("--seed", type=_int_at_least(0), default=0, metavar="N",
                   help="random seed of the noise and dropouts, a count (default 0)")
    g.add_argument("--frame-rate", type=_positive("Hz"), default=120.0, metavar="HZ",
                   help="camera frame rate in frames per s, Hz (default 120, the paper's)")


def _trial_out(args) -> tuple[Path, str] | None:
    """Check --trial-out before the run: its directory, format and overwrite."""
    if args.trial_out is None:
        for dest, flag, default in (("trial_format", "--trial-format", None), ("noise_mm", "--noise-mm", 0.0),
                                    ("dropouts", "--dropouts", 0), ("seed", "--seed", 0),
                                    ("frame_rate", "--frame-rate", 120.0)):
            if getattr(args, dest) != default:
                raise InputError(f"{flag} applies only with --trial-out")
        return None
    path = Path(args.trial_out)
    _check_parent(path, "--trial-out")
    fmt = args.trial_format or ("c3d" if path.suffix.lower() == ".c3d" else "motive")
    want = ".c3d" if fmt == "c3d" else ".csv"
    if path.suffix.lower() != want:
        raise InputError(f"--trial-out for --trial-format {fmt} must end in {want}, got {path.name!r}")
    _refuse_overwrite([path], args.force)
    return path, fmt


def _write_trial_out(args, trajectory, target) -> dict:
    from .analysis.synthetic import FORMAT_VERTICAL, synthetic_trial
    from .io import write_trial

    path, fmt = target
    trial = synthetic_trial(trajectory, row=0, frame_rate=args.frame_rate, noise_mm=args.noise_mm,
                            dropouts=args.dropouts, seed=args.seed, vertical=FORMAT_VERTICAL[fmt], file_format=fmt)
    write_trial(trial, path, fmt, force=True)
    return {"file": str(path), "format": fmt, "frames": trial.n_frames, "frame_rate_hz": args.frame_rate,
            "noise_mm": args.noise_mm, "dropouts": args.dropouts, "seed": args.seed,
            "vertical_axis": FORMAT_VERTICAL[fmt]}


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="swimkit", description="Geometric mechanics and resistive force theory for the "
                     "compliant three-link swimmer (angles in degrees, lengths in m, displacements in "
                     "body lengths BL).")
    parser.add_argument("--version", action="version", version=f"swimkit {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    p = sub.add_parser("field", help="connection and height functions on a shape grid (netCDF + figure)",
                       description="Compute the local connection A (xi = A alpha_dot) and the height "
                       "functions on a square shape grid; write them as netCDF and optionally a Fig. 3 "
                       "style figure.")
    _add_swimmer_options(p)
    p.add_argument("--grid", type=_int_at_least(3, 2001), default=None, metavar="N",
                   help="grid points per joint axis, a count (default 101 viscous, 61 granular)")
    p.add_argument("--range", type=_angle(179.0), default=90.0, metavar="DEG", dest="range_deg",
                   help="half-width of the square shape grid in degrees (default 90)")
    p.add_argument("--out", required=True, metavar="FILE.nc", help="netCDF output file (path)")
    p.add_argument("--plot", default=None, metavar="FILE.png", help="also write the figure here (path; "
                   "png, pdf or svg)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")

    p = sub.add_parser("simulate", help="displacement per cycle of a commanded gait, rigid or compliant joints",
                       description="Displacement per cycle of a commanded gait. Rigid joints (default): exact "
                       "SE(2) integration of the prescribed shape and the first-order predictions side by side. "
                       "--compliance spring|cable: forward dynamics of the compliant body (the emergent gait), "
                       "displacement per kept cycle and the height-function prediction of the emergent loop.")
    _add_swimmer_options(p)
    p.add_argument("--gait", choices=("circle",), default="circle",
                   help="gait family; circle: alpha1 = A cos(2 pi t/T), alpha2 = A sin(2 pi t/T)")
    p.add_argument("--amplitude", type=_angle(120.0), required=True, metavar="DEG",
                   help="gait amplitude A in degrees (paper: 60)")
    p.add_argument("--period", type=_positive("s"), default=10.0, metavar="S",
                   help="gait period T in s (default 10, the paper's 0.1 Hz)")
    p.add_argument("--cycles", type=_int_at_least(1, 10**6), default=None, metavar="N",
                   help="number of cycles, a count (default: 1 for rigid joints, where it only sets the total "
                        "displacement; 7 for compliant joints, the paper's trials)")
    p.add_argument("--area-method", choices=("auto", "pointwise", "grid"), default="auto",
                   help="rigid only: how area integrals are computed: pointwise, or from a 31 x 31 field on a "
                        "grid covering the gait; auto = pointwise for viscous, grid for granular")
    _add_compliance_options(p, sweep=False)
    _add_trial_out_options(p)
    _add_preset_option(p)
    p.add_argument("--json", action="store_true", help="print one JSON object (keys documented in README)")
    p.add_argument("--force", action="store_true", help="overwrite an existing --commands-out or --trial-out file")
    p.add_argument("--quiet", action="store_true", help="no progress bar")

    p = sub.add_parser("sweep", help="compliance sweep: displacement per cycle against G (cable scheme)",
                       description="Simulate the commanded circle through the cable scheme at every G of a range "
                       "(one batched computation); write DIR/sweep.csv, DIR/sweep.nc and DIR/sweep.png "
                       "(displacement per cycle against G, RFT simulation and height-function prediction).")
    _add_swimmer_options(p)
    p.add_argument("--G", type=parse_G_range, required=True, metavar="START:STOP:STEP", dest="G_values",
                   help="generalized compliance values, dimensionless, >= 0: START to STOP inclusive in steps "
                        "of STEP (e.g. 0:1.25:0.25)")
    p.add_argument("--amplitude", type=_angle(90.0), default=60.0, metavar="DEG",
                   help="commanded circle amplitude A in degrees (default 60, the paper's)")
    p.add_argument("--period", type=_positive("s"), default=10.0, metavar="S",
                   help="command period T in s (default 10, the paper's 0.1 Hz)")
    p.add_argument("--cycles", type=_int_at_least(1, 1000), default=7, metavar="N",
                   help="cycles simulated, a count (default 7, the paper's)")
    _add_compliance_options(p, sweep=True)
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (path; created if missing)")
    p.add_argument("--json", action="store_true", help="print the table as one JSON object (keys in README)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress bar")

    p = sub.add_parser("optimize", help="optimal emergent gait and the command that realises it",
                       description="Find the emergent gait of maximal forward displacement inside the joint box "
                       "and the motor command that makes the compliant swimmer realise it, verified by simulation.")
    _add_swimmer_options(p)
    p.set_defaults(medium="granular")
    g = p.add_argument_group("joints and optimisation")
    g.add_argument("--compliance", choices=("rigid", "spring", "cable"), default="cable",
                   help="joint model (default cable, the paper's scheme)")
    g.add_argument("--G", type=_nonnegative(""), default=1.0, metavar="G",
                   help="cable: generalized compliance, dimensionless, >= 0 (default 1)")
    g.add_argument("--stiffness", type=_positive("N m/rad"), default=None, metavar="NM_PER_RAD",
                   help="spring: stiffness in N m/rad (default 2 tau_ref; tau_ref = (C_S + C_F) L^2 for "
                        "granular media)")
    g.add_argument("--k-skin", type=_nonnegative("N m/rad"), default=None, metavar="NM_PER_RAD",
                   help="cable: skin stiffness in N m/rad (default 0.05 tau_ref)")
    g.add_argument("--k-cable", type=_positive("N m/rad"), default=None, metavar="NM_PER_RAD",
                   help="cable: taut-cable stiffness in N m/rad (default 50 tau_ref)")
    g.add_argument("--slack-ratio", type=_slack_ratio, default=1.5, metavar="C",
                   help="cable: slack ratio l0/r, dimensionless, > 1 (default 1.5)")
    g.add_argument("--joint-limit", type=_angle(179.0), default=75.0, metavar="DEG",
                   help="joint box |alpha_i| <= DEG degrees for the optimum, and the robot's joint stops (default 75)")
    g.add_argument("--order", type=_int_at_least(1, 20), default=3, metavar="N",
                   help="Fourier order of the emergent gait, a count (default 3)")
    g.add_argument("--command-order", type=_int_at_least(1, 50), default=10, metavar="N",
                   help="Fourier order of the command, a count (default 10, the paper's)")
    g.add_argument("--iterations", type=_int_at_least(0, 10000), default=15, metavar="N",
                   help="learning iterations of the command synthesis (cable), a count (default 15)")
    g.add_argument("--no-refine", action="store_true",
                   help="skip the exact-displacement refinement of the height-function optimum")
    g.add_argument("--end-to-end", action="store_true",
                   help="also optimise the command directly on the simulated displacement, for comparison")
    _add_preset_option(p)
    p.add_argument("--json", action="store_true", help="print one JSON object (keys documented in README)")
    p.add_argument("--out", default=None, metavar="DIR", help="write command.csv (and cable_commands.csv) here (path)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files in DIR")

    p = sub.add_parser("reproduce", help="write every figure the project can make, and report.md",
                       description="Run the registered figures into DIR and write DIR/report.md with the "
                       "numbers behind them (fig-G, fig-shape and fig-velo come from the compliance run).")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (path)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files in DIR")
    p.add_argument("--quick", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--quiet", action="store_true", help="no progress bar or progress lines")

    p = sub.add_parser("figure", help="run one registered figure",
                       description="Run one registered figure (see --list) into DIR.")
    p.add_argument("name", nargs="?", metavar="NAME", help="figure name (see --list)")
    p.add_argument("--out", metavar="DIR", help="output directory (path)")
    p.add_argument("--list", action="store_true", help="list the figure names and exit")
    p.add_argument("--force", action="store_true", help="overwrite existing output files in DIR")
    p.add_argument("--quick", action="store_true", help=argparse.SUPPRESS)

    from . import cli_analyze, cli_drag

    p = sub.add_parser("analyze", help="tracked trials (Motive CSV, C3D, CSV): shapes and displacement per cycle",
                       description="Analyse motion-capture trials of the 4-marker robot (head tip, joint 1, "
                       "joint 2, tail tip): shape angles, body-frame pose, cycles, displacement per cycle in BL, "
                       "mean and standard deviation over trials.")
    cli_analyze.add_arguments(p)
    p = sub.add_parser("drag", help="RFT drag on a static body, or granular coefficients fitted to drag data",
                       description="Predict the force on a static body dragged through the medium, or fit the "
                       "granular coefficients C_S, C_F, gamma0 (and C_L) to measured drags (--data).")
    cli_drag.add_arguments(p)
    p = sub.add_parser("calibrate", help="fit model parameters to tracked trials; write a preset",
                       description="Fit chosen model parameters (k_skin, k_cable, slack_ratio, stiffness, "
                       "friction_ratio, gamma0) to tracked trials by least squares on the emergent shapes and the "
                       "displacements per cycle, with confidence intervals; write the fitted model as a preset TOML.")
    from . import cli_calibrate

    cli_calibrate.add_arguments(p)
    return parser


# ---- commands -------------------------------------------------------------------------------

def _refuse_overwrite(paths, force: bool) -> None:
    if force:
        return
    existing = [str(p) for p in paths if p is not None and Path(p).exists()]
    if existing:
        raise InputError(f"{existing[0]} exists; use --force to overwrite"
                         + (f" ({len(existing) - 1} more file(s) would be overwritten)" if len(existing) > 1 else ""))


def _swimmer(args):
    from .experiments.swimmer import SwimmerConfig

    return SwimmerConfig(medium=args.medium, drag_ratio=args.drag_ratio, drag_coefficient=args.drag_coefficient,
                         head=args.head, frame=args.frame, link_length=args.link_length,
                         elements_per_link=args.elements, granular=getattr(args, "granular_overrides", ()))


#: Preset [joints] keys -> (args attribute, converter).
_PRESET_JOINTS = {"k_skin": "k_skin", "k_cable": "k_cable", "slack_ratio": "slack_ratio",
                  "stiffness": "stiffness", "joint_limit_deg": "joint_limit"}


def _apply_preset(args) -> dict | None:
    """``--preset FILE.toml``: the file's granular medium and joint options, where the command line
    does not give them. Returns what was applied (for the JSON output), None without a preset."""
    if getattr(args, "preset", None) is None:
        return None
    from .analysis.preset_file import read_preset
    from .media.presets import plastic_spheres_6mm

    medium, joints = read_preset(args.preset)
    given = getattr(args, "given_flags", set())
    applied: dict = {"file": str(args.preset), "medium": None, "joints": {}}
    if medium is not None:
        if args.medium != "granular":
            raise InputError(f"--preset {args.preset} holds a granular medium: add --medium granular")
        base = plastic_spheres_6mm()
        args.granular_overrides = tuple((n, float(getattr(medium, n))) for n in ("C_S", "C_F", "gamma0", "C_L", "v0")
                                        if float(getattr(medium, n)) != float(getattr(base, n)))
        applied["medium"] = medium.describe()
    cable_keys = ("k_skin", "k_cable", "slack_ratio", "joint_limit_deg")
    for key, dest in _PRESET_JOINTS.items():
        if key not in joints or not hasattr(args, dest) or "--" + dest.replace("_", "-") in given:
            continue
        if (key in cable_keys and args.compliance != "cable") or (key == "stiffness" and args.compliance != "spring"):
            continue
        setattr(args, dest, float(joints[key]))
        applied["joints"][key] = float(joints[key])
    return applied


def _check_parent(path: Path, option: str) -> None:
    if not path.parent.is_dir():
        raise InputError(f"{option}: directory {path.parent} does not exist")


def cmd_field(args) -> int:
    from .experiments import field_figure

    out = Path(args.out)
    plot = Path(args.plot) if args.plot else None
    _check_parent(out, "--out")
    if plot is not None:
        _check_parent(plot, "--plot")
        if plot.suffix.lower() not in (".png", ".pdf", ".svg"):
            raise InputError(f"--plot must end in .png, .pdf or .svg, got {plot.name!r}")
    _refuse_overwrite([out, plot], args.force)
    config = field_figure.FieldFigureConfig(swimmer=_swimmer(args), grid=args.grid, range_deg=args.range_deg)
    result = field_figure.run(config)
    result.field.to_netcdf(str(out))
    written = [out]
    if plot is not None:
        written.append(field_figure.save_figure(result, plot))
    n = config.grid_points
    print(f"field {n}x{n} over +-{args.range_deg:g} deg in {result.elapsed_s:.2f} s; wrote "
          + ", ".join(str(p) for p in written))
    return 0


def _show_progress(args) -> bool:
    """A progress bar is drawn unless --quiet or stderr is not a terminal."""
    return not getattr(args, "quiet", False) and sys.stderr.isatty()


class _StepBar:
    """A tqdm bar driven by :func:`swimkit.dynamics.forward.simulate`'s ``progress(step, n)``
    (a no-op when disabled). Shown from the start, so a first-use compile is not silent."""

    def __init__(self, enabled: bool, total: int, desc: str):
        self.bar = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc=desc, unit="step", file=sys.stderr, leave=False,
                            dynamic_ncols=True)

    def __call__(self, step: int, n: int) -> None:
        if self.bar is None:
            return
        if self.bar.total != n:
            self.bar.total = n
        self.bar.n = step
        self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


#: Options of the compliant joints: (dest, flag, which compliance models they apply to).
_COMPLIANT_ONLY = (("stiffness", "--stiffness", ("spring",)), ("G", "--G", ("cable",)),
                   ("k_skin", "--k-skin", ("cable",)), ("k_cable", "--k-cable", ("cable",)),
                   ("slack_ratio", "--slack-ratio", ("cable",)), ("commands_out", "--commands-out", ("cable",)),
                   ("joint_limit", "--joint-limit", ("cable",)),
                   ("steps_per_cycle", "--steps-per-cycle", ("spring", "cable")),
                   ("discard", "--discard", ("spring", "cable")), ("grid", "--grid", ("spring", "cable")))


def _check_applicable(args) -> None:
    for dest, flag, models in _COMPLIANT_ONLY:
        if getattr(args, dest) is not None and args.compliance not in models:
            need = " or ".join(models)
            raise InputError(f"{flag} applies only to --compliance {need} (got --compliance {args.compliance})")
    if args.compliance != "rigid" and args.area_method != "auto":
        raise InputError("--area-method applies only to --compliance rigid (compliant runs integrate the "
                         "emergent loop over a connection field; see --grid)")


def _compliant_config(args, compliance: str, G_values: tuple, stiffness=None):
    from .experiments.compliance import CompliantRunConfig

    kw = {k: v for k, v in (("discard", args.discard), ("steps_per_cycle", args.steps_per_cycle),
                            ("grid_points", args.grid), ("slack_ratio", args.slack_ratio),
                            ("joint_limit_deg", args.joint_limit)) if v is not None}
    if args.no_joint_limit:
        if args.joint_limit is not None:
            raise InputError("--joint-limit and --no-joint-limit exclude each other")
        if compliance != "cable":
            raise InputError("--no-joint-limit applies only to --compliance cable")
        kw["joint_limit_deg"] = None
    return CompliantRunConfig(swimmer=_swimmer(args), compliance=compliance, G_values=tuple(G_values),
                              stiffness=stiffness, k_skin=args.k_skin, k_cable=args.k_cable,
                              amplitude_deg=args.amplitude, period=args.period,
                              cycles=7 if args.cycles is None else args.cycles, **kw)


def _run_compliant(args, config, desc: str):
    from .experiments import compliance

    with _StepBar(_show_progress(args), config.cycles * config.steps_per_cycle, desc) as bar:
        return compliance.run(config, progress=bar)


def cmd_simulate(args) -> int:
    from .provenance import to_json

    preset_applied = _apply_preset(args)
    _check_applicable(args)
    trial_target = _trial_out(args)
    if args.compliance == "rigid":
        from .experiments import prescribed

        config = prescribed.PrescribedConfig(swimmer=_swimmer(args), gait=args.gait, amplitude_deg=args.amplitude,
                                             period_s=args.period, cycles=1 if args.cycles is None else args.cycles,
                                             area_method=args.area_method)
        result = prescribed.run(config)
        record = result.to_dict()
        if preset_applied is not None:
            record["preset"] = preset_applied
        if trial_target is not None:  # the prescribed shape integrated in time, as the trial's motion
            from .dynamics import simulate
            from .gaits import CircleGait
            from .joints import RigidJoints

            body, medium = _swimmer(args).build()
            traj = simulate(body, medium, RigidJoints(), CircleGait(math.radians(args.amplitude), args.period),
                            cycles=7 if args.cycles is None else args.cycles, steps_per_cycle=200)
            record["trial_out"] = _write_trial_out(args, traj, trial_target)
        if args.json:
            print(to_json(record, stamp=True))
        else:
            print(prescribed.format_summary(result))
            if trial_target is not None:
                print(f"  wrote the run as a tracked trial ({trial_target[1]}) to {trial_target[0]}")
        return 0

    from .experiments import compliance

    commands_out = Path(args.commands_out) if args.commands_out else None
    if commands_out is not None:
        _check_parent(commands_out, "--commands-out")
        if commands_out.suffix.lower() != ".csv":
            raise InputError(f"--commands-out must end in .csv, got {commands_out.name!r}")
        _refuse_overwrite([commands_out], args.force)
    G = 0.5 if args.G is None else args.G
    config = _compliant_config(args, args.compliance, (G,), stiffness=args.stiffness)
    result = _run_compliant(args, config, f"simulate ({args.compliance})")
    record = compliance.single_record(result)
    if commands_out is not None:
        from .robot import robot_commands

        joints = result.trajectory.joints.row(0)  # the cable joints the simulation ran with
        robot_commands(joints, config.command(), samples_per_cycle=config.steps_per_cycle).to_csv(str(commands_out))
        record["commands_out"] = str(commands_out)
    if preset_applied is not None:
        record["preset"] = preset_applied
    if trial_target is not None:
        record["trial_out"] = _write_trial_out(args, result.trajectory, trial_target)
    if args.json:
        print(to_json(record, stamp=True))
    else:
        print(compliance.format_summary(result))
        if commands_out is not None:
            print(f"  wrote robot commands (cable lengths, spool angles) to {commands_out}")
        if trial_target is not None:
            print(f"  wrote the run as a tracked trial ({trial_target[1]}) to {trial_target[0]}")
    return 0


SWEEP_FILES = ("sweep.csv", "sweep.nc", "sweep.png")


def cmd_sweep(args) -> int:
    from .experiments import compliance
    from .provenance import to_json

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} exists and is not a directory")
    paths = [out / f for f in SWEEP_FILES]
    _refuse_overwrite(paths, args.force)
    config = _compliant_config(args, "cable", args.G_values)
    result = _run_compliant(args, config, f"sweep ({len(args.G_values)} G values)")
    out.mkdir(parents=True, exist_ok=True)
    compliance.write_table(result, paths[0], paths[1])
    from .plotting.compliance import save_displacement_vs_G

    save_displacement_vs_G(result, paths[2])
    if args.json:
        print(to_json({"rows": compliance.json_rows(result), "files": [str(p) for p in paths],
                       "engine": compliance.engine(result), "elapsed_s": result.elapsed_s,
                       "parameters": compliance.run_parameters(result), "provenance": result.provenance}, stamp=True))
    else:
        print(compliance.markdown(result))
        print(f"sweep: {len(args.G_values)} G value(s), {config.cycles} cycles (first {config.discard} discarded) "
              f"in {result.elapsed_s:.1f} s ({compliance.engine(result)} engine); wrote "
              + ", ".join(str(p) for p in paths))
    return 0


def cmd_reproduce(args) -> int:
    from .experiments import reproduce_names
    from .experiments.report import planned_outputs, reproduce

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} exists and is not a directory")
    names = reproduce_names()
    _refuse_overwrite([out / f for f in planned_outputs(names)], args.force)
    progress = on_figure = bar = None
    if _show_progress(args):
        from tqdm import tqdm

        bar = tqdm(total=len(names), desc="reproduce", unit="figure", file=sys.stderr, dynamic_ncols=True)

        def on_figure(i, n, name, run):
            if run is None:
                bar.set_postfix_str(name)
            else:
                bar.write(f"[{i}/{n}] {name} {'FAILED' if run.error else 'done'} in {run.elapsed_s:.1f} s",
                          file=sys.stderr)
                bar.update(1)
    elif not args.quiet:
        def progress(m):
            print(m, file=sys.stderr, flush=True)
    try:
        result = reproduce(out, names=names, quick=args.quick, progress=progress, on_figure=on_figure)
    finally:
        if bar is not None:
            bar.close()
    print(f"reproduce: {len(result.runs)} figure(s) in {result.elapsed_s:.1f} s; report: {result.report_path}")
    if result.failed:
        names = ", ".join(r.spec.name for r in result.failed)
        print(f"swimkit reproduce: failed: {names} (see {result.report_path})", file=sys.stderr)
        return EXIT_FAILURE
    return 0


def cmd_figure(args) -> int:
    from .experiments import FIGURES, get
    from .experiments.report import run_figure

    if args.list:
        for name, spec in FIGURES.items():
            print(f"{name:16s} {spec.description}")
        return 0
    if not args.name:
        raise InputError("figure: NAME is required (see swimkit figure --list)")
    if not args.out:
        raise InputError("figure: --out DIR is required")
    spec = get(args.name)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} exists and is not a directory")
    _refuse_overwrite([out / f for f in spec.outputs], args.force)
    t0 = time.perf_counter()
    run = run_figure(args.name, out, quick=args.quick)
    print(spec.summary(run.result))
    print(f"{args.name}: wrote {', '.join(str(p) for p in run.paths)} in {time.perf_counter() - t0:.1f} s")
    return 0


def cmd_optimize(args) -> int:
    from .experiments import optimize_run
    from .optimize.commands import SynthesisSettings
    from .optimize.emergent import EmergentProblem
    from .provenance import to_json

    preset_applied = _apply_preset(args)
    out = Path(args.out) if args.out else None
    if out is not None:
        if not out.is_dir():
            raise InputError(f"--out: directory {out} does not exist")
        _refuse_overwrite([out / f for f in optimize_run.OUTPUTS], args.force)
    if args.compliance != "cable" and (args.k_skin is not None or args.k_cable is not None):
        raise InputError("--k-skin and --k-cable apply only to --compliance cable")
    if args.compliance != "spring" and args.stiffness is not None:
        raise InputError("--stiffness applies only to --compliance spring")
    problem = EmergentProblem(joint_limit=math.radians(args.joint_limit), order=args.order, grid_points=31,
                              refine=not args.no_refine, refine_iterations=15)
    config = optimize_run.OptimizeConfig(
        swimmer=_swimmer(args), compliance=args.compliance, G=args.G, stiffness=args.stiffness, k_skin=args.k_skin,
        k_cable=args.k_cable, slack_ratio=args.slack_ratio, joint_limit_deg=args.joint_limit, problem=problem,
        synthesis=SynthesisSettings(order=args.command_order, iterations=args.iterations),
        end_to_end=args.end_to_end)
    result = optimize_run.run(config)
    written = optimize_run.write_outputs(result, out) if out is not None else []
    if args.json:
        d = result.to_dict()
        d["files"] = [str(p) for p in written]
        if preset_applied is not None:
            d["preset"] = preset_applied
        print(to_json(d, stamp=True))
    else:
        print(optimize_run.format_summary(result))
        if written:
            print("wrote " + ", ".join(str(p) for p in written))
    return 0


def cmd_analyze(args) -> int:
    from . import cli_analyze

    return cli_analyze.run(args)


def cmd_drag(args) -> int:
    from . import cli_drag

    return cli_drag.run(args)


def cmd_calibrate(args) -> int:
    from . import cli_calibrate

    return cli_calibrate.run(args)


COMMANDS = {"field": cmd_field, "simulate": cmd_simulate, "sweep": cmd_sweep, "reproduce": cmd_reproduce,
            "figure": cmd_figure, "optimize": cmd_optimize, "analyze": cmd_analyze, "drag": cmd_drag,
            "calibrate": cmd_calibrate}
#: Commands that may draw figures; :func:`main` selects matplotlib's Agg backend for them (the
#: library's plotting never selects a backend).
FIGURE_COMMANDS = ("field", "sweep", "reproduce", "figure")


def _join_negative_values(argv: list[str]) -> list[str]:
    """``--G -1:1:0.5`` -> ``--G=-1:1:0.5``, so that argparse passes a negative range to the
    value check (which names the problem) instead of reading it as an unknown option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        nxt = argv[i + 1] if i + 1 < len(argv) else ""
        if a == "--G" and len(nxt) > 1 and nxt[0] == "-" and (nxt[1].isdigit() or nxt[1] == "."):
            out.append(f"{a}={nxt}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


#: Library parameter names (as :class:`~swimkit.errors.InputError` messages name them) -> the flags
#: a CLI user typed. Applied to the names an error lists in its ``parameters``.
PARAMETER_FLAGS = {
    "medium": "--medium", "drag_ratio": "--drag-ratio", "drag_coefficient": "--drag-coefficient",
    "link_length": "--link-length", "elements_per_link": "--elements", "compliance": "--compliance",
    "end_to_end": "--end-to-end", "G": "--G", "stiffness": "--stiffness", "k_skin": "--k-skin",
    "k_cable": "--k-cable", "slack_ratio": "--slack-ratio", "joint_limit_deg": "--joint-limit",
    "steps_per_cycle": "--steps-per-cycle", "discard": "--discard", "grid_points": "--grid",
    "area_method": "--area-method", "amplitude": "--amplitude", "period": "--period", "cycles": "--cycles",
    "markers": "--markers", "vertical_axis": "--vertical-axis", "max_gap": "--max-gap", "start": "--start",
    "noise_mm": "--noise-mm", "dropouts": "--dropouts", "frame_rate": "--frame-rate", "fit": "--fit", "force": "--force",
}


def flag_message(exc: InputError) -> str:
    """The error's message with the library parameters it names replaced by their CLI flags."""
    import re

    message = str(exc)
    for name in getattr(exc, "parameters", ()):
        flag = PARAMETER_FLAGS.get(name)
        if flag is not None:
            message = re.sub(rf"(?<![\w-]){re.escape(name)}(?![\w-])", flag, message)
    return message


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``swimkit`` command; returns the exit code."""
    parser = build_parser()
    tokens = _join_negative_values(sys.argv[1:] if argv is None else list(argv))
    args = parser.parse_args(tokens)
    args.given_flags = {t.split("=", 1)[0] for t in tokens if t.startswith("--")}
    if args.command in FIGURE_COMMANDS:  # figures go to files: the non-interactive backend, set here only
        import matplotlib
        matplotlib.use("Agg")
    try:
        return COMMANDS[args.command](args)
    except InputError as exc:
        print(f"swimkit {args.command}: error: {flag_message(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except SwimkitError as exc:
        print(f"swimkit {args.command}: failed: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        print("swimkit: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

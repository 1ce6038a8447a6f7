"""``swimkit calibrate``: fit model parameters to tracked trials; write a preset TOML.

``add_arguments(parser)`` and ``run(args) -> int`` (the lead moves this module into the CLI
package). The trials are analysed with the model's command clock (``--period``, ``--start``),
``--cycles`` and ``--discard``; the model is the one ``swimkit simulate`` would run with the same
options, at one ``--G`` per trial. ``--json`` keys: README.md.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from .errors import InputError


def _names(text: str) -> tuple[str, ...]:
    from .analysis.calibration import PARAMETERS

    names = tuple(s.strip().replace("-", "_") for s in text.split(",") if s.strip())
    bad = [n for n in names if n not in PARAMETERS]
    if not names or bad:
        raise argparse.ArgumentTypeError(f"expected names from {', '.join(PARAMETERS)}, got {text!r}")
    return names


_names.__name__ = "parameter names"


def add_arguments(p: argparse.ArgumentParser) -> None:
    from .cli import _add_swimmer_options, _angle, _int_at_least, _nonnegative, _positive, _slack_ratio
    from .cli_analyze import G_list, add_trial_options

    add_trial_options(p, model_options=False)
    g = p.add_argument_group("calibration")
    g.add_argument("--fit", type=_names, required=True, metavar="NAME[,NAME...]",
                   help="parameters to fit, dimensionless names: k_skin, k_cable, slack_ratio (cable), stiffness "
                        "(spring), friction_ratio (C_F/C_S of the granular medium), gamma0")
    g.add_argument("--G", type=G_list, required=True, metavar="G[,G...]",
                   help="compliance of each trial, dimensionless (one value for all, or one per trial)")
    g.add_argument("--shape-sigma", type=_positive("deg"), default=1.0, metavar="DEG",
                   help="weight of the shape residuals: their scale in deg (default 1)")
    g.add_argument("--displacement-sigma", type=_positive("BL"), default=0.002, metavar="BL",
                   help="weight of the displacement residuals: their scale in body lengths, dimensionless "
                        "(default 0.002)")
    _add_swimmer_options(p)
    p.set_defaults(medium="granular")
    m = p.add_argument_group("model (as swimkit simulate)")
    m.add_argument("--compliance", choices=("cable", "spring"), default="cable",
                   help="joint model of the robot (default cable)")
    m.add_argument("--amplitude", type=_angle(90.0), default=60.0, metavar="DEG",
                   help="commanded circle amplitude in degrees (default 60, the paper's)")
    m.add_argument("--period", type=_positive("s"), default=10.0, metavar="S",
                   help="command period in s (default 10); also the trials' cycle clock")
    m.add_argument("--cycles", type=_int_at_least(2, 1000), default=7, metavar="N",
                   help="cycles per trial and simulated, a count (default 7)")
    m.add_argument("--discard", type=_int_at_least(0), default=2, metavar="N",
                   help="initial cycles dropped as transient, a count (default 2)")
    m.add_argument("--steps-per-cycle", type=_int_at_least(16, 100000), default=200, metavar="N",
                   help="implicit time steps per cycle of the model, a count (default 200)")
    m.add_argument("--stiffness", type=_positive("N m/rad"), default=None, metavar="NM_PER_RAD",
                   help="spring: start value in N m/rad (default 2 tau_ref)")
    m.add_argument("--k-skin", type=_nonnegative("N m/rad"), default=None, metavar="NM_PER_RAD",
                   help="cable: skin stiffness (start value) in N m/rad (default 0.05 tau_ref)")
    m.add_argument("--k-cable", type=_positive("N m/rad"), default=None, metavar="NM_PER_RAD",
                   help="cable: taut-cable stiffness (start value) in N m/rad (default 50 tau_ref)")
    m.add_argument("--slack-ratio", type=_slack_ratio, default=1.5, metavar="C",
                   help="cable: slack ratio l0/r (start value), dimensionless, > 1 (default 1.5)")
    m.add_argument("--joint-limit", type=_angle(179.0), default=75.0, metavar="DEG",
                   help="cable: joint stops at +-DEG degrees (default 75)")
    m.add_argument("--friction-ratio", type=_positive(""), default=None, metavar="R",
                   help="granular: C_F/C_S (start value), dimensionless (default the preset's 0.3)")
    m.add_argument("--gamma0", type=_angle(89.9), default=None, metavar="DEG",
                   help="granular: gamma0 (start value) in degrees (default the preset's 20)")
    p.add_argument("--json", action="store_true", help="print one JSON object (keys documented in README)")
    p.add_argument("--out", default=None, metavar="FILE.toml",
                   help="write the fitted model as a preset for simulate/optimize --preset (path)")
    p.add_argument("--force", action="store_true", help="overwrite an existing --out file")
    p.add_argument("--quiet", action="store_true", help="no progress lines")


def build_model(args):
    """The :class:`CalibrationModel` of the options (the defaults of ``swimkit simulate``)."""
    from dataclasses import replace

    from .analysis.calibration import CalibrationModel
    from .cli import _swimmer
    from .experiments.compliance import CompliantRunConfig
    from .media.granular import GranularMedium

    swimmer = _swimmer(args)
    body, medium = swimmer.build()
    if args.friction_ratio is not None or args.gamma0 is not None:
        if not isinstance(medium, GranularMedium):
            raise InputError("--friction-ratio and --gamma0 apply only to --medium granular")
        if args.friction_ratio is not None:
            medium = replace(medium, C_F=args.friction_ratio * medium.C_S)
        if args.gamma0 is not None:
            medium = replace(medium, gamma0=math.radians(args.gamma0))
    config = CompliantRunConfig(swimmer=swimmer, compliance=args.compliance, G_values=(0.0,),
                                stiffness=args.stiffness, k_skin=args.k_skin, k_cable=args.k_cable,
                                slack_ratio=args.slack_ratio, amplitude_deg=args.amplitude, period=args.period,
                                cycles=args.cycles, discard=min(args.discard, args.cycles - 1),
                                steps_per_cycle=args.steps_per_cycle, joint_limit_deg=args.joint_limit)
    joints = config.joints(body.link_length, medium)
    kw = {}
    if args.compliance == "cable":
        kw = dict(k_skin=float(joints.k_skin), k_cable=float(joints.k_cable), slack_ratio=float(joints.slack_ratio),
                  joint_limit=joints.joint_limit)
    else:
        import numpy as np
        kw = dict(stiffness=float(np.max(np.asarray(joints.K))))
    return CalibrationModel(body=body, medium=medium, command=config.command(), compliance=args.compliance,
                            cycles=args.cycles, discard=args.discard, steps_per_cycle=args.steps_per_cycle, **kw)


def run(args) -> int:
    from .analysis.calibration import calibrate
    from .analysis.tracking import TrackingOptions, analyse_trial
    from .cli_analyze import per_trial_G, read_trials
    from .provenance import to_json

    out = Path(args.out) if args.out else None
    if out is not None:
        if out.suffix.lower() != ".toml":
            raise InputError(f"--out must end in .toml, got {out.name!r}")
        if not out.parent.is_dir():
            raise InputError(f"--out: directory {out.parent} does not exist")
        if out.exists() and not args.force:
            raise InputError(f"{out} exists; use --force to overwrite")
    if args.discard >= args.cycles:
        raise InputError(f"--discard {args.discard} must be below --cycles {args.cycles}")
    model = build_model(args)
    trials = read_trials(args)
    G = per_trial_G(args, len(trials))
    options = TrackingOptions(period=args.period, start=args.start, cycles=args.cycles, discard=args.discard,
                              frame=args.frame, vertical_axis=args.vertical_axis, max_gap=args.max_gap)
    analysed = [analyse_trial(t, options) for t in trials]
    if not args.quiet and not args.json:
        print(f"calibrating {', '.join(args.fit)} to {len(trials)} trial(s) at G = {', '.join(f'{g:g}' for g in G)} ...")
    res = calibrate(analysed, G, model, args.fit, shape_sigma_deg=args.shape_sigma,
                    displacement_sigma_bl=args.displacement_sigma)
    record = res.record()
    if out is not None:
        from .analysis.preset_file import write_preset
        from .media.granular import GranularMedium

        medium = res.model.medium if isinstance(res.model.medium, GranularMedium) else None
        write_preset(out, medium=medium, joints=res.preset_joints(),
                     note=f"calibrated by swimkit calibrate to {len(trials)} trial(s): {', '.join(args.trials)}",
                     fit={"fitted": record["fitted"], "std": record["std"],
                          "residual_shape_rms_deg": record["residual_shape_rms_deg"]}, force=args.force)
        record["written"] = str(out)
    if args.json:
        print(to_json(record, stamp=True))
        return 0
    ci = res.confidence_interval()
    from .analysis.calibration import PARAMETERS

    for n in res.names:
        unit = PARAMETERS[n][2]
        k, unit = (math.degrees(1), "deg") if n == "gamma0" else (1.0, unit)
        print(f"  {n:15s} = {k * res.values[n]:.5g} {unit}   95% [{k * ci[n][0]:.5g}, {k * ci[n][1]:.5g}]"
              f"   (start {k * res.start[n]:.5g})")
    print(f"  residual shape RMS {res.residual_shape_rms_deg:.3f} deg; displacement residuals "
          + ", ".join(f"{d:+.4f}" for d in res.residual_displacement_bl) + " BL")
    print(f"  {res.evaluations} model runs in {res.elapsed_s:.1f} s")
    if out is not None:
        print(f"wrote {out}")
    return 0

"""``swimkit simulate``: displacement per cycle of a commanded gait, rigid or compliant joints."""

from __future__ import annotations

import argparse

from ..errors import InputError
from . import options as opt
from .common import emit_json
from .outputs import Outputs
from .progress import for_args

NAME = "simulate"
HELP = "displacement per cycle of a commanded gait, rigid or compliant joints"
DESCRIPTION = ("Displacement per cycle of a commanded gait. Rigid joints (default): exact SE(2) integration of "
               "the prescribed shape and the first-order predictions side by side (one cycle unless --cycles is "
               "given: the cycles only scale the total displacement). --compliance spring|cable: "
               "forward dynamics of the compliant body (the emergent gait), displacement per kept cycle and the "
               "first-order predictions of the emergent loop.")
DEFAULT_COMPLIANCE = "rigid"
FILES = ("simulate.json", "simulate.nc")


def add_arguments(p: argparse.ArgumentParser) -> None:
    opt.add_medium_body(p)
    opt.add_compliance(p, default=DEFAULT_COMPLIANCE)
    opt.add_gait(p)
    opt.add_run(p)
    g = p.add_argument_group("rigid joints")
    g.add_argument("--area-method", choices=("auto", "pointwise", "grid"), default=None,
                   help="rigid only: how area integrals are computed: pointwise, or from a 31 x 31 field on a "
                        "grid covering the gait; auto = pointwise for viscous, grid for granular (default: auto)")
    g = p.add_argument_group("robot")
    g.add_argument("--commands-out", default=None, metavar="FILE.csv",
                   help="cable only: write the robot's commanded cable lengths (mm) and spool motor angles "
                        "(deg, 9.5 mm spools) over one cycle to this CSV (path)")
    opt.add_output(p, out_help="also write DIR/simulate.json (the --json object) and, for compliant joints, "
                               "DIR/simulate.nc (trajectory, table and field) (path; created if missing)")


def rules() -> list:
    compliant = lambda a: opt.compliance(a, DEFAULT_COMPLIANCE) != "rigid"  # noqa: E731
    return (opt.medium_rules() + opt.compliance_rules(DEFAULT_COMPLIANCE)
            + [opt.Rule(("--discard", "--steps-per-cycle", "--prediction-grid"), compliant,
                        "to compliant joints (--compliance spring or cable)"),
               opt.Rule(("--area-method",), lambda a: not compliant(a), "to --compliance rigid (compliant runs "
                        "integrate the emergent loop over a connection field; see --prediction-grid)"),
               opt.Rule(("--commands-out",), lambda a: opt.compliance(a, DEFAULT_COMPLIANCE) == "cable",
                        "to --compliance cable")])


def compliant_config(args, compliance: str, G_values: tuple = (), stiffness=None):
    """The :class:`~swimkit.experiments.compliance.CompliantRunConfig` of the shared options."""
    from ..experiments.compliance import CompliantRunConfig

    cycles, discard = opt.cycles_and_discard(args)
    return CompliantRunConfig(
        swimmer=opt.swimmer(args), compliance=compliance, G_values=tuple(G_values) or (opt.DEFAULTS["G"],),
        stiffness=stiffness, k_skin=args.k_skin, k_cable=args.k_cable,
        slack_ratio=opt.value(args, "slack_ratio"), amplitude_deg=opt.value(args, "amplitude"),
        period=opt.value(args, "period"), cycles=cycles, discard=discard,
        steps_per_cycle=opt.value(args, "steps_per_cycle"), grid_points=opt.value(args, "prediction_grid"),
        joint_limit_deg=opt.joint_limit_deg(args), mass_kg=args.mass)


#: Rough cost of one compliant time step per RFT element of one batch row on the reference machine,
#: s (granular: one unbatched 200-step cycle of the 37-element paper robot in 3.5 ms), for the
#: estimate printed before long runs.
SECONDS_PER_ELEMENT_STEP = 3.5e-3 / (200 * 37)
ESTIMATE_SECONDS = 20.0


def estimate_seconds(config) -> float:
    """Roughly how long a compliant run of ``config`` takes on 2 cores, s: the time loop and the
    connection field behind the predictions."""
    from .field import SECONDS_PER_POINT_ELEMENT

    body = config.swimmer.build_body()
    elements = body.n_links * body.elements_per_link + body.head_elements
    rows = len(config.G_values) if config.compliance == "cable" else (
        len(config.stiffness) if isinstance(config.stiffness, tuple) else 1)
    loop = config.cycles * config.steps_per_cycle * elements * SECONDS_PER_ELEMENT_STEP * rows / min(rows, 2)
    return loop + config.grid_points ** 2 * elements * SECONDS_PER_POINT_ELEMENT[config.swimmer.medium]


def run_compliant(args, config, progress, desc: str):
    from ..experiments import compliance

    seconds = estimate_seconds(config)
    if seconds > ESTIMATE_SECONDS:
        progress.note(f"{desc}: about {seconds:.0f} s on 2 cores ({config.cycles} cycles x {config.steps_per_cycle} "
                      f"steps and a {config.grid_points} x {config.grid_points} prediction field)")
    progress.stage(desc, config.cycles * config.steps_per_cycle)
    result = compliance.run(config, progress=progress)
    progress.close_stage()
    return result


def run(args) -> int:
    opt.refuse_inapplicable(args, rules())
    kind = opt.compliance(args, DEFAULT_COMPLIANCE)
    outputs = Outputs(args.force)
    commands_out = outputs.file(args.commands_out, "--commands-out", (".csv",)) if args.commands_out else None
    files = outputs.directory(args.out, "--out", FILES if kind != "rigid" else FILES[:1]) if args.out else []
    progress = for_args(args, NAME)
    with outputs:
        if kind == "rigid":
            from ..experiments import prescribed

            config = prescribed.PrescribedConfig(
                swimmer=opt.swimmer(args), gait=opt.value(args, "gait"), amplitude_deg=opt.value(args, "amplitude"),
                period_s=opt.value(args, "period"), cycles=opt.value(args, "cycles", 1),
                area_method=opt.value(args, "area_method", "auto"), mass_kg=args.mass)
            result = prescribed.run(config)
            record = result.to_dict()
            summary = prescribed.format_summary(result)
        else:
            from ..experiments import compliance

            G = opt.value(args, "G")
            config = compliant_config(args, kind, (G,), stiffness=args.stiffness)
            result = run_compliant(args, config, progress, f"{kind} joints")
            record = compliance.single_record(result)
            summary = compliance.format_summary(result)
            if files:
                result.to_netcdf(str(outputs.path(files[1])))
        if commands_out is not None:
            from ..robot import robot_commands

            joints = result.trajectory.joints.row(0)  # the cable joints the simulation ran with
            robot_commands(joints, config.command(), samples_per_cycle=config.steps_per_cycle).to_csv(
                str(outputs.path(commands_out)))
            record["commands_out"] = str(commands_out)
        if files:
            record["files"] = [str(p) for p in files]
            emit_json(record, outputs.path(files[0]))
        written = outputs.commit()
    if args.json:
        emit_json(record)
    else:
        print(summary)
        if written:
            print("  wrote " + ", ".join(str(p) for p in written))
    return 0

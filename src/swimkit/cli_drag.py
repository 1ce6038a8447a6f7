"""``swimkit drag``: RFT drag on a static body, or the granular coefficients that fit measured drags.

``add_arguments(parser)`` and ``run(args) -> int`` (the lead moves this module into the CLI
package). Without ``--data``: the predicted force for each ``--direction`` at ``--speed`` and
``--shape``. With ``--data FILE.csv`` (columns ``alpha1_deg, alpha2_deg, direction_deg,
speed_m_s, drag_x_N, drag_y_N[, torque_Nm]``): the fitted ``C_S, C_F, gamma0`` (``--fit-lift``:
and ``C_L``) with 95 % confidence intervals; ``--out FILE.toml`` writes them as a preset.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from .errors import InputError


def _floats(text: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(s) for s in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in vals):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got {text!r}")
    return vals


_floats.__name__ = "number list"


def _speed(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0 < v < float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0 m/s, got {text!r}")
    return v


def add_arguments(p: argparse.ArgumentParser) -> None:
    from .cli import _add_swimmer_options

    _add_swimmer_options(p)
    p.set_defaults(medium="granular")
    g = p.add_argument_group("drag test")
    g.add_argument("--shape", type=_floats, default=(0.0, 0.0), metavar="A1,A2",
                   help="joint angles of the static body in degrees (default 0,0: straight)")
    g.add_argument("--direction", type=_floats, default=(0.0, 45.0, 90.0), metavar="DEG[,DEG...]",
                   help="directions of motion in the body frame in degrees, 0 = head first, 90 = toward +y "
                        "(default 0,45,90)")
    g.add_argument("--speed", type=_speed, default=0.01, metavar="M_PER_S", help="drag speed in m/s (default 0.01)")
    g.add_argument("--data", default=None, metavar="FILE.csv",
                   help="measured drags to fit the granular coefficients to (columns alpha1_deg, alpha2_deg, "
                        "direction_deg, speed_m_s, drag_x_N, drag_y_N[, torque_Nm]; drag = force of the medium "
                        "on the body, body-frame axes) (path)")
    g.add_argument("--fit-lift", action="store_true", help="with --data: also fit the lift-like term C_L")
    p.add_argument("--out", default=None, metavar="FILE.toml", help="with --data: write the fitted medium as a preset (path)")
    p.add_argument("--json", action="store_true", help="print one JSON object (keys documented in README)")
    p.add_argument("--force", action="store_true", help="overwrite an existing --out file")


def run(args) -> int:
    import numpy as np

    from .analysis.drag import fit_granular, predict_drag, read_drag_csv
    from .cli import _swimmer
    from .provenance import provenance, to_json

    body, medium = _swimmer(args).build()
    if len(args.shape) != body.n_joints:
        raise InputError(f"--shape needs {body.n_joints} angles, got {len(args.shape)}")
    out = Path(args.out) if args.out else None
    if out is not None:
        if args.data is None:
            raise InputError("--out applies only with --data (it writes the fitted medium)")
        if out.suffix.lower() != ".toml":
            raise InputError(f"--out must end in .toml, got {out.name!r}")
        if not out.parent.is_dir():
            raise InputError(f"--out: directory {out.parent} does not exist")
        if out.exists() and not args.force:
            raise InputError(f"{out} exists; use --force to overwrite")
    if args.data is None:
        d = predict_drag(body, medium, np.radians(args.shape), np.radians(args.direction), args.speed)
        rows = [{"alpha_deg": list(args.shape), "direction_deg": float(b), "speed_m_s": float(args.speed),
                 "drag_x_N": float(f[0]), "drag_y_N": float(f[1]), "torque_Nm": float(tq),
                 "resistance_N": float(r), "lateral_N": float(la)}
                for b, f, tq, r, la in zip(args.direction, d.force, d.torque, d.resistance, d.lateral)]
        record = {"rows": rows, "medium": medium.describe(), "body": body.describe(),
                  "provenance": provenance(command="drag", body=body, medium=medium)}
        if args.json:
            print(to_json(record, stamp=True))
        else:
            print(f"drag on a static body ({body.describe()['n_links']} links, shape {list(args.shape)} deg) in "
                  f"{getattr(medium, 'name', 'the medium')} at {args.speed:g} m/s (force of the medium, body frame):")
            for r in rows:
                print(f"  direction {r['direction_deg']:6.1f} deg: F = ({r['drag_x_N']:+.4f}, {r['drag_y_N']:+.4f}) N,"
                      f" resistance {r['resistance_N']:.4f} N, torque {r['torque_Nm']:+.5f} N m")
        return 0
    from .media.granular import GranularMedium

    if not isinstance(medium, GranularMedium):
        raise InputError("--data fits granular coefficients: use --medium granular")
    data = read_drag_csv(args.data)
    fit = fit_granular(body, data, start=medium, fit_C_L=args.fit_lift)
    record = {**fit.record(), "medium": fit.medium.describe(), "data": str(args.data),
              "provenance": provenance(command="drag", body=body, start=medium, data=str(args.data))}
    if out is not None:
        from .analysis.preset_file import write_preset

        write_preset(out, medium=fit.medium, note=f"granular coefficients fitted to {args.data} by swimkit drag",
                     fit=fit.record(), force=args.force)
        record["written"] = str(out)
    if args.json:
        print(to_json(record, stamp=True))
    else:
        ci = fit.confidence_interval()
        print(f"granular coefficients fitted to {fit.n_rows} drag(s) in {args.data} (95 % intervals):")
        for n in fit.names:
            unit, k = ("deg", math.degrees(1)) if n == "gamma0" else ("N/m", 1.0)
            print(f"  {n:6s} = {k * fit.values[n]:.4g} {unit}  [{k * ci[n][0]:.4g}, {k * ci[n][1]:.4g}]")
        print(f"  residual RMS {fit.residual_rms_N:.4g} N")
        if out is not None:
            print(f"wrote {out}")
    return 0

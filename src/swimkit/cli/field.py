"""``swimkit field``: the connection and height functions on a shape grid (netCDF + figure)."""

from __future__ import annotations

import argparse

from . import options as opt
from .common import FIGURE_SUFFIXES, emit_json, use_agg
from .outputs import Outputs
from .progress import for_args
from .types import integer_in, number_in, range_text

NAME = "field"
HELP = "connection and height functions on a shape grid (netCDF + figure)"
DESCRIPTION = ("Compute the local connection A (xi = A alpha_dot) and the height functions on a square shape "
               "grid; write them as netCDF and optionally a Fig. 3 style figure.")
GRID = integer_in(3, 2001)
RANGE = number_in(0.0, 179.0, "deg")

#: Rough cost of one grid point on this project's reference machine (2 cores), s, per element of
#: the body (12 per link, 3 links and a head of 1 by default: 37), for the estimate printed before
#: large fields (measured: 101 x 101 granular in 0.34 s, viscous in 0.015 s).
SECONDS_PER_POINT_ELEMENT = {"granular": 0.34 / (101 * 101 * 37), "viscous": 0.015 / (101 * 101 * 37)}
#: Bytes per grid point of the netCDF file (connection 6, curl 3, bracket 3, nonlinearity 1, float64).
BYTES_PER_POINT = 13 * 8
#: Estimates above these are printed before the work starts.
ESTIMATE_SECONDS, ESTIMATE_BYTES = 20.0, 200e6


def add_arguments(p: argparse.ArgumentParser) -> None:
    opt.add_medium_body(p)
    g = p.add_argument_group("shape grid")
    g.add_argument("--grid", type=GRID, default=None, metavar="N",
                   help=f"grid points per joint axis, a count {range_text(GRID)} (default 101 viscous, 61 granular)")
    g.add_argument("--range", type=RANGE, default=90.0, metavar="DEG", dest="range_deg",
                   help=f"half-width of the square shape grid, {range_text(RANGE)} (default 90)")
    opt.add_output(p, out="FILE.nc", out_required=True, out_help="netCDF output file (path, .nc)")
    p.add_argument("--plot", default=None, metavar="FILE.png",
                   help="also write the figure here (path; .png, .pdf or .svg)")


def estimate(config) -> tuple[float, float]:
    """``(seconds, bytes)`` a field of ``config`` will take, roughly (for the notice before large fields)."""
    body = config.swimmer.build_body()
    n = config.grid_points
    elements = body.n_links * body.elements_per_link + body.head_elements
    return (n * n * elements * SECONDS_PER_POINT_ELEMENT[config.swimmer.medium], n * n * BYTES_PER_POINT)


def run(args) -> int:
    from ..experiments import field_figure

    opt.refuse_inapplicable(args, opt.medium_rules())
    outputs = Outputs(args.force)
    out = outputs.file(args.out, "--out", (".nc",))
    plot = outputs.file(args.plot, "--plot", FIGURE_SUFFIXES) if args.plot else None
    config = field_figure.FieldFigureConfig(swimmer=opt.swimmer(args), grid=args.grid, range_deg=args.range_deg)
    progress = for_args(args, NAME)
    seconds, size = estimate(config)
    n = config.grid_points
    if seconds > ESTIMATE_SECONDS or size > ESTIMATE_BYTES:
        progress.note(f"a {n} x {n} {config.swimmer.medium} field takes about {seconds:.0f} s on 2 cores and "
                      f"writes about {size / 1e6:.0f} MB")
    with outputs:
        progress.stage(f"{n} x {n} {config.swimmer.medium} field", n, unit="row")
        result = field_figure.run(config, progress=progress)
        progress.close_stage()
        result.field.to_netcdf(str(outputs.path(out)))
        if plot is not None:
            use_agg()
            field_figure.save_figure(result, outputs.path(plot))
        written = outputs.commit()
    if args.json:
        emit_json({**result.summary(), "files": [str(p) for p in written], "provenance": result.field.provenance})
    else:
        print(f"field {n}x{n} over +-{args.range_deg:g} deg in {result.elapsed_s:.2f} s; wrote "
              + ", ".join(str(p) for p in written))
    return 0

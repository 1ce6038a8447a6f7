"""First-order predictions of a closed loop in every body frame, side by side.

For a loop in shape space (a prescribed gait, or the emergent loop of a compliant run) and its
exact net motion in the body's base frame, :func:`loop_predictions` gives, in each frame of
:data:`FRAME_NAMES` (``average`` and ``middle``, the body's own frames, and ``optimal``, the
minimum-perturbation coordinates of :mod:`swimkit.mechanics.frames` computed on the grid):

* the exact net motion seen in that frame (the base frame's conjugated by the frame offset at the
  loop's start shape: the same distance and rotation, its direction in the new frame);
* the linearised height-function predictions: area integrals of the curl and of the total
  curvature of the linearised connection (for granular media, the least-squares linear fit);
* the line integral of that connection (equal to the curl's area integral by Stokes, to the
  grid's accuracy);
* the direction-aware prediction: the line integral of the exact body velocity from the
  direction grid :class:`~swimkit.mechanics.directional.DirectionalField`, the first-order
  prediction of record in rate-independent media.

Units: SI (m, rad) inside; :meth:`FramePrediction.row` gives BL.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..gaits.base import Gait
from ..geometry import se2
from ..geometry.body import Body
from ..media.base import Medium
from .directional import DirectionalField, compute_directional_field
from .displacement import area_integral, line_integral
from .fields import ConnectionField, ShapeGrid, compute_field
from .frames import conjugate, offset_at, to_optimal_frame

FRAME_NAMES = ("average", "middle", "optimal")


@dataclass(frozen=True)
class FrameFields:
    """The connection field and the direction grid of one frame on one shape grid."""

    frame: str
    field: ConnectionField
    directional: DirectionalField


@dataclass(frozen=True)
class FramePrediction:
    """Net motion per cycle of one loop in one frame (m, m, rad), exact and first order."""

    frame: str
    exact: np.ndarray
    curl: np.ndarray
    total_curvature: np.ndarray
    line: np.ndarray
    direction_aware: np.ndarray

    def row(self, body_length: float) -> dict:
        """The forward components in BL (the JSON of ``predictions_by_frame``)."""
        bl = body_length
        return {"exact_displacement_per_cycle_bl": float(self.exact[0] / bl),
                "height_function_prediction_bl": float(self.curl[0] / bl),
                "total_curvature_prediction_bl": float(self.total_curvature[0] / bl),
                "line_integral_prediction_bl": float(self.line[0] / bl),
                "direction_aware_prediction_bl": float(self.direction_aware[0] / bl)}


def base_body(body: Body) -> Body:
    """The body in the average frame (the base of the optimal frame)."""
    return body if body.frame == "average" else replace(body, frame="average")


def frame_fields(body: Body, medium: Medium, grid: ShapeGrid, frames=FRAME_NAMES,
                 average: ConnectionField | None = None) -> dict[str, FrameFields]:
    """:class:`FrameFields` of each frame in ``frames`` on ``grid`` (``average``: a precomputed
    average-frame field on that grid, reused)."""
    base = base_body(body)
    out: dict[str, FrameFields] = {}
    need_average = "average" in frames or "optimal" in frames
    if need_average:
        fld = average if average is not None else compute_field(base, medium, grid)
        out["average"] = FrameFields("average", fld, compute_directional_field(base, medium, grid))
    if "middle" in frames:
        mid = replace(body, frame="middle")
        out["middle"] = FrameFields("middle", compute_field(mid, medium, grid),
                                    compute_directional_field(mid, medium, grid))
    if "optimal" in frames:
        avg = out["average"]
        opt = to_optimal_frame(avg.field)
        out["optimal"] = FrameFields("optimal", opt, avg.directional.in_frame(opt.frame_offset, "optimal"))
    return {k: out[k] for k in frames}


def frame_offset_at(body: Body, fields: FrameFields, alpha: np.ndarray) -> np.ndarray:
    """Offset (3,) of ``fields.frame`` from the average frame at the shape ``alpha`` (2,):
    from the body's geometry for the middle frame, the stored offset for the optimal frame."""
    if fields.frame == "average":
        return np.zeros(3)
    if fields.frame == "middle":
        avg = base_body(body).geometry(np.asarray(alpha, float)[None]).frame_pose[0]
        mid = replace(body, frame="middle").geometry(np.asarray(alpha, float)[None]).frame_pose[0]
        return se2.relative(avg, mid)
    return offset_at(fields.field, np.asarray(alpha, float))


def loop_predictions(body: Body, fields: FrameFields, gait: Gait, exact_average: np.ndarray, n_t: int = 96,
                     n_r: int = 10, n_line: int = 256) -> FramePrediction:
    """Predictions of ``gait`` in ``fields.frame`` and its exact net motion there, from the exact
    net motion ``exact_average`` (3,) in the average frame (module docstring)."""
    a0 = gait.shape(np.zeros(1))[0]
    fld = fields.field
    return FramePrediction(
        frame=fields.frame,
        exact=conjugate(np.asarray(exact_average, float), frame_offset_at(body, fields, a0)),
        curl=area_integral(fld.interpolator("curl"), gait, n_t, n_r),
        total_curvature=area_integral(fld.interpolator("total_curvature"), gait, n_t, n_r),
        line=line_integral(fld.connection_interpolator(), gait, n_line),
        direction_aware=fields.directional.line_integral(gait, n_line))


def by_frame(body: Body, fields: dict[str, FrameFields], gait: Gait, exact_average: np.ndarray, **kwargs
             ) -> dict[str, FramePrediction]:
    """:func:`loop_predictions` in every frame of ``fields``."""
    return {name: loop_predictions(body, f, gait, exact_average, **kwargs) for name, f in fields.items()}

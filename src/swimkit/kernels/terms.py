"""Force terms beyond the medium, as generalised forces on ``q = (xi, alpha_dot)``.

A term sees the world pose ``g`` of the body frame, the velocity ``q`` and the time, and adds
its generalised force
``value`` (P,) (N, N, N m, then N m per joint), its Jacobian in ``q`` at fixed pose and shape
``jq`` (P, P) and its Jacobian in the pose ``jg`` (P, 3) (per m, m, rad). Kinds (parameters,
SI):

* TERM_WORLD_FORCE ``(F_x, F_y, M_z)``: a constant force (N) in world axes applied at the body
  frame's origin and a torque (N m); a tow.
* TERM_TETHER ``(k, x_a, y_a)``: a linear spring (N/m) pulling the body frame's origin toward the
  world point ``(x_a, y_a)`` (m).
"""

from __future__ import annotations

import math

from numba import njit

from .bundles import TERM_TETHER, TERM_WORLD_FORCE


@njit(cache=True, error_model="numpy")
def add_terms(kinds, params, g, q, time, value, jq, jg):
    """Add every term's (``kinds`` (T,), ``params`` (T, TERM_PARAMS)) generalised force and
    Jacobians to ``value``, ``jq``, ``jg``."""
    c = math.cos(g[2])
    s = math.sin(g[2])
    for k in range(kinds.shape[0]):
        kind = kinds[k]
        if kind == TERM_WORLD_FORCE or kind == TERM_TETHER:
            if kind == TERM_WORLD_FORCE:
                fx, fy, mz = params[k, 0], params[k, 1], params[k, 2]
            else:
                stiff = params[k, 0]
                fx = -stiff * (g[0] - params[k, 1])
                fy = -stiff * (g[1] - params[k, 2])
                mz = 0.0
                # d F_body / d (x, y) = -k R^T
                jg[0, 0] += -stiff * c
                jg[0, 1] += -stiff * s
                jg[1, 0] += stiff * s
                jg[1, 1] += -stiff * c
            fbx = c * fx + s * fy
            fby = -s * fx + c * fy
            value[0] += fbx
            value[1] += fby
            value[2] += mz
            jg[0, 2] += fby
            jg[1, 2] += -fbx

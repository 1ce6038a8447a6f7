"""Force terms beyond the medium, as generalised forces on ``q = (xi, alpha_dot)``.

A term sees the world pose ``g`` of the body frame, the body-frame element geometry and the time
and adds its generalised force ``value`` (P,) (N, N, N m, then N m per joint), its Jacobian in
``q`` at fixed pose and shape ``jq`` (P, P) and its Jacobian in the pose ``jg`` (P, 3) (per m,
m, rad). Kinds (parameters, SI):

* TERM_WORLD_FORCE ``(F_x, F_y, M_z)``: a constant force (N) in world axes applied at the body
  frame's origin and a torque (N m); a tow.
* TERM_TETHER ``(k, x_a, y_a)``: a linear spring (N/m) pulling the body frame's origin toward the
  world point ``(x_a, y_a)`` (m).
"""

from __future__ import annotations

import math

from numba import njit

from .bundles import TERM_TETHER, TERM_WORLD_FORCE


@njit(cache=True)
def add_terms(terms, g, pos, jac, ds, q, time, value, jq, jg):
    """Add every term's generalised force and Jacobians to ``value``, ``jq``, ``jg``."""
    c = math.cos(g[2])
    s = math.sin(g[2])
    for k in range(terms.kinds.shape[0]):
        kind = terms.kinds[k]
        p = terms.params[k]
        if kind == TERM_WORLD_FORCE or kind == TERM_TETHER:
            if kind == TERM_WORLD_FORCE:
                fx, fy, mz = p[0], p[1], p[2]
            else:
                fx = -p[0] * (g[0] - p[1])
                fy = -p[0] * (g[1] - p[2])
                mz = 0.0
                # d F_body / d (x, y) = -k R^T
                jg[0, 0] += -p[0] * c
                jg[0, 1] += -p[0] * s
                jg[1, 0] += p[0] * s
                jg[1, 1] += -p[0] * c
            fbx = c * fx + s * fy
            fby = -s * fx + c * fy
            value[0] += fbx
            value[1] += fby
            value[2] += mz
            jg[0, 2] += fby
            jg[1, 2] += -fbx

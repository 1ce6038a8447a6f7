"""Force terms beyond the medium, as generalised forces on ``q = (xi, alpha_dot)``.

A term sees the world pose ``g`` of the body frame, the velocity ``q``, the time and the geometry
of the current shape (per segment, :mod:`.geometry`), and adds its generalised force ``value``
(P,) (N, N, N m, then N m per joint), its Jacobian in ``q`` at fixed pose and shape ``jq``
(P, P), its Jacobian in the pose ``jg`` (P, 3) (per m, m, rad) and its Jacobian in the shape
``ja`` (P, nj) (per rad). Kinds (parameters, SI):

* TERM_WORLD_FORCE ``(F_x, F_y, M_z)``: a constant force (N) in world axes applied at the body
  frame's origin and a torque (N m); a tow.
* TERM_TETHER ``(k, x_a, y_a)``: a linear spring (N/m) pulling the body frame's origin toward the
  world point ``(x_a, y_a)`` (m).
* TERM_PILLARS, one row per pillar, ``(x_c, y_c, R, k, a, mu, v_eps, cap)``: a rigid vertical
  cylinder of centre ``(x_c, y_c)`` m and radius ``R`` m against every link taken as a capsule
  (its axis segment, radius ``d/2`` the body's half diameter). Penetration
  ``p = R + d/2 - dist(c, segment)``; normal force ``f_n = k p^2 / (2 a)`` for ``0 < p <= a``,
  ``k (p - a/2)`` beyond (N/m, m); regularised Coulomb friction
  ``f_t = -mu f_n v_s / sqrt(v_s^2 + v_eps^2)`` with ``v_s`` the sliding speed of the body's
  surface point in contact (m/s). ``cap`` (m): the step cap of the time loop near a pillar
  (:func:`pillar_gap`, :mod:`.stepper`). The force acts at the closest point of the axis moved
  ``d/2`` toward the centre; its velocity map is the segment's affine map (the medium's). The
  Jacobians keep the stiffness (``d f_n / d p``) and friction (``d f_t / d v_s``) parts and omit
  the turning of the contact normal (relative size ``p / (R + d/2)``, about 2% at 1 mm): Newton
  converges on the residual, not on the Jacobian.
"""

from __future__ import annotations

import math

from numba import njit

from .bundles import TERM_PILLARS, TERM_TETHER, TERM_WORLD_FORCE


@njit(cache=True, error_model="numpy", inline="always")
def contact_law(p, k, a):
    """Smooth-onset penalty: ``(f_n N, d f_n / d p N/m)`` at penetration ``p`` m."""
    if p <= 0.0:
        return 0.0, 0.0
    if p <= a:
        return k * p * p / (2.0 * a), k * p / a
    return k * (p - 0.5 * a), k


@njit(cache=True, error_model="numpy", inline="always")
def closest_on_link(cx, cy, r0x, r0y, tx, ty, L):
    """Closest point of the segment ``r0 + u t``, ``0 <= u <= L``, to ``(cx, cy)``: ``(u, wx, wy,
    dist)`` with ``w = c - closest point``."""
    u = (cx - r0x) * tx + (cy - r0y) * ty
    if u < 0.0:
        u = 0.0
    elif u > L:
        u = L
    wx = cx - (r0x + u * tx)
    wy = cy - (r0y + u * ty)
    return u, wx, wy, math.sqrt(wx * wx + wy * wy)


@njit(cache=True, error_model="numpy")
def pillar_term(prm, g, c, s, q, value, jq, jg, ja, seg, frame, n_links, L, rr):
    """Add one pillar's contact with every link (parameters ``prm`` (TERM_PARAMS,), module
    docstring). Returns the largest penetration, m (negative: the smallest gap)."""
    npar = value.shape[0]
    xc, yc, R, k, a, mu, ve = prm[0], prm[1], prm[2], prm[3], prm[4], prm[5], prm[6]
    # the centre in body-frame axes
    dx = xc - g[0]
    dy = yc - g[1]
    cbx = c * dx + s * dy
    cby = -s * dx + c * dy
    reach = R + rr
    worst = -1e300
    for sg in range(n_links):
        r0x, r0y, tx, ty = frame[sg, 0], frame[sg, 1], frame[sg, 2], frame[sg, 3]
        u, wx, wy, dist = closest_on_link(cbx, cby, r0x, r0y, tx, ty, L)
        p = reach - dist
        if p > worst:
            worst = p
        if p <= 0.0:
            continue
        if dist > 1e-12:
            nx = wx / dist
            ny = wy / dist
        else:  # the centre on the axis: push along the segment's normal
            nx = -ty
            ny = tx
        # the normal's components in the segment's (t, n) basis; the contact point (u_c, w_c)
        at = nx * tx + ny * ty
        an = -nx * ty + ny * tx
        uc = u + rr * at
        wc = rr * an
        fn, dfn = contact_law(p, k, a)
        # G^T nu and G^T tau at the contact point: gt - w_c gn1 along t, gn0 + u_c gn1 along n;
        # tau = nu turned by +90 degrees, (tau_t, tau_n) = (-an, at)
        vs = 0.0
        for pp in range(npar):
            gtc = seg[0, sg, pp] - wc * seg[2, sg, pp]
            gnc = seg[1, sg, pp] + uc * seg[2, sg, pp]
            vs += (-an * gtc + at * gnc) * q[pp]
        den = math.sqrt(vs * vs + ve * ve)
        phi = vs / den
        dphi = ve * ve / (den * den * den)
        # d p / d g: the world normal (x, y) and the turning of the centre seen from the body
        dpx = c * nx - s * ny
        dpy = s * nx + c * ny
        dpt = -(nx * cby - ny * cbx)
        for pp in range(npar):
            gtc = seg[0, sg, pp] - wc * seg[2, sg, pp]
            gnc = seg[1, sg, pp] + uc * seg[2, sg, pp]
            gnu = at * gtc + an * gnc
            gtau = -an * gtc + at * gnc
            value[pp] += -fn * gnu - mu * fn * phi * gtau
            fp = dfn * (gnu + mu * phi * gtau)  # d value / d p = -fp
            jg[pp, 0] -= fp * dpx
            jg[pp, 1] -= fp * dpy
            jg[pp, 2] -= fp * dpt
            for qq in range(npar):
                gtc2 = seg[0, sg, qq] - wc * seg[2, sg, qq]
                gnc2 = seg[1, sg, qq] + uc * seg[2, sg, qq]
                gtau2 = -an * gtc2 + at * gnc2
                jq[pp, qq] -= mu * fn * dphi * gtau * gtau2
                if qq >= 3:  # d p / d alpha_j = G^T nu (shape column): the point moves toward c
                    gnu2 = at * gtc2 + an * gnc2
                    ja[pp, qq - 3] -= fp * gnu2
    return worst


@njit(cache=True, error_model="numpy")
def add_terms(kinds, params, g, q, time, value, jq, jg, ja, seg, frame, n_links, L, rr):
    """Add every term's (``kinds`` (T,), ``params`` (T, TERM_PARAMS)) generalised force and
    Jacobians to ``value``, ``jq``, ``jg``, ``ja`` on the geometry ``seg``, ``frame`` of the
    current shape (``n_links`` links of length ``L`` m, half diameter ``rr`` m). Returns the
    largest pillar penetration, m (negative: the smallest gap; -1e300 without pillars)."""
    c = math.cos(g[2])
    s = math.sin(g[2])
    worst = -1e300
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
        elif kind == TERM_PILLARS:
            p = pillar_term(params[k], g, c, s, q, value, jq, jg, ja, seg, frame, n_links, L, rr)
            if p > worst:
                worst = p
    return worst


@njit(cache=True, error_model="numpy")
def pillar_gap(kinds, params, g, frame, n_links, L, rr):
    """``(gap m, cap m)``: the smallest distance between a link's capsule and a pillar at pose
    ``g`` on the geometry ``frame`` (negative: penetration; 1e300 without pillars), and the step
    cap of the pillar rows (0 without)."""
    c = math.cos(g[2])
    s = math.sin(g[2])
    gap = 1e300
    cap = 0.0
    for k in range(kinds.shape[0]):
        if kinds[k] != TERM_PILLARS:
            continue
        cap = params[k, 7]
        dx = params[k, 0] - g[0]
        dy = params[k, 1] - g[1]
        cbx = c * dx + s * dy
        cby = -s * dx + c * dy
        for sg in range(n_links):
            u, wx, wy, dist = closest_on_link(cbx, cby, frame[sg, 0], frame[sg, 1], frame[sg, 2], frame[sg, 3], L)
            d = dist - params[k, 2] - rr
            if d < gap:
                gap = d
    return gap, cap

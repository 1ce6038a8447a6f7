"""The link chain in the body frame, written once: element midpoints, tangents and velocity maps.

Conventions (the friendly :class:`swimkit.geometry.body.Body` documents them in full): link 1 is
the head; joint i sits between links i and i + 1 and ``alpha_i`` turns link i + 1 relative to link
i (CCW); each link's unit vector points from its tail end to its head end; the optional T head is
a segment of length ``diameter`` centred on the free end of link 1, perpendicular to it. Body
frame ``average``: origin at the mean of the link centres, angle the mean of the link angles;
``middle``: the centre and angle of link ``n_links // 2 + 1``. Elements are link (and head)
pieces of equal length evaluated at their midpoints.

For generalised velocity ``q = (xi_x, xi_y, xi_theta, alpha_dot_1, ...)`` an element moves with
``v_e = G_e q``, ``G_e = [I, r_e^perp, d r_e / d alpha]`` in body-frame axes.

Segments. The elements lie on straight segments (the links, then the head), element e at
``r_e = r0_s + u_e t_s`` on segment s with tangent ``t_s`` and normal ``n_s = t_s^perp``. Then
``G_e^T t_s`` is the same for every element of the segment and ``G_e^T n_s`` is affine in
``u_e``: ``G^T t = gt_s``, ``G^T n = gn0_s + u_e gn1_s``, with ``gn1_s = (0, 0, 1, [joint j
turns segment s] - d phi / d alpha_j)``. :func:`chain_geometry` computes these per segment
(``seg`` (3, S, P): gt, gn0, gn1; ``frame`` (S, 4): r0_s, t_s); the balance sums over the
elements of a segment with them, and :func:`element_geometry` expands them per element.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .bundles import FRAME_MIDDLE


@njit(cache=True)
def n_elements(body):
    """Number of RFT elements."""
    return body.n_links * body.elements_per_link + (body.head_elements if body.head else 0)


@njit(cache=True)
def n_segments(body):
    """Number of straight segments (the links, then the head)."""
    return body.n_links + (1 if body.head else 0)


@njit(cache=True)
def element_lengths(body):
    """Length of every element (E,), m: link elements first, then the head's."""
    ne = n_elements(body)
    ds = np.empty(ne)
    nl, nel = body.n_links, body.elements_per_link
    for i in range(nl * nel):
        ds[i] = body.link_length / nel
    if body.head:
        for m in range(body.head_elements):
            ds[nl * nel + m] = body.diameter / body.head_elements
    return ds


@njit(cache=True)
def element_offsets(body):
    """Position ``u_e`` (E,) m of every element's midpoint along its segment: from the link's tail
    end (link elements), from the head's centre (head elements)."""
    ne = n_elements(body)
    out = np.empty(ne)
    nl, nel, nh = body.n_links, body.elements_per_link, body.head_elements
    L, D = body.link_length, body.diameter
    for i in range(nl):
        for mm in range(nel):
            out[i * nel + mm] = (mm + 0.5) * L / nel
    if body.head:
        for mm in range(nh):
            out[nl * nel + mm] = (mm + 0.5) / nh * D - D / 2
    return out


@njit(cache=True)
def segment_starts(body):
    """First element of every segment and the element count, (S + 1,) int64."""
    ns = n_segments(body)
    out = np.empty(ns + 1, dtype=np.int64)
    nl, nel = body.n_links, body.elements_per_link
    for i in range(nl + 1):
        out[i] = i * nel
    if body.head:
        out[ns] = nl * nel + body.head_elements
    return out


# rows of the chain's scratch ``chain`` (8, n_links + 1); ``dchain`` (2, n_links + 1, nj) holds
# d p_k / d alpha_j (x, then y)
_THETA, _EX, _EY, _PX, _PY, _DOX, _DOY, _DPHI = 0, 1, 2, 3, 4, 5, 6, 7


@njit(cache=True, error_model="numpy")
def chain_geometry(alpha, body, chain, dchain, backbone, frame_pose, seg, frame):
    """Fill the geometry of one shape ``alpha`` (nj,) rad (nothing is allocated).

    Outputs (body-frame axes): ``backbone`` (n_links + 1, 2) joint points from head tip to tail
    tip, m; ``frame_pose`` (3,) the body frame's pose (x, y, theta) in the chain frame (link 1
    along +x, joint 1 at the origin); per segment s (the module docstring): ``seg[0, s]`` = gt,
    ``seg[1, s]`` = gn0, ``seg[2, s]`` = gn1 (3 + nj,) and ``frame[s]`` = (r0_x, r0_y, t_x, t_y).
    Scratch: ``chain`` (8, n_links + 1), ``dchain`` (2, n_links + 1, nj).
    """
    nl, head = body.n_links, body.head
    L = body.link_length
    nj = nl - 1
    chain[_THETA, 0] = 0.0
    for i in range(1, nl):
        chain[_THETA, i] = chain[_THETA, i - 1] + alpha[i - 1]
    for i in range(nl):
        chain[_EX, i] = math.cos(chain[_THETA, i])
        chain[_EY, i] = math.sin(chain[_THETA, i])
    # joint points p_0 (head tip) .. p_N (tail tip), p_k = p_{k-1} - L e_{k-1}, and d p_k / d alpha_j
    chain[_PX, 0] = L
    chain[_PY, 0] = 0.0
    for j in range(nj):
        dchain[0, 0, j] = 0.0
        dchain[1, 0, j] = 0.0
    cx = 0.0
    cy = 0.0
    for k in range(1, nl + 1):
        i = k - 1
        cx += chain[_EX, i]
        cy += chain[_EY, i]
        chain[_PX, k] = L - L * cx
        chain[_PY, k] = -L * cy
        for j in range(nj):
            dchain[0, k, j] = dchain[0, k - 1, j]
            dchain[1, k, j] = dchain[1, k - 1, j]
            if j < i:  # link i turns with joint j
                dchain[0, k, j] += L * chain[_EY, i]
                dchain[1, k, j] -= L * chain[_EX, i]
    # body frame (o, phi) in the chain frame and its shape derivatives
    ox = 0.0
    oy = 0.0
    phi = 0.0
    for j in range(nj):
        chain[_DOX, j] = 0.0
        chain[_DOY, j] = 0.0
        chain[_DPHI, j] = 0.0
    if body.frame == FRAME_MIDDLE:
        m = nl // 2
        ox = 0.5 * (chain[_PX, m] + chain[_PX, m + 1])
        oy = 0.5 * (chain[_PY, m] + chain[_PY, m + 1])
        phi = chain[_THETA, m]
        for j in range(nj):
            chain[_DOX, j] = 0.5 * (dchain[0, m, j] + dchain[0, m + 1, j])
            chain[_DOY, j] = 0.5 * (dchain[1, m, j] + dchain[1, m + 1, j])
            chain[_DPHI, j] = 1.0 if j < m else 0.0
    else:
        for i in range(nl):
            ox += 0.5 * (chain[_PX, i] + chain[_PX, i + 1])
            oy += 0.5 * (chain[_PY, i] + chain[_PY, i + 1])
            phi += chain[_THETA, i]
            for j in range(nj):
                chain[_DOX, j] += 0.5 * (dchain[0, i, j] + dchain[0, i + 1, j])
                chain[_DOY, j] += 0.5 * (dchain[1, i, j] + dchain[1, i + 1, j])
                if j < i:
                    chain[_DPHI, j] += 1.0
        ox /= nl
        oy /= nl
        phi /= nl
        for j in range(nj):
            chain[_DOX, j] /= nl
            chain[_DOY, j] /= nl
            chain[_DPHI, j] /= nl
    frame_pose[0] = ox
    frame_pose[1] = oy
    frame_pose[2] = phi
    c = math.cos(phi)
    s = math.sin(phi)
    for k in range(nl + 1):
        wx = chain[_PX, k] - ox
        wy = chain[_PY, k] - oy
        backbone[k, 0] = c * wx + s * wy
        backbone[k, 1] = -s * wx + c * wy
    for i in range(nl + (1 if head else 0)):
        is_head = i == nl
        if is_head:  # centred on the head tip p_0, along e_0^perp; turns with no joint
            kx = chain[_PX, 0]
            ky = chain[_PY, 0]
            tx0 = -chain[_EY, 0]
            ty0 = chain[_EX, 0]
        else:  # from the tail end p_{i+1} of link i, along e_i
            kx = chain[_PX, i + 1]
            ky = chain[_PY, i + 1]
            tx0 = chain[_EX, i]
            ty0 = chain[_EY, i]
        wx = kx - ox
        wy = ky - oy
        rx = c * wx + s * wy
        ry = -s * wx + c * wy
        tx = c * tx0 + s * ty0
        ty = -s * tx0 + c * ty0
        frame[i, 0] = rx
        frame[i, 1] = ry
        frame[i, 2] = tx
        frame[i, 3] = ty
        # rigid columns: G^T t = (t, r0 x t); G^T n = (n, r0 . t) + u (0, 0, 1)
        seg[0, i, 0] = tx
        seg[0, i, 1] = ty
        seg[0, i, 2] = -ry * tx + rx * ty
        seg[1, i, 0] = -ty
        seg[1, i, 1] = tx
        seg[1, i, 2] = ry * ty + rx * tx
        seg[2, i, 0] = 0.0
        seg[2, i, 1] = 0.0
        seg[2, i, 2] = 1.0
        for j in range(nj):
            # dr/dalpha_j = R^T (dp - do) - dphi_j r^perp + u ([j turns s] - dphi_j) n
            if is_head:
                dxx = 0.0
                dxy = 0.0
                turns = 0.0
            else:
                dxx = dchain[0, i + 1, j]
                dxy = dchain[1, i + 1, j]
                turns = 1.0 if j < i else 0.0
            wx = dxx - chain[_DOX, j]
            wy = dxy - chain[_DOY, j]
            dphi = chain[_DPHI, j]
            jx = (c * wx + s * wy) + ry * dphi
            jy = (-s * wx + c * wy) - rx * dphi
            seg[0, i, 3 + j] = jx * tx + jy * ty
            seg[1, i, 3 + j] = -jx * ty + jy * tx
            seg[2, i, 3 + j] = turns - dphi


@njit(cache=True, error_model="numpy")
def element_geometry(seg, frame, offsets, starts, pos, tan, jac):
    """Per-element midpoints ``pos`` (E, 2), tangents ``tan`` (E, 2) and velocity maps ``jac``
    (E, 2, P) of the segments of :func:`chain_geometry` (``offsets`` the elements' ``u_e``,
    ``starts`` the segments' first elements)."""
    nseg, npar = seg.shape[1], seg.shape[2]
    for sg in range(nseg):
        rx0, ry0, tx, ty = frame[sg, 0], frame[sg, 1], frame[sg, 2], frame[sg, 3]
        for e in range(starts[sg], starts[sg + 1]):
            u = offsets[e]
            rx = rx0 + u * tx
            ry = ry0 + u * ty
            pos[e, 0] = rx
            pos[e, 1] = ry
            tan[e, 0] = tx
            tan[e, 1] = ty
            jac[e, 0, 0] = 1.0
            jac[e, 0, 1] = 0.0
            jac[e, 1, 0] = 0.0
            jac[e, 1, 1] = 1.0
            jac[e, 0, 2] = -ry
            jac[e, 1, 2] = rx
            for p in range(3, npar):  # G e_p = (G^T t) t + (G^T n) n
                vt = seg[0, sg, p]
                vn = seg[1, sg, p] + u * seg[2, sg, p]
                jac[e, 0, p] = vt * tx - vn * ty
                jac[e, 1, p] = vt * ty + vn * tx


@njit(cache=True, error_model="numpy")
def se2_step(g, w0, w1, th, out):
    """``out = g exp(w)``, ``w = (w0, w1, th)``, on SE(2) in (x, y, theta) coordinates (as
    swimkit.geometry.se2); ``out`` may not alias ``g``."""
    if abs(th) < 1e-6:
        a = 1.0 - th * th / 6.0
        b = th / 2.0 - th * th * th / 24.0
    else:
        a = math.sin(th) / th
        b = (1.0 - math.cos(th)) / th
    dx = a * w0 - b * w1
    dy = b * w0 + a * w1
    c = math.cos(g[2])
    s = math.sin(g[2])
    x = g[0] + c * dx - s * dy
    y = g[1] + s * dx + c * dy
    out[0] = x
    out[1] = y
    out[2] = g[2] + th

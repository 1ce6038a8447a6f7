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


# rows of the chain's scratch ``chain`` (8, n_links + 1); ``dchain`` (2, n_links + 1, nj) holds
# d p_k / d alpha_j (x, then y)
_THETA, _EX, _EY, _PX, _PY, _DOX, _DOY, _DPHI = 0, 1, 2, 3, 4, 5, 6, 7


@njit(cache=True, error_model="numpy", inline="always")
def chain_geometry(alpha, body, chain, dchain, pos, tan, backbone, frame_pose, gt, gn, gtT, gnT, jac, want_jac):
    """Fill the geometry of one shape ``alpha`` (nj,) rad (nothing is allocated).

    Outputs (body-frame axes): ``pos`` (E, 2) element midpoints, m; ``tan`` (E, 2) unit tangents;
    ``backbone`` (n_links + 1, 2) joint points from head tip to tail tip, m; ``frame_pose`` (3,)
    the body frame's pose (x, y, theta) in the chain frame (link 1 along +x, joint 1 at the
    origin); the projections ``gt = G^T t`` and ``gn = G^T n`` (E, 3 + nj) of the velocity maps
    ``G`` (``n`` the tangent turned by +90 degrees), also transposed into ``gtT``, ``gnT``
    (3 + nj, E); with ``want_jac`` the maps themselves, ``jac`` (E, 2, 3 + nj). Scratch:
    ``chain`` (8, n_links + 1), ``dchain`` (2, n_links + 1, nj).
    """
    nl, nel, nh, head = body.n_links, body.elements_per_link, body.head_elements, body.head
    L, D = body.link_length, body.diameter
    nj = nl - 1
    theta = chain[_THETA]
    ex = chain[_EX]
    ey = chain[_EY]
    px = chain[_PX]
    py = chain[_PY]
    dox = chain[_DOX]
    doy = chain[_DOY]
    dphi = chain[_DPHI]
    dpx = dchain[0]
    dpy = dchain[1]
    theta[0] = 0.0
    for i in range(1, nl):
        theta[i] = theta[i - 1] + alpha[i - 1]
    for i in range(nl):
        ex[i] = math.cos(theta[i])
        ey[i] = math.sin(theta[i])
    # joint points p_0 (head tip) .. p_N (tail tip), p_k = p_{k-1} - L e_{k-1}, and d p_k / d alpha_j
    px[0] = L
    py[0] = 0.0
    for j in range(nj):
        dpx[0, j] = 0.0
        dpy[0, j] = 0.0
    cx = 0.0
    cy = 0.0
    for k in range(1, nl + 1):
        i = k - 1
        cx += ex[i]
        cy += ey[i]
        px[k] = L - L * cx
        py[k] = -L * cy
        for j in range(nj):
            dpx[k, j] = dpx[k - 1, j]
            dpy[k, j] = dpy[k - 1, j]
            if j < i:  # link i turns with joint j
                dpx[k, j] += L * ey[i]
                dpy[k, j] -= L * ex[i]
    # body frame (o, phi) in the chain frame and its shape derivatives
    ox = 0.0
    oy = 0.0
    phi = 0.0
    for j in range(nj):
        dox[j] = 0.0
        doy[j] = 0.0
        dphi[j] = 0.0
    if body.frame == FRAME_MIDDLE:
        m = nl // 2
        ox = 0.5 * (px[m] + px[m + 1])
        oy = 0.5 * (py[m] + py[m + 1])
        phi = theta[m]
        for j in range(nj):
            dox[j] = 0.5 * (dpx[m, j] + dpx[m + 1, j])
            doy[j] = 0.5 * (dpy[m, j] + dpy[m + 1, j])
            dphi[j] = 1.0 if j < m else 0.0
    else:
        for i in range(nl):
            ox += 0.5 * (px[i] + px[i + 1])
            oy += 0.5 * (py[i] + py[i + 1])
            phi += theta[i]
            for j in range(nj):
                dox[j] += 0.5 * (dpx[i, j] + dpx[i + 1, j])
                doy[j] += 0.5 * (dpy[i, j] + dpy[i + 1, j])
                if j < i:
                    dphi[j] += 1.0
        ox /= nl
        oy /= nl
        phi /= nl
        for j in range(nj):
            dox[j] /= nl
            doy[j] /= nl
            dphi[j] /= nl
    frame_pose[0] = ox
    frame_pose[1] = oy
    frame_pose[2] = phi
    c = math.cos(phi)
    s = math.sin(phi)
    for k in range(nl + 1):
        wx = px[k] - ox
        wy = py[k] - oy
        backbone[k, 0] = c * wx + s * wy
        backbone[k, 1] = -s * wx + c * wy
    e = 0
    for i in range(nl + (1 if head else 0)):
        is_head = i == nl
        cnt = nh if is_head else nel
        for mm in range(cnt):
            if is_head:
                u = (mm + 0.5) / nh * D - D / 2
                xx = px[0] - u * ey[0]
                xy = py[0] + u * ex[0]
                tx0 = -ey[0]
                ty0 = ex[0]
            else:
                u = (mm + 0.5) * L / nel
                xx = px[i + 1] + u * ex[i]
                xy = py[i + 1] + u * ey[i]
                tx0 = ex[i]
                ty0 = ey[i]
            wx = xx - ox
            wy = xy - oy
            rx = c * wx + s * wy
            ry = -s * wx + c * wy
            tx = c * tx0 + s * ty0
            ty = -s * tx0 + c * ty0
            pos[e, 0] = rx
            pos[e, 1] = ry
            tan[e, 0] = tx
            tan[e, 1] = ty
            # G = [I, r^perp, dr/dalpha]: G^T t and G^T n of the rigid columns are (t, r x t), (n, r x n)
            rt = -ry * tx + rx * ty
            rn = ry * ty + rx * tx
            gt[e, 0] = tx
            gt[e, 1] = ty
            gt[e, 2] = rt
            gn[e, 0] = -ty
            gn[e, 1] = tx
            gn[e, 2] = rn
            gtT[0, e] = tx
            gtT[1, e] = ty
            gtT[2, e] = rt
            gnT[0, e] = -ty
            gnT[1, e] = tx
            gnT[2, e] = rn
            if want_jac:
                jac[e, 0, 0] = 1.0
                jac[e, 0, 1] = 0.0
                jac[e, 1, 0] = 0.0
                jac[e, 1, 1] = 1.0
                jac[e, 0, 2] = -ry
                jac[e, 1, 2] = rx
            for j in range(nj):
                if is_head:
                    dxx = 0.0
                    dxy = 0.0
                else:
                    dxx = dpx[i + 1, j]
                    dxy = dpy[i + 1, j]
                    if j < i:
                        dxx -= u * ey[i]
                        dxy += u * ex[i]
                wx = dxx - dox[j]
                wy = dxy - doy[j]
                # dr/dalpha_j = R^T (dx - do) - r^perp dphi_j
                jx = (c * wx + s * wy) + ry * dphi[j]
                jy = (-s * wx + c * wy) - rx * dphi[j]
                vt = jx * tx + jy * ty
                vn = -jx * ty + jy * tx
                gt[e, 3 + j] = vt
                gn[e, 3 + j] = vn
                gtT[3 + j, e] = vt
                gnT[3 + j, e] = vn
                if want_jac:
                    jac[e, 0, 3 + j] = jx
                    jac[e, 1, 3 + j] = jy
            e += 1


@njit(cache=True, error_model="numpy", inline="always")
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

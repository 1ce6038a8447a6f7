"""The balance of generalised forces on the body, and its residual for the Newton solver.

The medium's generalised force is ``Phi = sum_e ds_e G_e^T f(G_e q)`` (net force and torque in
body axes, then the virtual-work torque conjugate to each joint angle); its power drawn from the
body is the dissipation ``-sum_e ds_e f . v``. With inertia negligible the balance is

    Phi(q; alpha) + (0, tau_joint(alpha, psi)) + sum_terms value(g, alpha, q, t) = 0,

for the compliant step (unknown ``q = (xi, alpha_dot)``, ``alpha = base + dt alpha_dot``,
Jacobian ``dPhi/dq - dt [0, 0; 0, K]`` plus the terms'; the geometric sensitivity of ``Phi`` is
iterated, not linearised), or its first three rows with ``alpha_dot`` prescribed (rigid joints;
the body velocity at a state). Force terms see the pose inside the step,
``g = g_prev exp(hp (xi_prev + xi))``.
"""

from __future__ import annotations

import math

from numba import njit

from .bundles import MODE_COMPLIANT
from .geometry import chain_geometry, projections, se2_step
from .laws import joint_law, medium_law
from .terms import add_terms


@njit(cache=True)
def generalised_force(gt, gn, ds, medium, creep, q, phi, dphi, want_jac):
    """Fill ``phi`` (P,) and, with ``want_jac``, ``dphi = dPhi/dq`` (P, P); return the
    dissipation (W)."""
    ne, npar = gt.shape
    for p in range(npar):
        phi[p] = 0.0
        if want_jac:
            for k in range(npar):
                dphi[p, k] = 0.0
    diss = 0.0
    for e in range(ne):
        a = 0.0
        b = 0.0
        for p in range(npar):
            a += gt[e, p] * q[p]
            b += gn[e, p] * q[p]
        ft, fn, jtt, jtn, jnt, jnn = medium_law(medium, creep, a, b)
        w = ds[e]
        diss -= w * (ft * a + fn * b)
        for p in range(npar):
            phi[p] += w * (ft * gt[e, p] + fn * gn[e, p])
        if want_jac:
            for p in range(npar):
                ut = w * (jtt * gt[e, p] + jnt * gn[e, p])
                un = w * (jtn * gt[e, p] + jnn * gn[e, p])
                for k in range(npar):
                    dphi[p, k] += ut * gt[e, k] + un * gn[e, k]
    return diss


@njit(cache=True)
def set_geometry(body, alpha, ws):
    """Geometry and projections of shape ``alpha`` into the workspace."""
    chain_geometry(alpha, body, ws.pos, ws.tan, ws.jac, ws.backbone, ws.frame_pose)
    projections(ws.tan, ws.jac, ws.gt, ws.gn)


@njit(cache=True)
def step_pose(ctx, x, out):
    """The pose inside the step, ``g_prev exp(hp (xi_prev + xi))``, into ``out`` (3,)."""
    se2_step(ctx.g_prev, ctx.hp * (ctx.xi_prev[0] + x[0]), ctx.hp * (ctx.xi_prev[1] + x[1]),
             ctx.hp * (ctx.xi_prev[2] + x[2]), out)


@njit(cache=True)
def residual(ctx, body, medium, joints, terms, ws, x, r, J):
    """Residual ``r`` (P,) and Jacobian ``J`` (P, P) of the balance at unknown ``x``."""
    nj = ws.alpha.shape[0]
    npar = 3 + nj
    if ctx.mode == MODE_COMPLIANT:
        for j in range(nj):
            ws.alpha[j] = ctx.base[j] + ctx.dt * x[3 + j]
        set_geometry(body, ws.alpha, ws)
    generalised_force(ws.gt, ws.gn, ws.ds, medium, ctx.creep, x, r, J, True)
    if ctx.mode == MODE_COMPLIANT:
        joint_law(joints, ctx.row, ws.alpha, ctx.target, ws.tau, ws.kmat)
        for i in range(nj):
            r[3 + i] += ws.tau[i]
            for j in range(nj):
                J[3 + i, 3 + j] -= ctx.dt * ws.kmat[i, j]
    else:
        for i in range(nj):
            r[3 + i] = x[3 + i] - ctx.target[i]
            for k in range(npar):
                J[3 + i, k] = 0.0
            J[3 + i, 3 + i] = 1.0
    if terms.kinds.shape[0] > 0:
        add_term_rows(ctx, body, terms, ws, x, r, J)


@njit(cache=True)
def add_term_rows(ctx, body, terms, ws, x, r, J):
    """The force terms' rows: value and ``jq + jg dg/dq`` with ``dg/dxi ~ hp [R(theta), 0; 0, 1]``."""
    nj = ws.alpha.shape[0]
    npar = 3 + nj
    step_pose(ctx, x, ws.g)
    for p in range(npar):
        ws.tval[p] = 0.0
        for k in range(npar):
            ws.tjq[p, k] = 0.0
        for k in range(3):
            ws.tjg[p, k] = 0.0
    add_terms(terms, ws.g, ws.pos, ws.jac, ws.ds, x, ctx.time, ws.tval, ws.tjq, ws.tjg)
    cc = math.cos(ws.g[2])
    ss = math.sin(ws.g[2])
    hp = ctx.hp
    rows = npar if ctx.mode == MODE_COMPLIANT else 3
    for p in range(rows):
        r[p] += ws.tval[p]
        for k in range(npar):
            J[p, k] += ws.tjq[p, k]
        # chain rule through the pose: dg/dxi
        J[p, 0] += hp * (ws.tjg[p, 0] * cc + ws.tjg[p, 1] * ss)
        J[p, 1] += hp * (-ws.tjg[p, 0] * ss + ws.tjg[p, 1] * cc)
        J[p, 2] += hp * ws.tjg[p, 2]

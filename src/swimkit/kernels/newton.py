"""Damped Newton for one balance (one state or one implicit step).

The one algorithm of swimkit (the generic Python driver, swimkit.engine.newton, runs the same
one): convergence when ``max_i |r_i / scale_i| < tol``; each iteration takes the full Newton step
when it lowers that scaled max-norm by the Armijo fraction (or reaches the tolerance), else the
largest backtracking factor that lowers it by ``armijo * factor``, else the factor of smallest
residual. A singular Jacobian gets a least-squares step. Stops after ``max_iter`` iterations.

The unknowns are ``xi`` (3) for a prescribed shape and ``(xi, alpha_dot)`` (P) for a compliant
step. Trial points of the line search evaluate the residual only; the Jacobian is assembled once
per accepted point that needs a next step, from the laws' Jacobians its residual evaluation kept
(re-evaluating the residual there when the accepted point is not the last one tried: the same
numbers, bit for bit).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .balance import (compliant_geometry, jacobian, joint_residual, medium_residual, shape_velocity_part,
                      term_residual)
from .bundles import MODE_COMPLIANT
from .linalg import newton_direction, scaled_norm


@njit(cache=True, error_model="numpy")
def solve(ctx, body, medium, joints, terms, settings, ws, x, scale):
    """Solve the balance ``ctx`` from ``x`` (updated in place; with a prescribed shape only
    ``x[:3]``, the geometry already in ``ws``); returns (converged, norm).

    The residual at a point: the geometry of a compliant step's shape, the medium, the joint law,
    the force terms (:mod:`.balance`).
    """
    # unpack the bundles once: the pieces of the residual receive arrays (see :mod:`.balance`)
    compliant = ctx.mode == MODE_COMPLIANT
    base, dt, target, row = ctx.base, ctx.dt, ctx.target, ctx.row
    g_prev, xi_prev, hp, time, creep = ctx.g_prev, ctx.xi_prev, ctx.hp, ctx.time, ctx.creep
    kind, coef = medium.kind, medium.coefficients
    jkind, jK, jG, jamp = joints.kind, joints.K, joints.G, joints.amplitude
    jks, jkc, jslack, jstop, jstopk = (joints.k_skin, joints.k_cable, joints.slack_ratio, joints.stop,
                                       joints.stop_stiffness)
    tkinds, tparams = terms.kinds, terms.params
    nterms = tkinds.shape[0]
    lams = settings.backtrack
    nlam = lams.shape[0]
    tol = settings.tol
    arm = settings.armijo
    max_iter = settings.max_iter
    ds, chain, dchain, pos, tan = ws.ds, ws.chain, ws.dchain, ws.pos, ws.tan
    backbone, frame_pose, jac = ws.backbone, ws.frame_pose, ws.jac
    gt, gn, gtT, gnT = ws.gt, ws.gn, ws.gtT, ws.gnT
    ab0, vel, wf, lj = ws.ab0, ws.vel, ws.wf, ws.lj
    alpha, tau, kmat = ws.alpha, ws.tau, ws.kmat
    g, tval, tjq, tjg = ws.g, ws.tval, ws.tjq, ws.tjg
    r, J, tr, tJ, step, tx, bx, br = ws.r, ws.J, ws.tr, ws.tJ, ws.step, ws.tx, ws.bx, ws.br
    lu, rhs = ws.lu, ws.rhs
    n = r.shape[0] if compliant else 3

    shape_velocity_part(not compliant, target, gtT, gnT, ab0)
    norm = np.inf
    best_n = np.inf
    best_li = -4
    it = 0
    for i in range(n):
        step[i] = 0.0
    # li: -2 the starting point; -1 the full step; 0..nlam-1 backtracking factors; -3 the accepted
    # point once more (its laws' Jacobians, when it is not the last point tried)
    li = -2
    while True:
        if li < -1:
            for i in range(n):
                tx[i] = x[i]
        else:
            lam = 1.0 if li == -1 else lams[li]
            for i in range(n):
                tx[i] = x[i] + lam * step[i]
        # the residual at tx into tr
        if compliant:
            compliant_geometry(base, dt, tx, body, alpha, chain, dchain, pos, tan, backbone, frame_pose, gt, gn, gtT,
                               gnT, jac)
        medium_residual(kind, coef, creep, gtT, gnT, ds, ab0, vel, wf, lj, tx, tr, n)
        if compliant:
            joint_residual(jkind, jK, jG, jamp, jks, jkc, jslack, jstop, jstopk, row, alpha, target, tau, kmat, tr)
        if nterms > 0:
            term_residual(tkinds, tparams, g_prev, xi_prev, hp, time, pos, ds, tx, g, tval, tjq, tjg, tr, n)
        if li != -3:
            tn = scaled_norm(tr, scale, n)
            fresh = True  # ws holds the laws' Jacobians at the accepted point
            accept = False
            if li == -2:
                accept = True
            elif li == -1:
                accept = ((tn < norm * (1 - arm)) or (tn < tol)) and math.isfinite(tn)
            else:
                lam = lams[li]
                if not math.isfinite(tn):
                    tn = np.inf
                ok = tn < norm * (1 - arm * lam)
                if ok or tn < best_n or li == 0:
                    best_n = min(best_n, tn)
                    best_li = li
                    for i in range(n):
                        bx[i] = tx[i]
                        br[i] = tr[i]
                if ok:
                    accept = True
                elif li == nlam - 1:  # no factor satisfies Armijo: the smallest residual
                    for i in range(n):
                        tx[i] = bx[i]
                        tr[i] = br[i]
                    tn = best_n
                    fresh = best_li == li
                    accept = True
            if not accept:
                li += 1
                continue
            for i in range(n):
                x[i] = tx[i]
                r[i] = tr[i]
            norm = tn
            if li != -2:
                it += 1
            if norm < tol or it >= max_iter:
                break
            if not fresh:  # re-evaluate the accepted point (the same residual, bit for bit)
                li = -3
                continue
        jacobian(gt, gn, lj, compliant, dt, kmat, nterms, hp, g, tjq, tjg, J, n)
        newton_direction(J, r, step, lu, rhs, tJ, tr, n)
        best_n = np.inf
        li = -1
    conv = norm < tol
    for i in range(n):
        if not math.isfinite(x[i]):
            conv = False
    return conv, norm

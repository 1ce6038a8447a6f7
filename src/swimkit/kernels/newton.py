"""Damped Newton for one balance (one state or one implicit step).

The one algorithm of swimkit (the generic Python driver, swimkit.engine.newton, runs the same
one): convergence when ``max_i |r_i / scale_i| < tol``; each iteration takes the full Newton step
when it lowers that scaled max-norm by the Armijo fraction (or reaches the tolerance), else the
largest backtracking factor that lowers it by ``armijo * factor``, else the factor of smallest
residual. A singular Jacobian gets a least-squares step. Stops after ``max_iter`` iterations.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .balance import residual
from .linalg import copy1, copy2, newton_direction, scaled_norm


@njit(cache=True)
def solve(ctx, body, medium, joints, terms, settings, ws, x, scale):
    """Solve the balance ``ctx`` from ``x`` (updated in place); returns (converged, norm)."""
    npar = x.shape[0]
    r, J, tr, tJ, step, tx = ws.r, ws.J, ws.tr, ws.tJ, ws.step, ws.tx
    bx, br, bJ = ws.bx, ws.br, ws.bJ
    lams = settings.backtrack
    nlam = lams.shape[0]
    tol = settings.tol
    arm = settings.armijo
    norm = np.inf
    best_n = np.inf
    it = 0
    for i in range(npar):
        step[i] = 0.0
    li = -2  # -2: the starting point; -1: the full step; 0..nlam-1: backtracking factors
    while True:
        lam = 0.0 if li == -2 else (1.0 if li == -1 else lams[li])
        for i in range(npar):
            tx[i] = x[i] + lam * step[i]
        residual(ctx, body, medium, joints, terms, ws, tx, tr, tJ)
        tn = scaled_norm(tr, scale)
        accept = False
        if li == -2:
            accept = True
        elif li == -1:
            accept = ((tn < norm * (1 - arm)) or (tn < tol)) and math.isfinite(tn)
        else:
            if not math.isfinite(tn):
                tn = np.inf
            ok = tn < norm * (1 - arm * lam)
            if ok or tn < best_n or li == 0:
                best_n = min(best_n, tn)
                copy1(bx, tx)
                copy1(br, tr)
                copy2(bJ, tJ)
            if ok:
                accept = True
            elif li == nlam - 1:  # no factor satisfies Armijo: the smallest residual
                copy1(tx, bx)
                copy1(tr, br)
                copy2(tJ, bJ)
                tn = best_n
                accept = True
        if not accept:
            li += 1
            continue
        copy1(x, tx)
        copy1(r, tr)
        copy2(J, tJ)
        norm = tn
        if li != -2:
            it += 1
        if norm < tol or it >= settings.max_iter:
            break
        newton_direction(J, r, step, ws.lu, ws.rhs, tJ, tr)
        best_n = np.inf
        li = -1
    conv = norm < tol
    for i in range(npar):
        if not math.isfinite(x[i]):
            conv = False
    return conv, norm

"""Small dense linear algebra for the Newton steps (no allocation beyond the workspace).

Each routine works on the leading ``n`` entries (``n x n`` block) of its arrays, so that one
workspace serves the 3-unknown prescribed-shape balance and the P-unknown compliant step. The
Newton direction (:func:`swimkit.kernels.newton.solve`) is ``-J^-1 r`` by :func:`solve_small`,
and where ``J`` is singular (or the solution not finite) the least-squares step of
:func:`least_squares_step`, negated.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def copy1(dst, src):
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(cache=True, error_model="numpy")
def solve_small(A, r, out, M, x, n):
    """``out[:n] = A[:n, :n]^-1 r[:n]`` by Gaussian elimination with partial pivoting (scratch
    ``M``, ``x``); False if ``A`` is singular."""
    for i in range(n):
        x[i] = r[i]
        for j in range(n):
            M[i, j] = A[i, j]
    for col in range(n):
        piv = col
        best = abs(M[col, col])
        for i in range(col + 1, n):
            if abs(M[i, col]) > best:
                best = abs(M[i, col])
                piv = i
        if not (best > 0.0) or not math.isfinite(best):
            return False
        if piv != col:
            for k in range(n):
                tmp = M[col, k]
                M[col, k] = M[piv, k]
                M[piv, k] = tmp
            tmp = x[col]
            x[col] = x[piv]
            x[piv] = tmp
        for i in range(col + 1, n):
            f = M[i, col] / M[col, col]
            if f != 0.0:
                for k in range(col, n):
                    M[i, k] -= f * M[col, k]
                x[i] -= f * x[col]
    for i in range(n - 1, -1, -1):
        acc = x[i]
        for k in range(i + 1, n):
            acc -= M[i, k] * out[k]
        out[i] = acc / M[i, i]
    return True


@njit(cache=True, error_model="numpy")
def least_squares_step(J, r, step, M, x, A, g, n):
    """``step[:n]`` solving the normal equations ``J^T J step = J^T r`` with a relative ridge of
    1e-14 (zero if even that fails): the direction where ``J`` is singular (scratch ``M``, ``x``,
    ``A``, ``g``)."""
    tr = 0.0
    for i in range(n):
        acc = 0.0
        for k in range(n):
            acc += J[k, i] * r[k]
        g[i] = acc
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += J[k, i] * J[k, j]
            A[i, j] = acc
        tr += A[i, i]
    ridge = 1e-14 * tr / n if tr > 0 else 1e-300
    for i in range(n):
        A[i, i] += ridge
    if not solve_small(A, g, step, M, x, n):
        for i in range(n):
            step[i] = 0.0


@njit(cache=True, error_model="numpy")
def scaled_norm(r, scale, n):
    """``max_i |r_i / scale_i|`` over the first ``n`` entries (NaN propagates)."""
    m = 0.0
    for i in range(n):
        v = abs(r[i] / scale[i])
        if not (v <= m):
            m = v
    return m

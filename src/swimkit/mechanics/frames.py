"""Body frames that depend on shape: frame changes and optimal (minimum-perturbation) coordinates.

A shape-dependent frame offset ``h(alpha) = (p_x, p_y, phi)`` (m, m, rad) defines a new body
frame ``g' = g h(alpha)`` from a base frame ``g`` (the body's average or middle frame). With
``g_dot = g xi`` the new body velocity is

    xi' = Ad_{h^-1} xi + h^-1 h_dot,   h^-1 h_dot = (R(-phi) p_dot, phi_dot),

so the local connection transforms column by column, ``A'_j = Ad_{h^-1} A_j + (R(-phi) dp/dalpha_j,
dphi/dalpha_j)`` (:func:`transform_velocity`), and any body velocity homogeneous of degree one in
``alpha_dot`` stays so. The net motion of a closed gait that starts at shape ``alpha_0`` becomes
``h(alpha_0)^-1 (g(0)^-1 g(T)) h(alpha_0)`` (:func:`conjugate`): the same rotation, and (for zero
net rotation) the same distance, its direction seen in the new frame.

**Optimal coordinates** (Hatton and Choset's minimum-perturbation coordinates; GSP's
Hodge-Helmholtz coordinate optimisation): choose ``h`` on the shape grid so that the connection
is as small as possible in L^2, which makes the first-order (height-function) prediction closer
to the exact net motion. Two sparse linear least-squares solves on the grid:

1. rotation: ``min_phi sum |A_theta + grad phi|^2`` (the gradient part of the rotation row is
   removed: a discrete Hodge-Helmholtz split with natural boundary conditions);
2. translation, in the rotated frame: with ``A^r_xy = R(-phi) A_xy`` (the rotated translation
   rows), ``min_q sum |A^r_x + grad q_x|^2`` and the same for ``y``. The coupling term
   ``A^r_theta J q`` is second order (``A^r_theta`` is small after step 1) and left out of the
   fit, as in GSP; the connection of the resulting frame is then computed exactly from
   :func:`transform_velocity`, so that only the choice of ``h``, never the frame change, is approximate.

Gradients are forward differences on the grid's edges against the mean of the connection at the
edge's two nodes (``grad`` of one node value per edge, a sparse matrix of 2 (n - 1) n rows); the
gauge (a constant offset) is fixed by ``h(0) = 0``: the optimal frame coincides with the base
frame at the straight shape. The result is ``h = (R(phi) q, phi)`` (rotate, then translate in
the rotated frame). The frame is that of the square the grid covers: a larger grid gives a
(slightly) different optimal frame.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..geometry import se2
from .fields import ConnectionField, _BicubicSpline, field_from_connection


def transform_velocity(xi: np.ndarray, h: np.ndarray, dh: np.ndarray) -> np.ndarray:
    """Body velocity in the frame ``g h``: ``Ad_{h^-1} xi + (R(-phi) p_dot, phi_dot)``.

    Parameters
    ----------
    xi : array (..., 3)
        Body velocity in the base frame (m/s, m/s, rad/s) (or a column of the connection).
    h : array (..., 3)
        Frame offset (m, m, rad).
    dh : array (..., 3)
        Its rate ``h_dot = (dh/dalpha) alpha_dot`` (or ``dh/dalpha_j`` for a connection column).
    """
    xi = np.asarray(xi, float)
    out = np.einsum("...ij,...j->...i", se2.adjoint(se2.inverse(h)), xi)
    c, s = np.cos(h[..., 2]), np.sin(h[..., 2])
    out[..., 0] += c * dh[..., 0] + s * dh[..., 1]
    out[..., 1] += -s * dh[..., 0] + c * dh[..., 1]
    out[..., 2] += dh[..., 2]
    return out


def transform_connection(A: np.ndarray, h: np.ndarray, dh: np.ndarray) -> np.ndarray:
    """Connection (..., 3, nj) in the frame ``g h`` from ``A`` (..., 3, nj), ``h`` (..., 3) and
    ``dh/dalpha`` (..., 3, nj)."""
    cols = [transform_velocity(A[..., :, j], h, dh[..., :, j]) for j in range(A.shape[-1])]
    return np.stack(cols, axis=-1)


def conjugate(pose: np.ndarray, h0: np.ndarray) -> np.ndarray:
    """Net motion ``h0^-1 pose h0`` seen in the frame offset by ``h0`` at the start shape."""
    return se2.compose(se2.inverse(h0), se2.compose(pose, h0))


def grid_gradient(values: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """``d values / d alpha_j`` (n, n, ..., 2) on the grid (second-order differences)."""
    h = axis[1] - axis[0]
    return np.stack([np.gradient(values, h, axis=0, edge_order=2),
                     np.gradient(values, h, axis=1, edge_order=2)], axis=-1)


def _edge_operator(n: int, h: float):
    """Sparse forward-difference gradient (2 (n-1) n, n^2) and edge-averaging (same shape) matrices
    for nodes ``k = i n + j`` of an n x n grid."""
    from scipy import sparse  # scipy only where used

    idx = np.arange(n * n).reshape(n, n)
    rows, cols, grad, avg = [], [], [], []
    e = 0
    for a, b in ((idx[:-1, :], idx[1:, :]), (idx[:, :-1], idx[:, 1:])):
        a, b = a.ravel(), b.ravel()
        r = e + np.arange(a.size)
        rows += [r, r]
        cols += [a, b]
        grad += [np.full(a.size, -1.0 / h), np.full(a.size, 1.0 / h)]
        avg += [np.full(a.size, 0.5), np.full(a.size, 0.5)]
        e += a.size
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    D = sparse.csr_matrix((np.concatenate(grad), (rows, cols)), shape=(e, n * n))
    M = sparse.csr_matrix((np.concatenate(avg), (rows, cols)), shape=(e, n * n))
    return D, M, (n - 1) * n


def _potential(column1: np.ndarray, column2: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """``f`` (n, n) minimising ``sum_edges |grad f + c|^2`` for the vector field ``c = (column1,
    column2)`` on the grid, with ``f(0) = 0``."""
    from scipy.sparse.linalg import spsolve  # scipy only where used

    n = axis.size
    D, M, half = _edge_operator(n, axis[1] - axis[0])
    rhs = np.concatenate([(M[:half] @ column1.ravel()), (M[half:] @ column2.ravel())])
    pin = int(np.argmin(np.abs(axis)))
    keep = np.ones(n * n, bool)
    keep[pin * n + pin] = False
    Dr = D[:, keep]
    sol = spsolve((Dr.T @ Dr).tocsc(), -(Dr.T @ rhs))
    if not np.all(np.isfinite(sol)):
        raise InputError("optimal frame: the least-squares system on the shape grid is singular")
    f = np.zeros(n * n)
    f[keep] = sol
    f = f.reshape(n, n)
    if axis[0] <= 0.0 <= axis[-1]:  # the pinned node is the one nearest 0: move the gauge to 0 exactly
        f = f - float(_BicubicSpline(axis, f[..., None])(0.0, 0.0)[0])
    return f


def optimal_frame_offset(field: ConnectionField) -> np.ndarray:
    """The offset ``h`` (n, n, 3) (m, m, rad) of the optimal frame from the field's frame, on its grid
    (module docstring). Needs a field of 2 joints on a grid of at least 4 points per axis."""
    A = np.asarray(field.connection, float)
    if A.shape[-1] != 2:
        raise InputError(f"optimal coordinates need a field of 2 joints, got {A.shape[-1]}")
    if field.axis.size < 4:
        raise InputError(f"optimal coordinates need a grid of at least 4 points per axis, got {field.axis.size}")
    ax = field.axis
    phi = _potential(A[..., 2, 0], A[..., 2, 1], ax)
    c, s = np.cos(phi), np.sin(phi)
    Ar_x = c[..., None] * A[..., 0, :] + s[..., None] * A[..., 1, :]   # R(-phi) A_xy, per column
    Ar_y = -s[..., None] * A[..., 0, :] + c[..., None] * A[..., 1, :]
    qx = _potential(Ar_x[..., 0], Ar_x[..., 1], ax)
    qy = _potential(Ar_y[..., 0], Ar_y[..., 1], ax)
    return np.stack([c * qx - s * qy, s * qx + c * qy, phi], axis=-1)


def field_in_frame(field: ConnectionField, offset: np.ndarray, frame: str) -> ConnectionField:
    """The field seen in the frame ``g h`` with ``h = offset`` (n, n, 3) on its grid: connection
    by :func:`transform_connection` (offset derivatives by second-order differences), curl and
    bracket recomputed, the offset stored as ``frame_offset`` and ``frame`` in the provenance."""
    dh = grid_gradient(offset, field.axis)
    A = transform_connection(field.connection, offset, dh)
    record = dict(field.provenance)
    record["parameters"] = {**record.get("parameters", {}), "frame": frame, "base_frame": field.frame}
    return field_from_connection(field.axis, A, field.nonlinearity, field.body_length, record, frame_offset=offset,
                                 plane=field.plane)


def to_optimal_frame(field: ConnectionField) -> ConnectionField:
    """The field in optimal coordinates (:func:`optimal_frame_offset`), frame ``"optimal"``."""
    if field.frame_offset is not None:
        return field
    return field_in_frame(field, optimal_frame_offset(field), "optimal")


def offset_at(field: ConnectionField, alpha: np.ndarray) -> np.ndarray:
    """The field's frame offset (..., 3) at shapes ``alpha`` (..., 2) (bicubic spline; zeros for a
    field in its body's own frame)."""
    alpha = np.asarray(alpha, float)
    if field.frame_offset is None:
        return np.zeros(alpha.shape[:-1] + (3,))
    return _BicubicSpline(field.axis, field.frame_offset)(alpha[..., 0], alpha[..., 1])


def offset_and_gradient_at(field: ConnectionField, alpha: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The frame offset (..., 3) and its gradient ``dh/dalpha`` (..., 3, 2) at shapes ``alpha``
    (bicubic spline and its derivatives; zeros for a field in its body's own frame)."""
    alpha = np.asarray(alpha, float)
    if field.frame_offset is None:
        return np.zeros(alpha.shape[:-1] + (3,)), np.zeros(alpha.shape[:-1] + (3, 2))
    spline = _BicubicSpline(field.axis, field.frame_offset)
    x, y = alpha[..., 0], alpha[..., 1]
    return spline(x, y), np.stack([spline(x, y, dx=1), spline(x, y, dy=1)], axis=-1)


__all__ = ["offset_and_gradient_at", "transform_velocity", "transform_connection", "conjugate", "optimal_frame_offset", "field_in_frame",
           "to_optimal_frame", "offset_at", "grid_gradient"]

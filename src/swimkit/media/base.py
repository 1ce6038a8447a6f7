"""The Medium interface: resistive force per unit length from element velocity and tangent.

Sign convention: the force is the one the medium exerts on the body, so it opposes the motion
(``f . v <= 0`` for a dissipative medium). ``v`` is the element's velocity relative to the medium
(m/s) and ``t`` its unit tangent; both are (..., 2) arrays in any common frame, and the result is
in that frame. Forces are per unit length of body (N/m); the Jacobian ``df/dv`` is (..., 2, 2) in
N s/m^2. Every medium must be frame-indifferent (rotating ``v`` and ``t`` together rotates ``f``)
and symmetric under ``t -> -t``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class Medium(ABC):
    """Base class of all resistive-force media.

    Subclasses implement :meth:`force_and_jacobian`; :attr:`is_linear` tells the balance solver
    whether the force is linear in velocity (then one linear solve is exact).
    """

    #: Whether the force is linear in the velocity (viscous RFT).
    is_linear: bool = False

    @abstractmethod
    def force_and_jacobian(self, v: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(f, df/dv)`` for element velocities ``v`` and unit tangents ``t``.

        Parameters
        ----------
        v : array (..., 2)
            Element velocity relative to the medium, m/s.
        t : array (..., 2)
            Unit tangent of the element.

        Returns
        -------
        f : array (..., 2)
            Force per unit length on the body, N/m.
        dfdv : array (..., 2, 2)
            Jacobian of ``f`` with respect to ``v``, N s/m^2.
        """

    def force(self, v: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Force per unit length (N/m) only; see :meth:`force_and_jacobian`."""
        return self.force_and_jacobian(v, t)[0]

    def force_and_jacobian_tn(self, a: np.ndarray, b: np.ndarray, t: np.ndarray | None = None
                              ) -> tuple[np.ndarray, ...]:
        """The law in the element's own (t, n) basis: the kernel of the force balance.

        Parameters
        ----------
        a, b : array (...)
            Tangential and normal velocity components ``v . t``, ``v . n`` (m/s), ``n`` the
            tangent rotated by +90 degrees.
        t : array (..., 2), optional
            Unit tangents in the frame of the caller. Frame-indifferent media (all built-in ones)
            ignore it; this default implementation uses it to go through
            :meth:`force_and_jacobian`, so that any subclass works unchanged.

        Returns
        -------
        (f_t, f_n, j_tt, j_tn, j_nt, j_nn)
            Force components along t and n (N/m) and ``d f_i / d v_j`` in the (t, n) basis
            (N s/m^2), each of the shape of ``a``.
        """
        a = np.asarray(a, float)
        b = np.asarray(b, float)
        if t is None:
            t = np.broadcast_to(np.array([1.0, 0.0]), a.shape + (2,))
        t = np.broadcast_to(np.asarray(t, float), a.shape + (2,))
        tt, n = tangent_normal_frame(t)
        v = a[..., None] * tt + b[..., None] * n
        f, J = self.force_and_jacobian(v, tt)
        Jt = np.einsum("...ij,...i->...j", J, tt)  # t^T J
        Jn = np.einsum("...ij,...i->...j", J, n)  # n^T J
        return (np.sum(f * tt, axis=-1), np.sum(f * n, axis=-1), np.sum(Jt * tt, axis=-1),
                np.sum(Jt * n, axis=-1), np.sum(Jn * tt, axis=-1), np.sum(Jn * n, axis=-1))

    def force_tn(self, a: np.ndarray, b: np.ndarray, t: np.ndarray | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Force components ``(f_t, f_n)`` (N/m) only; see :meth:`force_and_jacobian_tn`."""
        return self.force_and_jacobian_tn(a, b, t)[:2]

    def kernel_spec(self):
        """The bundle of the compiled law (:class:`swimkit.kernels.bundles.MediumSpec`), or None for
        a medium that only has its Python methods (then the generic driver solves it)."""
        return None

    @abstractmethod
    def force_scale(self, speed: float) -> float:
        """A characteristic magnitude of the force per length (N/m) at ``speed`` m/s.

        Used for solver tolerances and for the default joint stiffness scales.
        """

    def describe(self) -> dict:
        """Parameters of the medium, for provenance (JSON-serialisable)."""
        out = {"type": type(self).__name__}
        for key, value in getattr(self, "__dict__", {}).items():
            if isinstance(value, (int, float, str, bool)) or value is None:
                out[key] = value
        return out


def tangent_normal_frame(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the unit tangent and the unit normal (tangent rotated by +90 degrees)."""
    n = np.stack([-t[..., 1], t[..., 0]], axis=-1)
    return t, n


def assemble_from_tn(ft: np.ndarray, fn: np.ndarray, jtn: np.ndarray, t: np.ndarray, n: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Map force components and their Jacobian from the (t, n) basis back to Cartesian axes.

    ``jtn[..., i, j]`` is the derivative of component i (t, n) with respect to velocity
    component j (t, n); the result is ``P jtn P^T`` with ``P = [t n]``.
    """
    tx, ty = t[..., 0], t[..., 1]
    f = np.stack([ft * tx - fn * ty, ft * ty + fn * tx], axis=-1)
    jtt, jtn_, jnt, jnn = jtn[..., 0, 0], jtn[..., 0, 1], jtn[..., 1, 0], jtn[..., 1, 1]
    # P = [[tx, -ty], [ty, tx]]; dfdv = P jtn P^T written out.
    a = jtt * tx - jnt * ty
    b = jtn_ * tx - jnn * ty
    c = jtt * ty + jnt * tx
    d = jtn_ * ty + jnn * tx
    dfdv = np.empty(jtn.shape)
    dfdv[..., 0, 0] = a * tx - b * ty
    dfdv[..., 0, 1] = a * ty + b * tx
    dfdv[..., 1, 0] = c * tx - d * ty
    dfdv[..., 1, 1] = c * ty + d * tx
    return f, dfdv


def compiled_law_tn(spec, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, ...]:
    """``(f_t, f_n, j_tt, j_tn, j_nt, j_nn)`` of a compiled law (``spec``) at (a, b) of any shape."""
    from ..kernels.batch import medium_law_batch
    from ..kernels.bundles import kernel_array

    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    out = np.empty((6, a.size))
    medium_law_batch(spec, 1.0, kernel_array(np.reshape(a, -1)), kernel_array(np.reshape(b, -1)), out)
    return tuple(out[i].reshape(a.shape) for i in range(6))


def cartesian_from_tn(medium: "Medium", v: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(f, df/dv)`` in Cartesian axes from the medium's (t, n) law (frame-indifferent media)."""
    v = np.asarray(v, float)
    t, n = tangent_normal_frame(np.asarray(t, float))
    a = np.sum(v * t, axis=-1)
    b = np.sum(v * n, axis=-1)
    ft, fn, jtt, jtn_, jnt, jnn = medium.force_and_jacobian_tn(a, b)
    jtn = np.empty(a.shape + (2, 2))
    jtn[..., 0, 0], jtn[..., 0, 1], jtn[..., 1, 0], jtn[..., 1, 1] = jtt, jtn_, jnt, jnn
    return assemble_from_tn(ft, fn, jtn, t, n)

"""Force terms beyond the medium: generalised forces that see the world pose inside the step.

A force term adds ``value(g, alpha, q, t)`` to the balance of the swimmer (``g`` the world pose of
the body frame, ``alpha`` the shape, ``q = (xi, alpha_dot)``, ``t`` the time) with its Jacobians
in ``q`` and in ``g``. The built-in terms have a compiled law (:mod:`swimkit.kernels.terms`) and
run on the compiled stepper; a user's own term subclasses :class:`ForceTerm`, implements
:meth:`ForceTerm.generalised_force` in numpy, and runs on the generic driver.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..kernels.bundles import TERM_PARAMS, TERM_TETHER, TERM_WORLD_FORCE, TermSpec, kernel_array
from ..validation import check_nonnegative


class ForceTerm(ABC):
    """A generalised force on the swimmer beyond the medium's.

    Sign convention: ``value`` is the generalised force ON the body (N, N, N m in body-frame axes,
    then N m conjugate to each joint angle), added to the medium's ``Phi`` in the balance
    ``Phi + value + (0, tau_joint) = 0``.
    """

    @abstractmethod
    def generalised_force(self, body, g: np.ndarray, alpha: np.ndarray, q: np.ndarray, t: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(value (B, P), d value / d q (B, P, P), d value / d g (B, P, 3))`` for a batch.

        Parameters
        ----------
        body : Body
        g : array (B, 3)
            World pose (x m, y m, theta rad) of the body frame.
        alpha : array (B, n_joints)
            Shapes, rad.
        q : array (B, 3 + n_joints)
            Generalised velocities (m/s, m/s, rad/s, rad/s...).
        t : array (B,)
            Times, s.
        """

    def kernel_spec(self) -> tuple[int, np.ndarray] | None:
        """``(kind, params)`` of the compiled law, or None (the generic driver then runs it).
        ``params`` (k,) is one row of the kernel's term table, or (n, k) n rows of one kind (a
        term with many parts, e.g. one row per pillar)."""
        return None

    def shape_jacobian(self, body, g: np.ndarray, alpha: np.ndarray, q: np.ndarray, t: np.ndarray) -> np.ndarray | None:
        """``d value / d alpha`` (B, P, n_joints) per rad, or None (the term does not depend on the
        shape, or its Jacobian omits it). A compliant step chains it through ``dt``."""
        return None

    def force_scale(self, body) -> float:
        """A characteristic magnitude of the term's force, N, for the solver's residual scale
        (default 0: the medium's scale alone)."""
        return 0.0

    def describe(self) -> dict:
        """Parameters for provenance."""
        return {"type": type(self).__name__}


class CompiledTerm(ForceTerm):
    """A term whose law is compiled: :meth:`generalised_force` calls the kernel."""

    def evaluate(self, body, g, alpha, q, t) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(value, jq, jg, ja, worst)`` of the compiled law at a batch of states: the
        generalised force and its Jacobians in q, the pose and the shape, and the largest pillar
        penetration (M,) m (-1e300 for a term without pillars)."""
        from ..kernels.batch import terms_batch

        spec = pack_terms([self])
        g = kernel_array(np.atleast_2d(g))
        alpha = kernel_array(np.atleast_2d(alpha))
        q = kernel_array(np.atleast_2d(q))
        m, npar = q.shape
        t = kernel_array(np.broadcast_to(np.asarray(t, float), (m,)))
        value, jq, jg = np.empty((m, npar)), np.empty((m, npar, npar)), np.empty((m, npar, 3))
        ja, worst = np.empty((m, npar, npar - 3)), np.empty(m)
        terms_batch(spec, body.kernel_spec(), g, alpha, q, t, value, jq, jg, ja, worst)
        return value, jq, jg, ja, worst

    def generalised_force(self, body, g, alpha, q, t):
        return self.evaluate(body, g, alpha, q, t)[:3]

    def shape_jacobian(self, body, g, alpha, q, t):
        return self.evaluate(body, g, alpha, q, t)[3]


@dataclass(frozen=True)
class WorldForce(CompiledTerm):
    """A constant force ``(F_x, F_y)`` N in world axes at the body frame's origin, and a torque
    ``M_z`` N m: a tow (towing efficiency, drift tests)."""

    F_x: float = 0.0
    F_y: float = 0.0
    M_z: float = 0.0

    def __post_init__(self) -> None:
        for name in ("F_x", "F_y", "M_z"):
            if not np.isfinite(getattr(self, name)):
                raise InputError(f"{name} must be finite, got {getattr(self, name)!r}")

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        return TERM_WORLD_FORCE, np.array([self.F_x, self.F_y, self.M_z])

    def force_scale(self, body) -> float:
        return float(np.hypot(self.F_x, self.F_y) + abs(self.M_z) / body.body_length)

    def describe(self) -> dict:
        return {"type": "WorldForce", "F_x_N": self.F_x, "F_y_N": self.F_y, "M_z_N_m": self.M_z}


@dataclass(frozen=True)
class Tether(CompiledTerm):
    """A linear spring of stiffness ``k`` N/m from the world point ``(x, y)`` m to the body frame's
    origin."""

    k: float = 1.0
    x: float = 0.0
    y: float = 0.0

    def __post_init__(self) -> None:
        check_nonnegative("k", self.k, "N/m")
        for name in ("x", "y"):
            if not np.isfinite(getattr(self, name)):
                raise InputError(f"{name} must be finite, got {getattr(self, name)!r}")

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        return TERM_TETHER, np.array([self.k, self.x, self.y])

    def force_scale(self, body) -> float:
        """``k (BL + |anchor|)``: the pull over a body length plus the anchor's distance from the
        world origin."""
        return float(self.k * (body.body_length + np.hypot(self.x, self.y)))

    def describe(self) -> dict:
        return {"type": "Tether", "k_N_per_m": self.k, "x_m": self.x, "y_m": self.y}


def pack_terms(terms) -> TermSpec:
    """The kernel bundle of a list of compiled terms (each must have a ``kernel_spec``; a 2-D
    ``params`` gives one row per line)."""
    kinds: list[int] = []
    rows: list[np.ndarray] = []
    for term in terms:
        kind, p = term.kernel_spec()
        p = np.atleast_2d(np.asarray(p, float))
        if p.shape[1] > TERM_PARAMS:
            raise ValueError(f"{type(term).__name__}: {p.shape[1]} parameters per row, the kernel takes {TERM_PARAMS}")
        for line in p:
            kinds.append(int(kind))
            row = np.zeros(TERM_PARAMS)
            row[:line.size] = line
            rows.append(row)
    params = np.array(rows).reshape(len(rows), TERM_PARAMS)
    return TermSpec(kernel_array(np.array(kinds, dtype=np.int64), np.int64), kernel_array(params))

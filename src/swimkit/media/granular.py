"""Granular resistive force theory: the rate-independent law of Maladen et al. (2009).

With ``chi`` the attack angle between the element's velocity and its axis (folded into [0, pi/2];
swimkit keeps ``psi`` for the commanded joint angles),

* ``F_perp(chi) = C_S sin(beta0) + C_F sin(chi)`` with ``tan(beta0) = cot(gamma0) sin(chi)``,
* ``F_par(chi) = C_F cos(chi) + C_L (1 - sin(chi))`` (``C_L = 0`` by default),

and ``f = -F_par sgn(v.t) t - F_perp sgn(v.n) n`` (Maladen, Ding, Li & Goldman, Science 325, 314,
2009). The law does not depend on speed, which leaves a free joint's speed undetermined; it is
regularised (``docs/model.md`` section 2) by multiplying the force by
``|v| / sqrt(|v|^2 + v0^2)`` with a creep speed ``v0``. Results converge as ``v0 -> 0``.

In (t, n) components ``a = v.t``, ``b = v.n``, ``rho = |v|``, ``s = sqrt(rho^2 + v0^2)``,
``c = cot(gamma0)``, ``q = sqrt(rho^2 + c^2 b^2)`` the regularised law reads
``f_t = -C_F a / s - C_L a |a| / ((rho + |b|) s)`` and
``f_n = -C_F b / s - C_S c b rho / (s q)``, which is how the compiled law codes it (smooth for v0 > 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import check_nonnegative, check_positive, check_range
from ..kernels.bundles import MEDIUM_GRANULAR, MediumSpec
from .base import Medium, cartesian_from_tn, compiled_law_tn


@dataclass(frozen=True)
class GranularMedium(Medium):
    """Rate-independent granular RFT with creep regularisation.

    Parameters
    ----------
    C_S : float
        Perpendicular ("plowing") coefficient, force per unit body length, N/m.
    C_F : float
        Friction coefficient, N/m.
    gamma0 : float
        Shape parameter of the perpendicular force, rad, in (0, pi/2).
    C_L : float
        Optional lift-like parallel term, N/m (0 disables it).
    v0 : float
        Creep (regularisation) speed, m/s; much smaller than element speeds.
    depth : float
        Depth of the body in m for which the coefficients hold (provenance only).
    name : str
        Label for reports.
    source : str
        Where the coefficients come from, or why they were chosen.
    """

    C_S: float = 1.0
    C_F: float = 0.3
    gamma0: float = math.radians(20.0)
    C_L: float = 0.0
    v0: float = 1e-4
    depth: float = 0.0
    name: str = "granular"
    source: str = ""

    def __post_init__(self) -> None:
        check_nonnegative("C_S", self.C_S, "N/m")
        check_nonnegative("C_F", self.C_F, "N/m")
        check_nonnegative("C_L", self.C_L, "N/m")
        if self.C_S + self.C_F <= 0:
            check_positive("C_S + C_F", self.C_S + self.C_F, "N/m")
        check_range("gamma0", self.gamma0, 0.0, math.pi / 2, "rad", low_open=True, high_open=True)
        check_positive("v0", self.v0, "m/s")

    def scaled(self, factor: float) -> "GranularMedium":
        """The same medium with every force coefficient multiplied by ``factor``."""
        from dataclasses import replace

        check_positive("factor", factor)
        return replace(self, C_S=self.C_S * factor, C_F=self.C_F * factor, C_L=self.C_L * factor)

    def with_creep_speed(self, v0: float) -> "GranularMedium":
        """The same medium with another creep speed ``v0`` (m/s)."""
        from dataclasses import replace

        return replace(self, v0=v0)

    def kernel_spec(self) -> MediumSpec:
        """The compiled law's bundle: (C_S, C_F, cot gamma0, C_L, v0)."""
        return MediumSpec(MEDIUM_GRANULAR, np.array([self.C_S, self.C_F, 1.0 / math.tan(self.gamma0), self.C_L,
                                                     self.v0], dtype=np.float64))

    def force_and_jacobian(self, v: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return cartesian_from_tn(self, v, t)

    def force_tn(self, a: np.ndarray, b: np.ndarray, t: np.ndarray | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
        return compiled_law_tn(self.kernel_spec(), a, b)[:2]

    def force_and_jacobian_tn(self, a: np.ndarray, b: np.ndarray, t: np.ndarray | None = None
                              ) -> tuple[np.ndarray, ...]:
        """The regularised law and its Jacobian in (t, n) components (see the module docstring),
        evaluated by the compiled law :func:`swimkit.kernels.laws.medium_law`."""
        return compiled_law_tn(self.kernel_spec(), a, b)

    def force_scale(self, speed: float) -> float:
        return self.C_S + self.C_F

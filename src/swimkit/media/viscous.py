"""Viscous resistive force theory (linear, anisotropic drag)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..validation import check_positive
from ..kernels.bundles import MEDIUM_VISCOUS, MediumSpec
from .base import Medium, cartesian_from_tn, compiled_law_tn, tangent_normal_frame


@dataclass(frozen=True)
class ViscousMedium(Medium):
    """Linear anisotropic drag ``f = -c_par (v.t) t - c_perp (v.n) n``, ``c_perp = r c_par``.

    Parameters
    ----------
    drag_coefficient : float
        Tangential drag coefficient ``c_par`` per unit length, N s/m^2.
    drag_ratio : float
        ``r = c_perp / c_par`` (> 0). 2 is the slender-body limit; 1 is isotropic drag, which gives
        no net motion for any gait.
    name : str
        Label for reports.
    """

    drag_coefficient: float = 1.0
    drag_ratio: float = 2.0
    name: str = "viscous"

    is_linear = True

    def __post_init__(self) -> None:
        check_positive("drag_coefficient", self.drag_coefficient, "N s/m^2")
        check_positive("drag_ratio", self.drag_ratio)

    def drag_tensor(self, t: np.ndarray) -> np.ndarray:
        """Drag tensor ``C = c_par t t^T + c_perp n n^T`` (..., 2, 2) in N s/m^2; ``f = -C v``."""
        t, n = tangent_normal_frame(np.asarray(t, float))
        cp = self.drag_coefficient
        return cp * (t[..., :, None] * t[..., None, :]) + cp * self.drag_ratio * (n[..., :, None] * n[..., None, :])

    def kernel_spec(self) -> MediumSpec:
        """The compiled law's bundle: (c_par, c_perp)."""
        return MediumSpec(MEDIUM_VISCOUS, np.array([self.drag_coefficient, self.drag_coefficient * self.drag_ratio],
                                                   dtype=np.float64))

    def force_and_jacobian(self, v: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return cartesian_from_tn(self, v, t)

    def force_and_jacobian_tn(self, a: np.ndarray, b: np.ndarray, t: np.ndarray | None = None
                              ) -> tuple[np.ndarray, ...]:
        return compiled_law_tn(self.kernel_spec(), a, b)

    def force_scale(self, speed: float) -> float:
        return self.drag_coefficient * self.drag_ratio * speed

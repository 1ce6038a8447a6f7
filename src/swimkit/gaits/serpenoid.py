"""The serpenoid (travelling-wave) gait family of an N-joint chain.

``alpha_i(t) = c + A sin(2 pi t / T - 2 pi K (i - 1) / N_j)``, i = 1..N_j, joint 1 nearest the
head (docs/geometric_mechanics.md, section "N-link bodies"). Joint i + 1 lags joint i by
``2 pi K / N_j``, so for K > 0 the bending wave runs from head to tail, ``K`` wavelengths over
the ``N_j`` joints; in a viscous (drag-anisotropic, c_perp > c_par) medium the body then swims
head first (+x of the body frame). With ``N_j = 2`` and ``K = 1/2`` it is the paper's circle of
radius ``A`` started a quarter period late: ``SerpenoidGait(A, T, 1/2, 2).shape(t) ==
CircleGait(A, T, phase=-pi/2).shape(t)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import check_int, check_nonnegative, check_positive, check_range
from .base import Gait


@dataclass(frozen=True)
class SerpenoidGait(Gait):
    """A travelling wave of joint angles.

    Parameters
    ----------
    amplitude : float
        ``A``, rad (>= 0).
    period : float
        ``T``, s.
    wave_number : float
        ``K``, wavelengths over the chain's ``n_joints`` joints, dimensionless; K > 0 sends the wave
        from head to tail, K < 0 from tail to head.
    joints : int
        ``N_j``, number of joints (links - 1), 1 to 49.
    offset : float
        ``c``, a constant bend added to every joint, rad (default 0).
    """

    amplitude: float = math.pi / 6
    period: float = 10.0
    wave_number: float = 1.0
    joints: int = 2
    offset: float = 0.0

    def __post_init__(self) -> None:
        check_nonnegative("amplitude", self.amplitude, "rad")
        check_positive("period", self.period, "s")
        check_int("joints", self.joints, 1, 49)
        check_range("wave_number", self.wave_number, -1e3, 1e3, "dimensionless")
        check_range("offset", self.offset, -math.pi, math.pi, "rad")

    @property
    def n_joints(self) -> int:
        return self.joints

    def _phase(self, t: np.ndarray) -> np.ndarray:
        lag = 2 * np.pi * self.wave_number * np.arange(self.joints) / self.joints
        return 2 * np.pi * np.asarray(t, float)[..., None] / self.period - lag

    def shape(self, t: np.ndarray) -> np.ndarray:
        return self.offset + self.amplitude * np.sin(self._phase(t))

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return (2 * np.pi / self.period * self.amplitude) * np.cos(self._phase(t))

    def describe(self) -> dict:
        return {"type": "SerpenoidGait", "amplitude_rad": self.amplitude, "period_s": self.period,
                "wave_number": self.wave_number, "n_joints": self.joints, "offset_rad": self.offset}

"""A gait started at another phase: ``psi(t + phase T / (2 pi))``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .base import Gait


@dataclass(frozen=True, eq=False)
class PhaseShifted(Gait):
    """``gait`` advanced by ``phase`` rad of its cycle."""

    gait: Gait
    phase: float = 0.0

    @property
    def period(self) -> float:  # type: ignore[override]
        return self.gait.period

    @property
    def n_joints(self) -> int:
        return self.gait.n_joints

    def _t(self, t):
        return np.asarray(t, float) + self.phase / (2 * math.pi) * self.gait.period

    def shape(self, t: np.ndarray) -> np.ndarray:
        return self.gait.shape(self._t(t))

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return self.gait.velocity(self._t(t))

    def describe(self) -> dict:
        return {"type": "PhaseShifted", "phase_rad": self.phase, "gait": self.gait.describe()}

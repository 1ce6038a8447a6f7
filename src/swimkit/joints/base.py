"""The joint-model interface: torque from emergent and commanded angles, and its stiffness.

A joint model describes all joints of the body at once and may be batched over parameter values
(leading axis B). ``torque(alpha, psi)`` returns the torque (N m) each joint delivers in the sense
of increasing ``alpha_i``; quasi-static balance requires ``torque = tau_env`` (the paper's Eq. 1,
``K(alpha) (psi - alpha) = tau_env(alpha, alpha_dot)``). ``stiffness(alpha, psi)`` returns
``-d torque / d alpha`` (N m/rad, (..., n, n)), used by the implicit time stepper.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..media.base import Medium


class JointModel(ABC):
    """Base class of joint models (rigid, springs, cable scheme, user-defined)."""

    #: True when the shape is prescribed (alpha = psi); the dynamics then skip the joint balance.
    is_rigid: bool = False

    @abstractmethod
    def torque(self, alpha: np.ndarray, psi: np.ndarray) -> np.ndarray:
        """Joint torques (..., n_joints) in N m for emergent ``alpha`` and commanded ``psi`` (rad)."""

    @abstractmethod
    def stiffness(self, alpha: np.ndarray, psi: np.ndarray) -> np.ndarray:
        """``-d torque / d alpha`` (..., n_joints, n_joints) in N m/rad."""

    @property
    def batch_size(self) -> int | None:
        """Number of parameter sets the model is batched over (None if not batched)."""
        return None

    def take(self, rows: np.ndarray) -> "JointModel":
        """The model for the given batch rows (itself when not batched over parameters)."""
        return self

    def describe(self) -> dict:
        """Parameters for provenance."""
        return {"type": type(self).__name__}


def torque_scale(medium: Medium, link_length: float, speed: float) -> float:
    """The medium's torque scale ``tau_ref = f(speed) L^2`` in N m (``(C_S + C_F) L^2`` for granular media).

    ``f(speed)`` is :meth:`Medium.force_scale` (N/m) at a characteristic element speed (m/s);
    rate-independent media ignore the speed.
    """
    return medium.force_scale(speed) * link_length**2


class RigidJoints(JointModel):
    """Non-compliant joints: the emergent shape equals the command, ``alpha = psi``."""

    is_rigid = True

    def torque(self, alpha: np.ndarray, psi: np.ndarray) -> np.ndarray:
        raise TypeError("rigid joints have no constitutive torque; the shape is prescribed")

    def stiffness(self, alpha: np.ndarray, psi: np.ndarray) -> np.ndarray:
        raise TypeError("rigid joints have infinite stiffness")

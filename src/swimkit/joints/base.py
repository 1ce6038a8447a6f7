"""The joint-model interface: torque from emergent and commanded angles, and its stiffness.

A joint model describes all joints of the body at once and may be batched over parameter values
(leading axis B). ``torque(alpha, psi)`` returns the torque (N m) each joint delivers in the sense
of increasing ``alpha_i``; quasi-static balance requires ``torque = tau_env`` (the paper's Eq. 1,
``K(alpha) (psi - alpha) = tau_env(alpha, alpha_dot)``). ``stiffness(alpha, psi)`` returns
``-d torque / d alpha`` (N m/rad, (..., n, n)), used by the implicit time stepper.

Conservative models also give their potential: ``energy(alpha, psi)`` returns the elastic energy
``E`` (J) with ``torque = -dE/dalpha`` and the actuators' torques conjugate to the command
(:class:`JointEnergy`), so that the actuators' power is ``dE/dt + torque . alpha_dot``
(:mod:`swimkit.mechanics.energetics`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..media.base import Medium


@dataclass(frozen=True)
class JointEnergy:
    """Elastic energy and actuator torques of a joint model at states ``(alpha, psi)``.

    Attributes
    ----------
    energy : array (...)
        Elastic energy stored in the joints (springs; skin, cables and stops), J.
    actuator_torques : array (..., n_actuators)
        Generalised torque of each actuator conjugate to its joint's command ``psi_j``, N m:
        actuator k delivers the power ``actuator_torques[..., k] * psi_dot[..., actuator_joints[k]]``.
    actuator_joints : array (n_actuators,) of int
        The joint (0-based) each actuator drives.
    actuator_names : tuple of str
        e.g. ``"joint 1"`` (a series spring's motor) or ``"joint 1 left cable"``.
    """

    energy: np.ndarray
    actuator_torques: np.ndarray
    actuator_joints: np.ndarray
    actuator_names: tuple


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

    def energy(self, alpha: np.ndarray, psi: np.ndarray) -> JointEnergy:
        """Elastic energy and actuator torques at ``alpha``, ``psi`` (rad); see :class:`JointEnergy`.

        Raises
        ------
        InputError
            For a model without a potential (a state-dependent spring or a user's torque law,
            which need not be conservative).
        """
        raise InputError(f"joints: {type(self).__name__} defines no elastic potential; energetics need "
                         "RigidJoints, LinearSpring (symmetric K) or CableJoints", "joints")

    def kernel_spec(self, batch: int, n_joints: int):
        """The bundle of the compiled joint law (:class:`swimkit.kernels.bundles.JointSpec`) for a
        batch of ``batch`` rows, or None for a model with only its Python methods (then the
        generic driver solves it)."""
        return None


def compiled_torque(spec, batch_size: int | None, alpha: np.ndarray, psi: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Torque (..., nj) and stiffness (..., nj, nj) of a compiled joint law at ``alpha``, ``psi``.

    For a model batched over B rows the leading axis of ``alpha`` (broadcast with ``psi``) is the
    batch axis; otherwise every state uses row 0.
    """
    from ..kernels.batch import joint_law_batch
    from ..kernels.bundles import kernel_array

    alpha, psi = np.broadcast_arrays(np.asarray(alpha, float), np.asarray(psi, float))
    nj = alpha.shape[-1]
    lead = alpha.shape[:-1]
    rows = _batch_rows(batch_size, lead)
    flat_a = kernel_array(alpha.reshape(-1, nj))
    flat_p = kernel_array(psi.reshape(-1, nj))
    tau = np.empty(flat_a.shape)
    kmat = np.empty(flat_a.shape + (nj,))
    joint_law_batch(spec, kernel_array(np.reshape(rows, -1), np.int64), flat_a, flat_p, tau, kmat)
    return tau.reshape(lead + (nj,)), kmat.reshape(lead + (nj, nj))


def _batch_rows(batch_size: int | None, lead: tuple) -> np.ndarray:
    """The batch row of every state of leading shape ``lead`` (row 0 for an unbatched model; for a
    batched one the leading axis is the batch)."""
    if batch_size is None:
        return np.zeros(lead, dtype=np.int64)
    if len(lead) == 0 or lead[0] != batch_size:
        raise ValueError(f"a model batched over {batch_size} rows needs states with that leading axis, got {lead}")
    return np.broadcast_to(np.arange(batch_size).reshape((batch_size,) + (1,) * (len(lead) - 1)), lead)


def compiled_energy(spec, batch_size: int | None, alpha: np.ndarray, psi: np.ndarray, n_actuators: int
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Elastic energy (...) J and actuator torques (..., n_actuators) N m of a compiled joint law
    (:func:`swimkit.kernels.laws.joint_energy`); batch rows as in :func:`compiled_torque`."""
    from ..kernels.batch import joint_energy_batch
    from ..kernels.bundles import kernel_array

    alpha, psi = np.broadcast_arrays(np.asarray(alpha, float), np.asarray(psi, float))
    nj = alpha.shape[-1]
    lead = alpha.shape[:-1]
    rows = _batch_rows(batch_size, lead)
    flat_a = kernel_array(alpha.reshape(-1, nj))
    act = np.empty((flat_a.shape[0], n_actuators))
    energy = np.empty(flat_a.shape[0])
    joint_energy_batch(spec, kernel_array(np.reshape(rows, -1), np.int64), flat_a,
                       kernel_array(psi.reshape(-1, nj)), act, energy)
    return energy.reshape(lead), act.reshape(lead + (n_actuators,))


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

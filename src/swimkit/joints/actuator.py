"""Actuator torque limit: a torque-saturated position servo in series with a joint model.

Each joint's motor is a position servo with stall torque ``tau_max`` (N m at the joint; default
1.4 N m, a small hobby servo's). Modelled exactly, the servo is a stiff spring ``k_s (psi -
psi_m)`` whose torque saturates at ``tau_max``, in series with the joint model driven at the motor
angle ``psi_m`` (an algebraic unknown). In the stiff-servo limit ``k_s -> infinity`` the series
pair delivers ``tau_max S(tau_motor(alpha, psi) / tau_max)``: below the limit the motor holds its
commanded angle and nothing changes; past it the motor yields and delivers ``tau_max``. swimkit
implements that limit directly (:func:`swimkit.kernels.laws.torque_limit`), with ``S`` a C1 unit
saturation exact below ``0.95 tau_max`` (so Newton's Jacobian stays continuous). The motor's
share of the joint torque is the whole torque of a series spring and the cable part of the cable
scheme (the skin restores the joint between the links, beside the motor). The limit does not
model a servo's memory (a yielded servo returns to its command as soon as the load drops), nor
its own compliance below ``tau_max``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..kernels.laws import SAT_BAND
from ..validation import check_positive
from .base import JointModel, compiled_torque

DEFAULT_TORQUE_LIMIT = 1.4


@dataclass(frozen=True, eq=False)
class TorqueLimited(JointModel):
    """``joints`` (a compiled model: ``LinearSpring`` or ``CableJoints``) behind actuators that
    deliver at most ``tau_max`` N m each."""

    joints: JointModel
    tau_max: float = DEFAULT_TORQUE_LIMIT

    def __post_init__(self) -> None:
        check_positive("tau_max", self.tau_max, "N m")
        # a compiled law (any number of joints: the law is built per joint count when run)
        if self.joints.is_rigid or type(self.joints).kernel_spec is JointModel.kernel_spec:
            raise InputError(f"a torque limit needs a compliant joint model with a compiled law (LinearSpring or "
                             f"CableJoints), got {type(self.joints).__name__}", "joints")
        if getattr(self.joints, "servo", None) is not None:
            raise InputError("a torque limit at the joint cannot be combined with spool servos (they limit the "
                             "cables' tension themselves): use servo=None or drop the TorqueLimited wrapper", "joints")

    @property
    def batch_size(self) -> int | None:
        return self.joints.batch_size

    def take(self, rows: np.ndarray) -> "TorqueLimited":
        return TorqueLimited(self.joints.take(rows), self.tau_max)

    def kernel_spec(self, batch: int, n_joints: int):
        return self.joints.kernel_spec(batch, n_joints)._replace(tau_max=float(self.tau_max))

    def torque(self, alpha: np.ndarray, psi: np.ndarray) -> np.ndarray:
        return self._law(alpha, psi)[0]

    def stiffness(self, alpha: np.ndarray, psi: np.ndarray) -> np.ndarray:
        return self._law(alpha, psi)[1]

    def _law(self, alpha, psi):
        nj = np.shape(alpha)[-1]
        return compiled_torque(self.kernel_spec(self.batch_size or 1, nj), self.batch_size, alpha, psi)

    def motor_demand(self, alpha: np.ndarray, psi: np.ndarray) -> np.ndarray:
        """The torque (..., nj) N m the motors would have to deliver without the limit (the spring's
        torque, or the cable part of the cable scheme)."""
        tau = self.joints.torque(alpha, psi)
        k_skin = getattr(self.joints, "k_skin", None)
        if k_skin is not None:
            tau = tau + float(k_skin) * np.asarray(alpha)
        return tau

    def saturated(self, alpha: np.ndarray, psi: np.ndarray) -> np.ndarray:
        """Boolean (..., nj): the actuator is at its limit (its demand beyond ``(1 - 0.05)
        tau_max``, where the delivered torque departs from the demand)."""
        return np.abs(self.motor_demand(alpha, psi)) > (1.0 - SAT_BAND) * self.tau_max

    def describe(self) -> dict:
        return {"type": "TorqueLimited", "tau_max_N_m": self.tau_max, "saturation_band": SAT_BAND,
                "joints": self.joints.describe()}

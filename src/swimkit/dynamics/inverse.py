"""Inverse dynamics: the command psi(t) that makes a compliant swimmer realise a desired gait.

For series springs the map is pointwise (``docs/model.md`` section 5): the joint
balance ``K(alpha) (psi - alpha) = tau_env(alpha, alpha_dot)`` gives

    psi = alpha* + K(alpha*)^-1 tau_env(alpha*, alpha_dot*)

with ``tau_env`` from the exact force balance along the desired gait ``alpha*(t)``. The samples are
fitted by a Fourier series (order 10 with a constant term by default, the paper's command form)
so the command can be played back and verified by forward simulation. The cable scheme has flat
regions and no pointwise inverse; it is handled by shooting in :mod:`swimkit.optimize.commands`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..gaits.base import Gait
from ..gaits.fourier import FourierGait
from ..gaits.sampled import SampledGait
from ..geometry.body import Body
from ..joints.base import JointModel
from ..joints.springs import LinearSpring, StateDependentSpring
from ..media.base import Medium
from ..mechanics.balance import balance
from ..validation import check_int


@dataclass(frozen=True)
class InverseCommand:
    """A command found by inverse dynamics.

    Attributes
    ----------
    command : FourierGait
        The fitted command psi(t), rad.
    sampled_command : SampledGait
        The pointwise command, linearly interpolated (exact at the samples; use it where the
        command has jumps, e.g. rate-independent media whose torque jumps at velocity reversals).
    t : array (n,)
        Sample times, s.
    psi : array (n, n_joints)
        Pointwise inverse-dynamics command at the samples, rad.
    joint_torques : array (n, n_joints)
        ``tau_env`` along the desired gait, N m.
    fit_error : float
        Max |fitted - pointwise| command, rad.
    """

    command: FourierGait
    sampled_command: SampledGait
    t: np.ndarray
    psi: np.ndarray
    joint_torques: np.ndarray
    fit_error: float


def spring_inverse(body: Body, medium: Medium, joints: JointModel, target: Gait, n_samples: int = 256,
                   order: int = 10) -> InverseCommand:
    """Pointwise inverse dynamics for a linear or state-dependent series spring.

    Parameters
    ----------
    body, medium : Body, Medium
        Swimmer and medium.
    joints : LinearSpring or StateDependentSpring
        The compliant joints (unbatched).
    target : Gait
        Desired emergent gait alpha*(t).
    n_samples : int
        Samples per period.
    order : int
        Order of the fitted Fourier command.
    """
    check_int("n_samples", n_samples, 8)
    check_int("order", order, 1, n_samples // 2 - 1)
    t, a, ad = target.sample(n_samples)
    tau = balance(body, medium, a, ad).joint_torques
    if isinstance(joints, LinearSpring):
        if joints.batch_size is not None:
            raise InputError("spring_inverse needs an unbatched LinearSpring")
        K = np.broadcast_to(joints.K, a.shape[:-1] + joints.K.shape)
    elif isinstance(joints, StateDependentSpring):
        K = np.asarray(joints.stiffness_function(a), float)
    else:
        raise InputError(f"pointwise inverse dynamics needs a series spring, got {type(joints).__name__}; "
                         "use swimkit.optimize.commands for the cable scheme")
    psi = a + np.linalg.solve(K, tau[..., None])[..., 0]
    fitted = FourierGait.fit(t, psi, order, target.period)
    err = float(np.max(np.abs(fitted.shape(t) - psi)))
    return InverseCommand(command=fitted, sampled_command=SampledGait(psi, target.period), t=t, psi=psi, joint_torques=tau, fit_error=err)

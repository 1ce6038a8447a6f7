"""What the cables' actuators did in a run: tensions, spool lags, stalls, back-driving, current, power.

Computed from a :class:`~swimkit.dynamics.trajectory.Trajectory` of cable joints
(:class:`~swimkit.joints.CableJoints`). With spool servos (``servo=``) each cable's bound is the
state the time loop carried (``Trajectory.spool``); with ideal spools it is the commanded bound
of the paper's Eq. gcable, and there is no motor to stall. Cables are numbered per joint, left
(bounds the joint from above) then right (from below): cable ``2 i`` and ``2 i + 1`` of joint
``i + 1`` (0-based arrays).

Conventions (SI; docs/actuator.md):

* ``tension`` (N): ``k_cable x / r`` for a cable stretched past its bound by ``x`` rad of joint
  angle (``r`` the moment arm);
* ``spool_angle`` (rad, positive reeling in): ``(L_c - L) / r_s`` of the cable length ``L``;
  ``spool_lag`` = commanded minus actual spool angle (positive: the spool is behind a reel-in);
* ``stalled``: the cable's tension is at or past the motor's stall tension (within the smoothing
  band) and below the back-drive tension, while its command asks to reel in further (the spool
  holds: the joint stops following the command);
* ``backdriven``: the tension is past the back-drive tension and the spool pays out;
* ``motor_torque`` (N m at the output shaft) ``T r_s``; ``current`` (A) ``motor_torque / k_t``;
  ``electrical_power`` (W) ``V current``; ``mechanical_power`` (W) ``T x`` the reel-in speed
  (negative while the cable pays out under tension).

Fractions are over the kept cycles (after ``discard``): ``stall_fraction`` is the share of the
time during which at least one spool is stalled, ``backdriven_fraction`` likewise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class CableActuation:
    """Per-cable time series (B, n, 2 n_joints) of a run and its summary (see the module docstring)."""

    t: np.ndarray
    tension: np.ndarray
    spool_angle: np.ndarray
    spool_lag: np.ndarray
    stalled: np.ndarray
    backdriven: np.ndarray
    motor_torque: np.ndarray | None
    current: np.ndarray | None
    electrical_power: np.ndarray | None
    mechanical_power: np.ndarray
    joint_torque_limit: float | None
    kept: slice
    servo: bool

    def stall_fraction(self) -> np.ndarray:
        """Share of the kept time with at least one spool stalled (B,)."""
        return np.mean(np.any(self.stalled[:, self.kept], axis=-1), axis=1)

    def backdriven_fraction(self) -> np.ndarray:
        """Share of the kept time with at least one spool back-driven (B,)."""
        return np.mean(np.any(self.backdriven[:, self.kept], axis=-1), axis=1)

    def peak_tension(self) -> np.ndarray:
        """Largest cable tension over the kept cycles, N (B,)."""
        return np.max(self.tension[:, self.kept], axis=(1, 2))

    def intervals(self, kind: str = "stalled", row: int = 0) -> list:
        """Per cable (2 n_joints lists), the ``[t_start, t_end]`` s of the runs of instants a spool
        is ``"stalled"`` or ``"backdriven"`` in batch row ``row``, over the whole run."""
        if kind not in ("stalled", "backdriven"):
            raise InputError(f"kind must be 'stalled' or 'backdriven', got {kind!r}", "kind")
        mask = getattr(self, kind)[row]
        out = []
        for c in range(mask.shape[-1]):
            m = np.concatenate([[False], mask[:, c], [False]])
            edges = np.flatnonzero(np.diff(m.astype(int)))
            out.append([[float(self.t[a]), float(self.t[b - 1])] for a, b in zip(edges[::2], edges[1::2])])
        return out

    def summary(self, row: int = 0) -> dict:
        """The JSON fields of batch row ``row``: ``joint_torque_limit_n_m`` (None: no limit),
        ``stall_fraction`` and ``backdriven_fraction`` (None for ideal spools: no motor),
        ``peak_cable_tension_n``."""
        return {"joint_torque_limit_n_m": self.joint_torque_limit,
                "stall_fraction": float(self.stall_fraction()[row]) if self.servo else None,
                "backdriven_fraction": float(self.backdriven_fraction()[row]) if self.servo else None,
                "peak_cable_tension_n": float(self.peak_tension()[row])}


def cable_actuation(traj, discard: int = 2) -> CableActuation:
    """The :class:`CableActuation` of a trajectory of cable joints (spool servos or ideal spools)."""
    from ..joints.cable import CableJoints

    joints = traj.joints
    if not isinstance(joints, CableJoints):
        raise InputError(f"actuation needs a run of cable joints, got {type(joints).__name__}", "joints")
    nb, n, nj = traj.alpha.shape
    k = traj.steps_per_cycle
    if not 0 <= discard < traj.n_cycles:
        raise InputError(f"discard must leave at least one of the {traj.n_cycles} cycles, got {discard}", "discard")
    kept = slice(discard * k, n)
    lo_cmd, hi_cmd = joints.region(traj.psi)
    if traj.spool is not None:
        hi, lo = traj.spool[..., 0::2], traj.spool[..., 1::2]
    else:
        hi, lo = hi_cmd, lo_cmd
    r, rs = joints.pulley_radius, 0.5 * joints.spool_diameter
    alpha = traj.alpha
    tension = np.empty((nb, n, 2 * nj))
    tension[..., 0::2] = joints.k_cable * np.maximum(alpha - hi, 0.0) / r
    tension[..., 1::2] = joints.k_cable * np.maximum(lo - alpha, 0.0) / r
    # spool angles, positive reeling in: left cable length L_c + r hi, right L_c - r lo
    angle = np.empty_like(tension)
    angle[..., 0::2] = -r * hi / rs
    angle[..., 1::2] = r * lo / rs
    cmd = np.empty_like(tension)
    cmd[..., 0::2] = -r * hi_cmd / rs
    cmd[..., 1::2] = r * lo_cmd / rs
    lag = cmd - angle
    reel_in = np.gradient(angle, traj.t, axis=1) * rs  # m/s
    mech = tension * reel_in
    servo = joints.servo
    if servo is None:
        none = np.zeros_like(tension, dtype=bool)
        return CableActuation(traj.t, tension, angle, lag, none, none.copy(), None, None, None, mech, None, kept,
                              False)
    t_stall = servo.stall_tension(rs)
    t_bd = t_stall / servo.backdrive_efficiency
    band = servo.band
    stalled = (tension >= (1.0 - band) * t_stall) & (tension <= t_bd) & (lag > 0.0)
    backdriven = (tension > t_bd) & (reel_in < 0.0)
    motor_torque = tension * rs
    current = motor_torque / servo.torque_constant
    return CableActuation(traj.t, tension, angle, lag, stalled, backdriven, motor_torque, current,
                          servo.voltage * current, mech, servo.joint_torque_limit(rs, r), kept, True)

"""Plots of one row of a :class:`~swimkit.dynamics.trajectory.Trajectory`.

* :func:`plot_shape_loop`: the emergent loop ``(alpha_1, alpha_2)`` over the last cycle (red)
  over the commanded loop ``psi`` (dashed), in degrees.
* :func:`plot_path`: the world path of the body-frame origin in body lengths (BL), from the
  start (circle) to the end (triangle), with the body's heading marked once per cycle.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ._figure import axes as _new_axes


def _check_row(traj, row: int) -> int:
    nb = traj.alpha.shape[0]
    if not -nb <= row < nb:
        raise InputError(f"row must be in [0, {nb}), got {row}")
    return row


def plot_shape_loop(traj, ax=None, row: int = 0, cycle: str = "last") -> list:
    """Emergent loop of ``row`` over the last cycle (``cycle="all"``: the whole run) against the
    command, shape-space axes in degrees; returns the line artists."""
    _check_row(traj, row)
    if cycle not in ("last", "all"):
        raise InputError(f"cycle must be 'last' or 'all', got {cycle!r}")
    if traj.alpha.shape[-1] != 2:
        raise InputError(f"the shape loop needs 2 joints, the trajectory has {traj.alpha.shape[-1]}")
    ax = _new_axes(ax, figsize=(4.0, 4.0))
    sl = traj.last_cycle() if cycle == "last" else slice(None)
    psi = np.degrees(traj.psi[row, sl])
    a = np.degrees(traj.alpha[row, sl])
    artists = ax.plot(psi[:, 0], psi[:, 1], "k--", lw=1, label="command psi")
    artists += ax.plot(a[:, 0], a[:, 1], color="tab:red", lw=1.8,
                       label="emergent alpha" + (" (last cycle)" if cycle == "last" else ""))
    lim = 1.15 * max(float(np.abs(a).max()), float(np.abs(psi).max()), 1.0)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$\alpha_1$ (deg)")
    ax.set_ylabel(r"$\alpha_2$ (deg)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    return artists


def plot_path(traj, ax=None, row: int = 0) -> list:
    """World path (x, y) of the body-frame origin of ``row`` in BL, in the initial body frame;
    returns the artists (path, start and end markers, headings at the cycle starts)."""
    _check_row(traj, row)
    ax = _new_axes(ax, figsize=(5.0, 3.6))
    bl = traj.body_length
    xy = traj.pose[row, :, :2] / bl
    artists = ax.plot(xy[:, 0], xy[:, 1], color="tab:blue", lw=1.4, label="body-frame origin")
    artists += ax.plot(xy[:1, 0], xy[:1, 1], "o", color="k", ms=5, label="start")
    artists += ax.plot(xy[-1:, 0], xy[-1:, 1], "^", color="tab:red", ms=6, label="end")
    k = traj.steps_per_cycle
    starts = traj.pose[row, ::k]
    artists.append(ax.quiver(starts[:, 0] / bl, starts[:, 1] / bl, np.cos(starts[:, 2]), np.sin(starts[:, 2]),
                             angles="xy", scale_units="width", scale=12, width=0.004, color="0.4",
                             label="heading at cycle starts"))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (BL)")
    ax.set_ylabel("y (BL)")
    frame = traj.frame or "unknown"
    ax.set_title(f"path over {traj.n_cycles} cycles (frame {frame})", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return artists

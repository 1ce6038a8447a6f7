"""The body among the pillars: world-frame snapshots of one run, and an animation.

* :func:`plot_obstacle_run`: pillars (grey discs), the body's capsules at instants spread over the
  run (light to dark), the path of the body-frame origin, start (circle) and end (triangle).
* :func:`animate_obstacle_run`: the same picture frame by frame (matplotlib's PillowWriter).
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Circle

from ._figure import axes as _new_axes
from ._figure import new_figure


def _world_backbone(body, pose, alpha):
    bb = body.geometry(alpha).backbone
    c, s = np.cos(pose[:, 2])[:, None], np.sin(pose[:, 2])[:, None]
    return np.stack([pose[:, None, 0] + c * bb[..., 0] - s * bb[..., 1],
                     pose[:, None, 1] + s * bb[..., 0] + c * bb[..., 1]], -1)


def _pillars(ax, layout):
    for x, y, r in zip(layout.x, layout.y, layout.radius):
        ax.add_patch(Circle((x, y), r, color="0.55", zorder=1))


def plot_obstacle_run(traj, layout, row: int = 0, snapshots: int = 8, ax=None, title: str | None = None):
    """Snapshots of trajectory row ``row`` among ``layout``'s pillars, world axes in m; returns
    the axes."""
    ax = _new_axes(ax, figsize=(6.4, 4.2))
    body = traj.body
    pose, alpha = traj.pose[row], traj.alpha[row]
    _pillars(ax, layout)
    idx = np.linspace(0, len(pose) - 1, snapshots).round().astype(int)
    wb = _world_backbone(body, pose[idx], alpha[idx])
    lw = body.diameter * 72 / 0.0254 * 0.0  # placeholder (line width set in data units below)
    del lw
    for i, pts in enumerate(wb):
        shade = 0.25 + 0.75 * i / max(len(wb) - 1, 1)
        ax.plot(pts[:, 0], pts[:, 1], "-", color=(0.1, 0.3 * shade, 0.8 * shade), lw=2.0, alpha=0.35 + 0.65 * shade,
                solid_capstyle="round", zorder=2)
    ax.plot(pose[:, 0], pose[:, 1], color="tab:red", lw=0.8, label="body-frame origin", zorder=3)
    ax.plot(pose[0, 0], pose[0, 1], "o", color="tab:green", label="start", zorder=4)
    ax.plot(pose[-1, 0], pose[-1, 1], "^", color="k", label="end", zorder=4)
    ax.set_aspect("equal")
    allx = np.concatenate([wb[..., 0].ravel(), layout.x - layout.radius, layout.x + layout.radius])
    ally = np.concatenate([wb[..., 1].ravel(), layout.y - layout.radius, layout.y + layout.radius])
    pad = body.diameter
    ax.set_xlim(allx.min() - pad, allx.max() + pad)
    ax.set_ylim(ally.min() - pad, ally.max() + pad)
    ax.set_xlabel("x (m, initial heading)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="upper left", fontsize=7, framealpha=0.8)
    ax.set_title(title or "body among the pillars (axes of the links; grey: pillars)", fontsize=9)
    return ax


def animate_obstacle_run(traj, layout, path, row: int = 0, frames: int = 120, fps: int = 15, progress=None) -> None:
    """Write a GIF of row ``row`` among the pillars to ``path`` (``progress(i, n)`` per frame)."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    fig = new_figure(figsize=(6.0, 4.0))
    ax = fig.add_subplot()
    body = traj.body
    pose, alpha = traj.pose[row], traj.alpha[row]
    idx = np.linspace(0, len(pose) - 1, frames).round().astype(int)
    wb = _world_backbone(body, pose[idx], alpha[idx])
    _pillars(ax, layout)
    ax.plot(pose[:, 0], pose[:, 1], color="tab:red", lw=0.6)
    (line,) = ax.plot([], [], "-", color="tab:blue", lw=3, solid_capstyle="round")
    ax.set_aspect("equal")
    pad = body.diameter
    ax.set_xlim(min(wb[..., 0].min(), layout.x.min()) - pad, max(wb[..., 0].max(), layout.x.max()) + pad)
    ax.set_ylim(min(wb[..., 1].min(), layout.y.min()) - pad, max(wb[..., 1].max(), layout.y.max()) + pad)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    title = ax.set_title("")

    def draw(i):
        line.set_data(wb[i, :, 0], wb[i, :, 1])
        title.set_text(f"t = {traj.t[idx[i]]:.1f} s")
        if progress is not None:
            progress(i + 1, frames)
        return line, title

    FuncAnimation(fig, draw, frames=frames, blit=False).save(str(path), writer=PillowWriter(fps=fps))

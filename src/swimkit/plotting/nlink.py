"""The N-link optimum figure: joint angles of each optimum over a cycle and body snapshots."""

from __future__ import annotations

import math

import numpy as np

from ._figure import legend_below, new_figure

_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray",
            "tab:olive", "tab:cyan", "k")


def plot_nlink_optimum(result, fig=None):
    """Rows: media; columns: joint angles of each link count's optimum, then body snapshots."""
    cfg = result.config
    nm, nl = len(cfg.media), len(cfg.links)
    fig = fig or new_figure(figsize=(4.0 * (nl + 1), 3.3 * nm + 0.8), layout="constrained")
    axes = fig.subplots(nm, nl + 1, squeeze=False)
    limit = math.degrees(cfg.problem.joint_limit)
    for r, medium in enumerate(cfg.media):
        for c, n in enumerate(cfg.links):
            o = result.optima[(medium, n)]
            ax = axes[r][c]
            t = np.linspace(0, o.gait.period, 401)
            a = np.degrees(o.gait.shape(t))
            for j in range(a.shape[1]):
                ax.plot(t / o.gait.period, a[:, j], color=_COLOURS[j % len(_COLOURS)], lw=1.5,
                        label=f"joint {j + 1} (from the head)")
            for sign in (1, -1):
                ax.axhline(sign * limit, color="0.35", ls=":", lw=1.1,
                           label=f"joint box $\\pm${limit:g} deg" if sign > 0 else None)
            ax.set_ylim(-limit * 1.25, limit * 1.25)
            ax.set_xlim(0, 1)
            ax.grid(alpha=0.3)
            ax.set_title(f"{medium}, {n} links: {o.displacement_bl:.4f} BL/cycle\n(best serpenoid "
                         f"{o.serpenoid_displacement_bl:.4f})", fontsize=9)
            ax.set_xlabel("t / T")
            if c == 0:
                ax.set_ylabel(r"joint angle $\alpha_i$ (deg)")
        ax = axes[r][nl]
        width = 0.0
        for c, n in enumerate(cfg.links):
            bb = result.shapes[(medium, n)]  # (snapshots, n + 1, 2), body frame, m
            span = 1.3 * cfg.body_length
            for k in range(bb.shape[0]):
                xy = bb[k] / cfg.body_length
                ax.plot(xy[:, 0] + k * span / cfg.body_length, xy[:, 1] - 1.3 * c, "-o", ms=2.2, lw=1.3,
                        color=_COLOURS[c + 3], label=f"{n} links" if k == 0 else None)
            width = max(width, bb.shape[0] * span / cfg.body_length)
        ax.set_aspect("equal")
        ax.set_xlim(-0.9, width - 0.4)
        ax.set_ylim(-1.3 * (nl - 1) - 0.8, 0.8)
        ax.set_yticks([])
        ax.set_xlabel("shape at t = kT/%d, left to right (body frame, BL)" % result.shapes[(medium, cfg.links[0])].shape[0],
                      fontsize=8)
        ax.set_title(f"{medium}: body shapes over a cycle", fontsize=9)
    fig.suptitle(f"Optimal rigid gaits, {' vs '.join(str(n) for n in cfg.links)} links of equal total length "
                 f"{cfg.body_length:g} m (T head, average frame), joint box $\\pm${limit:g} deg, Fourier order "
                 f"{cfg.problem.order}; displacement per cycle = |net translation| / BL", fontsize=10)
    legend_below(fig, [axes[0][c] for c in range(nl + 1)] + [axes[-1][nl]], ncol=6)
    return fig


def save_nlink_optimum(result, path):
    fig = plot_nlink_optimum(result)
    fig.savefig(path, dpi=130)
    return path

"""Shape-space plots of a :class:`~swimkit.mechanics.fields.ConnectionField` (paper Fig. 3 style).

* :func:`plot_connection`: one row of the local connection (x, y or theta) as a quiver plot of
  ``(A_k1, A_k2)`` over shape space; arrows point in the shape-velocity direction that produces the
  largest positive body velocity of that row.
* :func:`plot_height`: the forward height function (curl of the x row) as a colour map in
  BL/rad^2, scaled by 100 like the paper (the colour bar says so).
* :func:`plot_field_figure`: the four panels together.

Axes are joint angles in degrees; the height function keeps its unit BL/rad^2 (as in the paper).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from matplotlib.colors import TwoSlopeNorm

from ..errors import InputError
from ..mechanics.fields import ROWS, ConnectionField
from ._figure import axes as _new_axes
from ._figure import close, new_figure

ROW_LABELS = {"x": r"$A_x$ (forward)", "y": r"$A_y$ (lateral)", "theta": r"$A_\theta$ (rotation)"}
#: Factor applied to the height function before plotting, as in the paper's Fig. 3.
HEIGHT_SCALE = 100.0


def _axes(ax):
    return _new_axes(ax, figsize=(4.2, 4.0))


def _decorate(ax, fld: ConnectionField) -> None:
    lim = np.degrees(fld.axis[-1])
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$\alpha_1$ (deg)")
    ax.set_ylabel(r"$\alpha_2$ (deg)")


def plot_connection(fld: ConnectionField, row: str = "x", ax=None, arrows: int = 17, color: str = "k"):
    """Quiver plot of one row of the connection; returns the ``Quiver`` artist.

    Parameters
    ----------
    fld : ConnectionField
    row : {"x", "y", "theta"}
    ax : matplotlib Axes, optional
    arrows : int
        Arrows per axis (the grid is subsampled evenly).
    """
    if row not in ROWS:
        raise InputError(f"row must be one of {ROWS}, got {row!r}")
    ax = _axes(ax)
    k = ROWS.index(row)
    n = fld.axis.size
    idx = np.unique(np.linspace(0, n - 1, min(arrows, n)).round().astype(int))
    deg = np.degrees(fld.axis[idx])
    A = fld.connection[np.ix_(idx, idx)][..., k, :]
    if row != "theta":
        A = A / fld.body_length
    a1, a2 = np.meshgrid(deg, deg, indexing="ij")
    q = ax.quiver(a1, a2, A[..., 0], A[..., 1], color=color, angles="xy", pivot="mid")
    _decorate(ax, fld)
    unit = "BL/rad" if row != "theta" else "rad/rad"
    ax.set_title(f"{ROW_LABELS[row]} [{unit}]", fontsize=10)
    return q


def plot_height(fld: ConnectionField, ax=None, quantity: str = "curl", scale: float = HEIGHT_SCALE,
                colorbar: bool = True, gait_amplitude: float | None = None, clip_percentile: float = 99.5):
    """Colour map of the forward (x) height function in BL/rad^2 times ``scale``.

    Parameters
    ----------
    quantity : {"curl", "total_curvature"}
        The paper's height function (curl) or the total curvature with the Lie bracket.
    gait_amplitude : float, optional
        Radius (rad) of a circular gait to draw for orientation (dashed).
    clip_percentile : float
        The colour scale is symmetric about 0 and spans this percentile of ``|height|`` (100: the
        peak), so that a few sharp ridges (granular media) do not wash out the rest; values beyond
        it saturate and the colour bar shows arrows.

    Returns
    -------
    list of artists: the ``QuadMesh`` (and the colour bar and the gait line if drawn).
    """
    data = {"curl": fld.curl, "total_curvature": fld.total_curvature}
    if quantity not in data:
        raise InputError(f"quantity must be one of {sorted(data)}, got {quantity!r}")
    ax = _axes(ax)
    h = data[quantity][..., 0] / fld.body_length * scale
    deg = np.degrees(fld.axis)
    peak = float(np.max(np.abs(h))) or 1.0
    vmax = float(np.percentile(np.abs(h), clip_percentile)) or peak
    clipped = peak > vmax * (1 + 1e-9)
    mesh = ax.pcolormesh(deg, deg, h.T, cmap="RdBu_r", norm=TwoSlopeNorm(0.0, -vmax, vmax), shading="auto")
    artists = [mesh]
    ax.contour(deg, deg, h.T, levels=[0.0], colors="0.3", linewidths=0.6)
    if gait_amplitude is not None:
        s = np.linspace(0, 2 * np.pi, 200)
        (line,) = ax.plot(np.degrees(gait_amplitude * np.cos(s)), np.degrees(gait_amplitude * np.sin(s)),
                          "--", color="purple", lw=1.2, label=f"circle {np.degrees(gait_amplitude):.0f} deg")
        artists.append(line)
        ax.legend(handles=[line], loc="lower right", fontsize=7, framealpha=0.8)
    _decorate(ax, fld)
    name = "forward height function" if quantity == "curl" else "forward total curvature"
    if float(np.max(fld.nonlinearity)) > 0.0:  # the least-squares linear fit of a nonlinear map
        name += " (linearised)"
    ax.set_title(name, fontsize=10)
    if colorbar:
        factor = f" x{scale:g}" if scale != 1 else ""
        cb = ax.figure.colorbar(mesh, ax=ax, shrink=0.85, extend="both" if clipped else "neither")
        cb.set_label(f"BL/rad$^2${factor}")
        artists.append(cb)
    return artists


def plot_field_figure(fld: ConnectionField, title: str | None = None, gait_amplitude: float | None = None):
    """The Fig. 3 style figure: connection rows x, y, theta and the forward height function."""
    fig = new_figure(figsize=(17, 4.4), layout="constrained")
    axes = fig.subplots(1, 4)
    for ax, row in zip(axes[:3], ROWS):
        plot_connection(fld, row, ax=ax)
    plot_height(fld, ax=axes[3], gait_amplitude=gait_amplitude)
    if title:
        fig.suptitle(title, fontsize=11)
    return fig


def save(fig, path: str | Path, dpi: int = 120) -> Path:
    """Save a figure (format from the extension) and release it from pyplot if pyplot holds it;
    returns the path."""
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    close(fig)
    return path

"""Displacement-per-cycle plots: exact SE(2) values against the first-order predictions."""

from __future__ import annotations

from ._figure import axes as _new_axes
from ._figure import new_figure
from .fields import save  # noqa: F401  (re-exported for experiments)

SERIES = (
    ("displacement_per_cycle_bl", "exact (SE(2))", "k", "o-"),
    ("height_function_prediction_bl", "height function (curl, linearised)", "tab:red", "s--"),
    ("total_curvature_prediction_bl", "total curvature", "tab:purple", "^--"),
    ("velocity_line_integral_prediction_bl", "line integral of exact xi", "tab:blue", "x:"),
)


def plot_displacement_vs_amplitude(rows: list[dict], medium: str, ax=None):
    """Forward displacement per cycle (BL) against circle amplitude (deg) for one medium.

    ``rows`` are dicts with ``medium``, ``amplitude_deg`` and the keys of :data:`SERIES`.
    Returns the list of line artists.
    """
    ax = _new_axes(ax, figsize=(4.5, 3.8))
    sel = sorted((r for r in rows if r["medium"] == medium), key=lambda r: r["amplitude_deg"])
    amp = [r["amplitude_deg"] for r in sel]
    lines = []
    for key, label, color, style in SERIES:
        (ln,) = ax.plot(amp, [r[key] for r in sel], style, color=color, label=label, ms=4)
        lines.append(ln)
    ax.set_xlabel("circle amplitude (deg)")
    ax.set_ylabel("forward displacement per cycle (BL)")
    ax.set_title(medium, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return lines


def plot_circle_table(rows: list[dict], media=("viscous", "granular")):
    """One panel per medium; returns the figure."""
    fig = new_figure(figsize=(5.0 * len(media), 4.0), layout="constrained")
    axes = fig.subplots(1, len(media), squeeze=False)
    for ax, medium in zip(axes[0], media):
        plot_displacement_vs_amplitude(rows, medium, ax=ax)
    fig.suptitle("circular gait: displacement per cycle, exact and first-order predictions", fontsize=11)
    return fig

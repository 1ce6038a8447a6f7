"""Displacement-per-cycle plots: exact SE(2) values against the first-order predictions."""

from __future__ import annotations

from ._figure import axes as _new_axes
from ._figure import new_figure
from .fields import save  # noqa: F401  (re-exported for experiments)

SERIES = (
    ("displacement_per_cycle_bl", "exact (SE(2))", "k", "o-"),
    ("height_function_prediction_bl", "height function (curl, linearised)", "tab:red", "s--"),
    ("total_curvature_prediction_bl", "total curvature", "tab:purple", "^--"),
    ("velocity_line_integral_prediction_bl", r"line integral of exact $\xi$", "tab:blue", "x:"),
)


def plot_displacement_vs_amplitude(rows: list[dict], medium: str, ax=None, title: str | None = None):
    """Forward displacement per cycle (BL) against circle amplitude (deg) for one medium.

    ``rows`` are dicts with ``medium``, ``amplitude_deg`` and the keys of :data:`SERIES`;
    ``title`` names the medium on the axes (default: ``medium``). Returns the list of line artists.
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
    ax.set_title(title or medium, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return lines


def plot_circle_table(rows: list[dict], media=("viscous", "granular"), titles: dict | None = None,
                      subtitle: str | None = None):
    """One panel per medium (``titles[medium]`` names it on its panel); ``subtitle`` (e.g. the
    body and frame) goes under the figure title. Returns the figure."""
    fig = new_figure(figsize=(5.0 * len(media), 4.3), layout="constrained")
    axes = fig.subplots(1, len(media), squeeze=False)
    for ax, medium in zip(axes[0], media):
        plot_displacement_vs_amplitude(rows, medium, ax=ax, title=(titles or {}).get(medium))
    head = "rigid swimmer, circular gait: displacement per cycle, exact and first-order predictions"
    fig.suptitle(head + (f"\n{subtitle}" if subtitle else ""), fontsize=10)
    return fig

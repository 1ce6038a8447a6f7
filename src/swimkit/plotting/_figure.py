"""New figures without pyplot: :class:`matplotlib.figure.Figure` needs no backend (``savefig``
picks the renderer from the file's extension), so plotting never selects or switches one."""

from __future__ import annotations

import sys

from matplotlib.figure import Figure


def new_figure(**kwargs) -> Figure:
    """A figure not managed by pyplot (``figsize``, ``layout``, ... as for :class:`Figure`)."""
    return Figure(**kwargs)


def axes(ax=None, figsize=(4.2, 4.0)):
    """``ax``, or the single axes of a new :func:`new_figure` of ``figsize`` when ``ax`` is None."""
    if ax is None:
        ax = new_figure(figsize=figsize).add_subplot()
    return ax


def close(fig) -> None:
    """Release ``fig`` from pyplot if pyplot manages it (figures of :func:`new_figure` are not)."""
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close(fig)  # a no-op for a figure pyplot does not manage

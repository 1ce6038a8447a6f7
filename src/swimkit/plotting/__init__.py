"""swimkit.plotting: the only package that imports matplotlib.

It draws with the object-oriented API (:class:`matplotlib.figure.Figure`, no pyplot), so it
neither needs nor selects a backend: the ``swimkit`` command selects Agg itself, and a user's
choice (``matplotlib.use(...)``, an interactive session) is left alone. Every function takes a
result and an optional ``ax`` (a new, pyplot-free figure when omitted; pass axes from
``plt.subplots()`` to draw in an interactive figure) and returns the artists it drew.

Modules: :mod:`~swimkit.plotting.fields` (connection and height functions),
:mod:`~swimkit.plotting.displacement` (displacement-per-cycle tables),
:mod:`~swimkit.plotting.compliance` (Figs. G, shape, Velo), :mod:`~swimkit.plotting.optimization`
(Figs. optiR_1, optiR_2), :mod:`~swimkit.plotting.trajectory` (one simulated trajectory).
"""

from . import compliance, displacement, fields, optimization, trajectory
from ._figure import new_figure
from .displacement import plot_circle_table, plot_displacement_vs_amplitude
from .fields import plot_connection, plot_field_figure, plot_height, save
from .trajectory import plot_path, plot_shape_loop

__all__ = ["compliance", "displacement", "fields", "optimization", "trajectory", "new_figure", "save",
           "plot_connection", "plot_height", "plot_field_figure", "plot_displacement_vs_amplitude",
           "plot_circle_table", "plot_shape_loop", "plot_path"]

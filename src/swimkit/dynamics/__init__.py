"""swimkit.dynamics: forward simulation of compliant swimmers and its result.

:func:`simulate` integrates the body driven by a commanded gait through a joint model and returns
a :class:`Trajectory` (time series, the objects it was computed with, provenance; save and load
with :meth:`Trajectory.to_netcdf` / :meth:`Trajectory.from_netcdf`). :func:`spring_inverse`
computes the command that realises a target gait through series springs. No matplotlib here:
:meth:`Trajectory.plot` imports :mod:`swimkit.plotting` when called.
"""

from ..engine import ENGINES
from .forward import METHODS, simulate
from .inverse import InverseCommand, spring_inverse
from .trajectory import Trajectory

__all__ = ["simulate", "Trajectory", "spring_inverse", "InverseCommand", "METHODS", "ENGINES"]

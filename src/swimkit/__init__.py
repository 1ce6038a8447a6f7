"""swimkit: geometric mechanics, resistive force theory and compliance dynamics for limbless
swimmers in overdamped media (viscous fluids and granular media).

Conventions: SI units inside (m, s, rad, N); ``xi = A(alpha) alpha_dot`` (no minus sign); body
velocities in the body frame (default: the paper's weighted-average frame); displacements are
reported in body lengths (BL) only at the edges (CLI, figures, reports).
"""

from . import _numba_cache

_numba_cache.configure()  # before numba is imported: a writable kernel cache, or a temporary one

from ._version import __version__
from .dynamics import Trajectory, simulate
from .errors import ConvergenceError, InputError, SwimkitError
from .gaits import CircleGait, FourierGait, SampledGait
from .geometry.body import Body
from .joints import CableJoints, CustomJoint, LinearSpring, RigidJoints, StateDependentSpring
from .media import CustomMedium, GranularMedium, ViscousMedium, preset
from .mechanics.balance import balance
from .mechanics.connection import local_connection
from .mechanics.displacement import cycle_displacement
from .mechanics.fields import ShapeGrid, compute_field

__all__ = ["__version__", "Body", "ViscousMedium", "GranularMedium", "CustomMedium", "preset",
           "CircleGait", "FourierGait", "SampledGait", "RigidJoints", "LinearSpring", "StateDependentSpring",
           "CableJoints", "CustomJoint", "simulate", "Trajectory", "balance", "local_connection",
           "cycle_displacement", "ShapeGrid", "compute_field", "SwimkitError", "InputError", "ConvergenceError"]

"""The paper's robot: its joint range and cable geometry, in one place.

Every default that describes the physical robot of the paper is read from here.

- :data:`JOINT_LIMIT_DEG` (:data:`JOINT_LIMIT_RAD`): the joint range +-75 deg (``docs/model.md``
  section "The paper's setting": "joint range 75 degrees"). It is the cable scheme's hard stops
  and the box of the optimal gait in every command.
- :data:`SPOOL_DIAMETER`: the 9.5 mm inner diameter of the cable spools (the paper;
  ``docs/model.md``, the robot commands).
- :data:`PULLEY_RADIUS`, :data:`NOMINAL_LENGTH`: the cables' moment arm about the joint and their
  length at ``alpha = 0``, chosen for the 7.5 cm body (the paper gives neither; they scale the
  cable-length output only, not the dynamics; ``docs/dynamics.md``).

The cable geometry is declared with the cable model (:mod:`swimkit.joints.cable`, whose
``CableJoints`` defaults they are) and re-exported here under the robot's names.

>>> from swimkit.joints.paper_robot import JOINT_LIMIT_DEG, JOINT_LIMIT_RAD
>>> JOINT_LIMIT_DEG
75.0
>>> round(JOINT_LIMIT_RAD, 6)
1.308997
"""

from __future__ import annotations

import math

from .cable import DEFAULT_NOMINAL_LENGTH, DEFAULT_PULLEY_RADIUS, DEFAULT_SPOOL_DIAMETER

#: The robot's joint range: hard stops at +-this angle, deg (the paper: 75 deg).
JOINT_LIMIT_DEG: float = 75.0
#: :data:`JOINT_LIMIT_DEG` in rad (``math.radians(75.0)``).
JOINT_LIMIT_RAD: float = math.radians(JOINT_LIMIT_DEG)
#: Inner diameter of the cable spools, m (the paper: 9.5 mm).
SPOOL_DIAMETER: float = DEFAULT_SPOOL_DIAMETER
#: Moment arm of the cables about the joint, m (for the 7.5 cm body; scales cable lengths only).
PULLEY_RADIUS: float = DEFAULT_PULLEY_RADIUS
#: Length of each cable at ``alpha = 0``, m (likewise).
NOMINAL_LENGTH: float = DEFAULT_NOMINAL_LENGTH

__all__ = ["JOINT_LIMIT_DEG", "JOINT_LIMIT_RAD", "SPOOL_DIAMETER", "PULLEY_RADIUS", "NOMINAL_LENGTH"]

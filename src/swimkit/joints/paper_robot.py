"""The paper's robot: its joint range, cable geometry and servos, in one place.

Every default that describes the physical robot of the paper is declared here, with its source
(docs/actuator.md lists them in one table):

- :data:`JOINT_LIMIT_DEG` (:data:`JOINT_LIMIT_RAD`): the joint range +-75 deg (the paper: "joint
  range 75 degrees"). It is the cable scheme's hard stops and the box of the optimal gait in
  every command.
- :data:`SPOOL_DIAMETER`: the 9.5 mm inner diameter of the cable spools (the paper).
- :data:`PULLEY_RADIUS`: the cables' moment arm about the joint, 2 cm, and :data:`NOMINAL_LENGTH`
  their length at ``alpha = 0``: chosen for the 7.5 cm body (the paper gives neither). The moment
  arm sets the cable lengths of the robot commands and, with spool servos, the transmission from
  the servo to the joint (5.9 N m and 1.42 rad/s at the joint, docs/actuator.md).
- :data:`XL430_TABLE`, :data:`XL430_GEAR_RATIO`, :data:`XL430_VOLTAGE`: the 2XL430-W250 servo's
  datasheet (ROBOTIS e-manual): stall torque, stall current and no-load speed per supply voltage.

>>> from swimkit.joints.paper_robot import JOINT_LIMIT_DEG, JOINT_LIMIT_RAD
>>> JOINT_LIMIT_DEG
75.0
>>> round(JOINT_LIMIT_RAD, 6)
1.308997
"""

from __future__ import annotations

import math

#: The robot's joint range: hard stops at +-this angle, deg (the paper: 75 deg).
JOINT_LIMIT_DEG: float = 75.0
#: :data:`JOINT_LIMIT_DEG` in rad (``math.radians(75.0)``).
JOINT_LIMIT_RAD: float = math.radians(JOINT_LIMIT_DEG)
#: Inner diameter of the cable spools, m (the paper: pulleys of 9.5 mm inner diameter).
SPOOL_DIAMETER: float = 0.0095
#: Moment arm of the cables about the joint, m (a choice for the 7.5 cm body).
PULLEY_RADIUS: float = 0.02
#: Length of each cable at ``alpha = 0``, m (a choice; it shifts the cable lengths only).
NOMINAL_LENGTH: float = 0.05
#: The 2XL430-W250 datasheet (ROBOTIS e-manual, "2XL430-W250-T", specifications table): supply
#: voltage V -> (stall torque N m, stall current A, no-load speed rev/min), at the output shaft.
XL430_TABLE: dict = {9.0: (1.0, 1.0, 47.0), 11.1: (1.4, 1.3, 57.0), 12.0: (1.5, 1.4, 61.0)}
#: Its gear reduction.
XL430_GEAR_RATIO: float = 257.4
#: Its recommended supply voltage, V.
XL430_VOLTAGE: float = 11.1
XL430_SOURCE = "ROBOTIS e-manual, 2XL430-W250-T specifications (stall torque, stall current, no-load speed)"

__all__ = ["JOINT_LIMIT_DEG", "JOINT_LIMIT_RAD", "SPOOL_DIAMETER", "PULLEY_RADIUS", "NOMINAL_LENGTH",
           "XL430_TABLE", "XL430_GEAR_RATIO", "XL430_VOLTAGE", "XL430_SOURCE"]

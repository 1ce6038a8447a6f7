"""Joint models behind one interface: rigid, linear and state-dependent springs, the cable scheme,
and a user's own."""

from .actuator import TorqueLimited
from .base import JointModel, RigidJoints, torque_scale
from .cable import CableJoints
from .springs import CustomJoint, LinearSpring, StateDependentSpring

__all__ = ["JointModel", "RigidJoints", "LinearSpring", "StateDependentSpring", "CableJoints",
           "CustomJoint", "torque_scale", "TorqueLimited"]

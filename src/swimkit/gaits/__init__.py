"""Gaits: closed, periodic shape trajectories alpha(t) (or commands psi(t))."""

from .base import Gait, check_joint_limits
from .circle import CircleGait
from .fourier import FourierGait
from .shifted import PhaseShifted
from .sampled import SampledGait
from .gait_csv import read_gait_csv, write_gait_csv
from .serpenoid import SerpenoidGait

__all__ = ["Gait", "CircleGait", "FourierGait", "SampledGait", "SerpenoidGait", "PhaseShifted", "check_joint_limits",
           "read_gait_csv", "write_gait_csv"]

"""Shared fixtures: small simulations reused by several test files (computed once per session)."""

from math import radians

import pytest

import swimkit as sk
from swimkit.runs import compliance
from swimkit.runs.swimmer import SwimmerConfig


@pytest.fixture(scope="session")
def cable_trajectory():
    """The cable scheme at G = 0, 0.5, 1 in the granular preset: 2 cycles of 40 steps, coarse body."""
    cmd = sk.CircleGait(amplitude=radians(60), period=10)
    med = sk.preset("granular")
    joints = sk.CableJoints.for_command(cmd, [0.0, 0.5, 1.0], med, 0.1)
    return sk.simulate(sk.Body.paper_robot(elements_per_link=4, head_elements=2), med, joints, cmd, cycles=2,
                       steps_per_cycle=40)


@pytest.fixture(scope="session")
def compliance_result():
    """A coarse compliance study (granular, cable scheme at G = 0 and 1)."""
    config = compliance.CompliantRunConfig(swimmer=SwimmerConfig(medium="granular", elements_per_link=4),
                                           G_values=(0.0, 1.0), cycles=2, discard=1, steps_per_cycle=40,
                                           grid_points=5)
    return compliance.run(config)

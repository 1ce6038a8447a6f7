"""The application floor: the requests a user can make by name, built from shared specs.

It holds the specs (:mod:`swimkit.runs.specs`): each field declares its unit,
range, default, command-line flag and help text once (:mod:`swimkit.runs.params`), and the joint
specs are the one builder of a run's joint model (``JointsSpec.build``); :mod:`swimkit.runs.claims` is the first request on it (``swimkit claims``).
The runs behind the commands live here too, on :mod:`swimkit.runs.swimmer` (``SwimmerConfig``,
the medium and body of a run): :mod:`swimkit.runs.prescribed` (rigid joints),
:mod:`swimkit.runs.compliance` (springs or cables at several G or K), :mod:`swimkit.runs.optimize`
(the optimal gait and its command), :mod:`swimkit.runs.obstacles`.
"""

from .params import Param, param
from .specs import CablesSpec, GaitSpec, JointsSpec, RigidSpec, RunSpec, SpringsSpec, SwimmerSpec, joints_spec

__all__ = ["Param", "param", "SwimmerSpec", "JointsSpec", "RigidSpec", "SpringsSpec", "CablesSpec",
           "GaitSpec", "RunSpec", "joints_spec"]

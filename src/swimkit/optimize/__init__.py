"""swimkit.optimize: the optimal emergent gait (:mod:`~swimkit.optimize.emergent`) and the
commands that realise it through compliant joints (:mod:`~swimkit.optimize.commands`)."""

from .commands import (EndToEndResult, SynthesisResult, SynthesisSettings, cable_joints_for_target,
                       optimize_command_end_to_end, synthesize_commands)
from .emergent import EmergentOptimum, EmergentProblem, GaitScore, optimize_emergent_gait

__all__ = ["EmergentProblem", "EmergentOptimum", "GaitScore", "optimize_emergent_gait", "SynthesisSettings",
           "SynthesisResult", "synthesize_commands", "EndToEndResult", "optimize_command_end_to_end",
           "cable_joints_for_target"]

"""swimkit.analysis: measured data against the model.

Modules: :mod:`~swimkit.analysis.tracking` (tracked trials: cycles, displacement per cycle, spread over
trials), :mod:`~swimkit.analysis.kinematics` (markers to shape and pose),
:mod:`~swimkit.analysis.synthetic` (simulated runs as tracked trials),
:mod:`~swimkit.analysis.drag` (drag tests), :mod:`~swimkit.analysis.calibration` (model
parameters fitted to trials), :mod:`~swimkit.analysis.preset_file` (fitted models as TOML). The
energetics of a run (work, efficiencies, power series) is :mod:`swimkit.mechanics.energetics`, the
obstacle run (outcomes and metrics among pillars) :mod:`swimkit.runs.obstacles`.
"""

from . import calibration, drag, kinematics, preset_file, synthetic, tracking

__all__ = ["calibration", "drag", "kinematics", "preset_file", "synthetic", "tracking"]

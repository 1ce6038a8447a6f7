"""swimkit.analysis: analyses of simulated runs and of measured data against the model.

Modules: :mod:`~swimkit.analysis.energetics` (work, efficiencies, power series of a run);
:mod:`~swimkit.analysis.tracking` (tracked trials: cycles, displacement per cycle, spread over
trials), :mod:`~swimkit.analysis.kinematics` (markers to shape and pose),
:mod:`~swimkit.analysis.synthetic` (simulated runs as tracked trials),
:mod:`~swimkit.analysis.drag` (drag tests), :mod:`~swimkit.analysis.calibration` (model
parameters fitted to trials), :mod:`~swimkit.analysis.preset_file` (fitted models as TOML). The
obstacle run (outcomes and metrics among pillars) is :mod:`swimkit.runs.obstacles`.
"""

from . import calibration, drag, energetics, kinematics, preset_file, synthetic, tracking

__all__ = ["energetics", "calibration", "drag", "kinematics", "preset_file", "synthetic", "tracking"]

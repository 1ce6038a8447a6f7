"""Analyses of simulated runs: energetics (:mod:`.energetics`), obstacle outcomes and metrics
(:mod:`.obstacles`)."""

from . import energetics
from .obstacles import ObstacleConfig, ObstacleResult, ObstacleRun, read_command_csv, run, run_trials, trial_grid

__all__ = ["energetics", "ObstacleConfig", "ObstacleResult", "ObstacleRun", "read_command_csv", "run", "run_trials",
           "trial_grid"]

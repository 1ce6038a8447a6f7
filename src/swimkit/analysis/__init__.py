"""Analyses of simulated runs: obstacle outcomes and metrics (:mod:`.obstacles`)."""

from .obstacles import ObstacleConfig, ObstacleResult, ObstacleRun, read_command_csv, run, run_trials, trial_grid

__all__ = ["ObstacleConfig", "ObstacleResult", "ObstacleRun", "read_command_csv", "run", "run_trials", "trial_grid"]

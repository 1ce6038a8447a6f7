"""Analyses of simulated runs: energetics (:mod:`swimkit.analysis.energetics`)."""

from . import energetics

__all__ = ["energetics"]

"""Analyses of simulated runs (energetics: :mod:`swimkit.analysis.energetics`)."""

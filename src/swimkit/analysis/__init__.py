"""Analyses of simulated runs: obstacle outcomes and metrics (:mod:`.obstacles`)."""

"""The application floor: named computations as frozen requests and their results (one door for the CLI,
studies, figures and the explorer)."""

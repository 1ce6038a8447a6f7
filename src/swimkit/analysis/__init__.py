"""swimkit.analysis: measured data against the model (tracked trials, drag tests, calibration).

Import the modules themselves (e.g. :mod:`swimkit.analysis.tracking`); this package file stays
minimal so that several analyses can live side by side.
"""

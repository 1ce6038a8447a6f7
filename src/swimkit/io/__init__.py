"""swimkit.io: storing results and the objects they were computed with.

:mod:`swimkit.io.objects` turns bodies, media, joint models and gaits into JSON records and back
(``to_record``/``from_record``).
Tracked trials (motion capture): :mod:`~swimkit.io.motive` (OptiTrack Motive CSV),
:mod:`~swimkit.io.c3dfile` (C3D), :mod:`~swimkit.io.plaincsv` (plain CSV), all returning a
:class:`~swimkit.io.markers.MarkerTrial`; :func:`read_trial` / :func:`write_trial` pick the format.
The results themselves save and load through their own methods
(:meth:`swimkit.dynamics.Trajectory.to_netcdf` / ``from_netcdf``, and likewise
:class:`~swimkit.mechanics.fields.ConnectionField` and the compliance study's result).
"""

from .markers import DEFAULT_MARKERS, MarkerTrial, parse_marker_names
from .objects import (NotRestoredWarning, decode_value, encode_value, from_json, from_record, is_restorable, register,
                      registered, to_json, to_record)

__all__ = ["to_record", "from_record", "to_json", "from_json", "encode_value", "decode_value", "register",
           "registered", "is_restorable", "NotRestoredWarning", "MarkerTrial", "DEFAULT_MARKERS", "parse_marker_names",
           "read_trial", "write_trial", "detect_format", "TRIAL_FORMATS"]
from .trials import FORMATS as TRIAL_FORMATS  # noqa: E402
from .trials import detect_format, read_trial, write_trial  # noqa: E402

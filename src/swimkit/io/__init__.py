"""swimkit.io: storing results and the objects they were computed with.

:mod:`swimkit.io.objects` turns bodies, media, joint models and gaits into JSON records and back
(``to_record``/``from_record``). The results themselves save and load through their own methods
(:meth:`swimkit.dynamics.Trajectory.to_netcdf` / ``from_netcdf``, and likewise
:class:`~swimkit.mechanics.fields.ConnectionField` and the compliance study's result).
"""

from .objects import (NotRestoredWarning, decode_value, encode_value, from_json, from_record, is_restorable, register,
                      registered, to_json, to_record)

__all__ = ["to_record", "from_record", "to_json", "from_json", "encode_value", "decode_value", "register",
           "registered", "is_restorable", "NotRestoredWarning"]

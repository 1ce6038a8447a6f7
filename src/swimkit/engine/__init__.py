"""Where the physics runs: the compiled kernels or the generic Python driver, and their settings.

:func:`choose` picks the engine of a computation: ``"compiled"`` (:mod:`swimkit.kernels`) when
every object in it has a compiled law (``kernel_spec()`` is not None: the built-in media, the
linear springs and the cable scheme, the built-in force terms), else ``"generic"``
(:mod:`.generic`, numpy, for a user's own medium, joint law or force term). Both read one
:class:`SolverSettings`.
"""

from __future__ import annotations

from ..errors import InputError
from .settings import DEFAULT_SETTINGS, SolverSettings

_NO_GENERIC_SERVO = ("the spool servos of the cable scheme run on the compiled engine only (the generic driver "
                     "has no spool state); drop servo= or use only built-in media and force terms")

#: Engine choices: ``auto`` (compiled where every part has a compiled law), ``compiled``, ``generic``.
ENGINES = ("auto", "compiled", "generic")


def choose(engine: str, medium, joints=None, terms=(), batch: int = 1, n_joints: int = 2) -> str:
    """``"compiled"`` or ``"generic"`` for a computation with these parts (see the module docstring).

    Raises
    ------
    InputError
        For an unknown ``engine``, or ``"compiled"`` with a part that has no compiled law.
    """
    if engine not in ENGINES:
        raise InputError(f"engine must be one of {ENGINES}, got {engine!r}")
    servo = getattr(joints, "servo", None) is not None
    if engine == "generic":
        if servo:
            raise InputError(_NO_GENERIC_SERVO, "engine")
        return "generic"
    missing = []
    if medium.kernel_spec() is None:
        missing.append(type(medium).__name__)
    if joints is not None and not joints.is_rigid and joints.kernel_spec(batch, n_joints) is None:
        missing.append(type(joints).__name__)
    missing += [type(t).__name__ for t in terms if t.kernel_spec() is None]
    if missing and servo:
        raise InputError(f"{_NO_GENERIC_SERVO} (no compiled law for {', '.join(missing)})", "engine")
    if missing:
        if engine == "compiled":
            raise InputError(f"engine 'compiled' has no compiled law for {', '.join(missing)}; use engine='generic' "
                             "or 'auto'")
        return "generic"
    return "compiled"


__all__ = ["ENGINES", "SolverSettings", "DEFAULT_SETTINGS", "choose"]

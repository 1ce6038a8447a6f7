"""Exceptions raised by swimkit.

``InputError`` is a user's mistake (a parameter out of its allowed range); the CLI prints its
message on one line and exits with code 2. ``ConvergenceError`` means a numerical solver did not
reach its tolerance; swimkit never returns an unconverged or non-finite result silently.
"""


class SwimkitError(Exception):
    """Base class of every error swimkit raises on purpose."""


class InputError(SwimkitError, ValueError):
    """A parameter is outside its allowed range; the message names it and the range.

    The message names the library's own parameters (``drag_ratio``, ``end_to_end``); ``parameters``
    lists the names it uses, so that a front end can put its own spelling in their place (the CLI
    shows its flags, e.g. ``--drag-ratio``).
    """

    def __init__(self, message: str = "", parameters: str | tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.parameters = (parameters,) if isinstance(parameters, str) else tuple(parameters)


class ConvergenceError(SwimkitError, RuntimeError):
    """A numerical solver did not converge to its tolerance."""

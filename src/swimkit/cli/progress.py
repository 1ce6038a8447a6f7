"""Progress of long commands: a bar on a terminal, periodic lines elsewhere, nothing with --quiet.

A :class:`Progress` is handed to the library as the callbacks its long functions take
(``progress(step, n)`` of :func:`~swimkit.dynamics.forward.simulate`, ``progress(done, total)``
of field computations, stage names of the optimisation). On a terminal it draws a tqdm bar (shown
from the start, so that a first-use compile is not silent); off a terminal (a log file, CI, a
pipe) it prints a line ``swimkit CMD: STAGE 40% (12.3 s)`` at most every :attr:`every_s` seconds
and at the end of each stage, so that a long run is never silent.
"""

from __future__ import annotations

import sys
import time


class Progress:
    """Progress reporting of one command.

    Parameters
    ----------
    command : str
        The subcommand's name (prefix of the lines).
    enabled : bool
        False with ``--quiet``.
    terminal : bool or None
        Draw a bar (True) or print lines (False); None: whether stderr is a terminal.
    every_s : float
        Least time between two lines off a terminal, s.
    """

    def __init__(self, command: str, enabled: bool = True, terminal: bool | None = None, every_s: float = 5.0,
                 stream=None) -> None:
        self.command = command
        self.enabled = enabled
        self.stream = sys.stderr if stream is None else stream
        self.terminal = self.stream.isatty() if terminal is None else terminal
        self.every_s = every_s
        self._bar = None
        self._stage = ""
        self._unit = ""
        self._t0 = time.perf_counter()
        self._last = -1e9
        self._total = 0
        self._done = 0

    # -- stages -------------------------------------------------------------------------------
    def stage(self, name: str, total: int = 0, unit: str = "step") -> "Progress":
        """Start stage ``name`` of ``total`` units (0: unknown); returns self (the callback)."""
        self.close_stage()
        self._stage, self._total, self._unit, self._done = name, total, unit, 0
        self._t0 = time.perf_counter()
        if not self.enabled:
            return self
        if self.terminal:
            from tqdm import tqdm

            self._bar = tqdm(total=total or None, desc=f"{self.command}: {name}", unit=unit, file=self.stream,
                             leave=False, dynamic_ncols=True)
        else:
            self._line(f"{name} ...")
            self._last = time.perf_counter()
        return self

    def __call__(self, done: int, total: int | None = None) -> None:
        """Units done in the current stage (the library's ``progress(step, n)`` callback)."""
        self._done = done
        if total is not None:
            self._total = total
        if not self.enabled:
            return
        if self._bar is not None:
            if total is not None and self._bar.total != total:
                self._bar.total = total
            self._bar.n = done
            self._bar.refresh()
            return
        now = time.perf_counter()
        if not self.terminal and now - self._last >= self.every_s:
            self._last = now
            self._line(f"{self._stage} {self._fraction()} ({now - self._t0:.1f} s)")

    def _fraction(self) -> str:
        if self._total:
            return f"{100.0 * self._done / self._total:.0f}% ({self._done}/{self._total} {self._unit}s)"
        return f"{self._done} {self._unit}s"

    def close_stage(self) -> None:
        """End the current stage (a line with its time off a terminal)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        elif self.enabled and not self.terminal and self._stage:
            self._line(f"{self._stage} done in {time.perf_counter() - self._t0:.1f} s")
        self._stage = ""

    def note(self, message: str) -> None:
        """A one-off line (e.g. an estimate before a long computation), unless --quiet."""
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.write(f"swimkit {self.command}: {message}", file=self.stream)
        else:
            self._line(message)

    def _line(self, message: str) -> None:
        print(f"swimkit {self.command}: {message}", file=self.stream, flush=True)

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close_stage()


def for_args(args, command: str) -> Progress:
    """The :class:`Progress` of a command's ``--quiet`` option."""
    return Progress(command, enabled=not getattr(args, "quiet", False))

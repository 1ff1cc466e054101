"""Wall time per phase of one command (``auvsym dock --timings``), recorded where the work is done.

A command starts a :class:`Phases` recorder with :func:`recording`; code anywhere below it marks its
work with ``with phase("solve"):``, which costs nothing when no recorder is active. Phases nest: time
inside an inner phase counts for the inner one only, so a guess flown while a problem is being built
is not counted twice, and the phases add up to the recorded wall time.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import time
from collections.abc import Iterator

__all__ = ["Phases", "recording", "phase", "since_process_start"]

_ACTIVE: contextvars.ContextVar[Phases | None] = contextvars.ContextVar("auvsym_phases", default=None)


class Phases:
    """Exclusive wall time [s] per phase name (``time.perf_counter``).

    Parameters
    ----------
    names : sequence of str
        The phases, in report order (each reported, 0 if never entered); another name entered later is
        appended.

    Attributes
    ----------
    seconds : dict of str to float
        Wall time per phase [s].
    """

    def __init__(self, names=()):
        self.seconds = dict.fromkeys(names, 0.0)
        self._stack: list[str] = []
        self._since = 0.0

    @contextlib.contextmanager
    def __call__(self, name: str) -> Iterator[None]:
        """Count the wall time of the ``with`` block for ``name`` (an enclosing phase pauses meanwhile)."""
        self._switch(name, push=True)
        try:
            yield
        finally:
            self._switch(None, push=False)

    def _switch(self, name: str | None, push: bool) -> None:
        now = time.perf_counter()
        if self._stack:
            current = self._stack[-1]
            self.seconds[current] = self.seconds.get(current, 0.0) + now - self._since
        if push:
            self._stack.append(name)
        else:
            self._stack.pop()
        self._since = now

    def add(self, name: str, seconds: float) -> None:
        """Count ``seconds`` for ``name`` (measured elsewhere, e.g. before the recorder started)."""
        self.seconds[name] = self.seconds.get(name, 0.0) + seconds

    def report(self) -> str:
        """The block ``--timings`` prints: one line per phase and the total, seconds of wall time."""
        width = max(len(n) for n in [*self.seconds, "total"])
        lines = [f"  {name:<{width}}  {value:6.2f} s" for name, value in self.seconds.items()]
        lines.append(f"  {'total':<{width}}  {sum(self.seconds.values()):6.2f} s")
        return "timings (wall):\n" + "\n".join(lines)


@contextlib.contextmanager
def recording(phases: Phases) -> Iterator[Phases]:
    """Make ``phases`` the recorder of :func:`phase` within the block."""
    token = _ACTIVE.set(phases)
    try:
        yield phases
    finally:
        _ACTIVE.reset(token)


def phase(name: str) -> contextlib.AbstractContextManager:
    """``with phase(name):`` counts the block for ``name`` in the active recorder (a no-op without one)."""
    recorder = _ACTIVE.get()
    return contextlib.nullcontext() if recorder is None else recorder(name)


def since_process_start() -> float | None:
    """Seconds of wall time since this process started (Linux: ``/proc``), or None where unknown.

    The process start is counted in clock ticks since boot, so this has the tick's resolution (10 ms).
    """
    try:
        with open(f"/proc/{os.getpid()}/stat", encoding="ascii") as handle:
            fields = handle.read().rsplit(")", 1)[1].split()
        started = int(fields[19]) / os.sysconf("SC_CLK_TCK")  # field 22 of stat(5), after pid and comm
        return time.clock_gettime(time.CLOCK_BOOTTIME) - started
    except (OSError, ValueError, IndexError, AttributeError):
        return None

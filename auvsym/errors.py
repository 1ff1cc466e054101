"""Exceptions raised by auvsym, each naming the file, key and problem it is about."""

from __future__ import annotations

__all__ = ["AuvsymError", "VehicleError", "UnitError"]


class AuvsymError(Exception):
    """Base class of every error auvsym raises on purpose (the CLI prints these as one line)."""


class VehicleError(AuvsymError, ValueError):
    """A vehicle table is malformed or physically impossible.

    Parameters
    ----------
    problem : str
        What is wrong, with the allowed values or range.
    file : str, optional
        The vehicle file (or "overrides") the problem was found in.
    key : str, optional
        The dotted key, e.g. ``surge.Xuu.units``.
    """

    def __init__(self, problem: str, *, file: str | None = None, key: str | None = None):
        self.problem = problem
        self.file = file
        self.key = key
        where = ": ".join(_printable(part) for part in (file, key) if part)
        super().__init__(f"{where}: {problem}" if where else problem)


def _printable(text: str, limit: int = 100) -> str:
    """``text`` for a one-line message: control characters escaped, long names shortened."""
    text = str(text)
    if text.isprintable() and len(text) <= limit:
        return text
    shown = repr(text[:limit])[1:-1]
    return shown + (f"... ({len(text)} characters)" if len(text) > limit else "")


class UnitError(AuvsymError, ValueError):
    """A unit string cannot be parsed or does not match the expected dimension."""

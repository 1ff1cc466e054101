"""Helpers shared by the command modules."""

from __future__ import annotations

import io
from pathlib import Path

from ..errors import AuvsymError
from ..io import atomic_write_bytes

__all__ = ["save_figure", "FIGURE_FORMATS"]

FIGURE_FORMATS = ("png", "pdf", "svg")


def save_figure(figure, path: Path) -> Path:
    """Render a matplotlib figure to ``path`` atomically; the format follows the suffix."""
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in FIGURE_FORMATS:
        raise AuvsymError(f"{path}: a figure file ends in {', '.join('.' + f for f in FIGURE_FORMATS)}")
    buffer = io.BytesIO()
    figure.savefig(buffer, format=fmt, dpi=120)
    return atomic_write_bytes(path, buffer.getvalue())

"""Write fitted coefficients back as a small vehicle variant file (``[vehicle] base = ...`` + entries)."""

from __future__ import annotations

import json
import math
import os
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..errors import AuvsymError
from ..io import atomic_write_text
from ..schema import schema
from ..vehicle import Vehicle, bundled_vehicles, load_vehicle

__all__ = ["FittedEntry", "confidence_from_ci", "write_variant"]

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,63}")

#: Relative 95 % confidence half-width -> table confidence level (upper limits, checked in order).
CONFIDENCE_FROM_RELATIVE_CI = (("high", 0.05), ("medium", 0.20), ("low", 0.50))


@dataclass(frozen=True)
class FittedEntry:
    """One fitted table value in the schema's units, with the provenance to write beside it."""

    key: str
    value: float
    source: str
    confidence: str
    note: str = ""


def confidence_from_ci(value: float, half_width: float) -> str:
    """Table confidence of an estimate from its 95 % confidence half-width.

    ``half_width / |value|`` at most 5 % gives "high", 20 % "medium", 50 % "low", else "placeholder".

    Parameters
    ----------
    value : float
        The estimate (any units).
    half_width : float
        Half the width of its 95 % confidence interval (same units as ``value``).

    Returns
    -------
    str
        ``"high"``, ``"medium"``, ``"low"`` or ``"placeholder"`` (also for a zero value or an
        infinite or NaN half-width).
    """
    if value == 0 or not math.isfinite(half_width):
        return "placeholder"
    relative = abs(half_width / value)
    for level, limit in CONFIDENCE_FROM_RELATIVE_CI:
        if relative <= limit:
            return level
    return "placeholder"


def _fitted_title(title: str) -> str:
    return title if title.endswith("(fitted)") else f"{title} (fitted)"


def _base_reference(base: str | Path, out: Path) -> str:
    """How the variant names its base: the bundled name, or the base file's path relative to ``out``."""
    text = str(base)
    if _NAME.fullmatch(text) and text in bundled_vehicles():
        return text
    return os.path.relpath(Path(base).resolve(), out.resolve().parent)


def write_variant(out: str | Path, base: str | Path, entries: list[FittedEntry], *, name: str | None = None,
                  title: str | None = None, description: str = "") -> Vehicle:
    """Write a vehicle file that takes everything from ``base`` except the fitted ``entries``.

    Parameters
    ----------
    out : str or Path
        The new TOML file (written atomically).
    base : str or Path
        Bundled vehicle name or path of the vehicle file the fit started from.
    entries : list of FittedEntry
    name : str, optional
        ``[vehicle] name`` (a letter then letters, digits, ``_``); default: the file stem.
    title, description : str, optional

    Returns
    -------
    Vehicle
        The new vehicle, loaded back from ``out`` (so the file is known to be valid).
    """
    out = Path(out)
    name = name or re.sub(r"\W", "_", out.stem)
    if not _NAME.fullmatch(name):
        raise AuvsymError(f"vehicle name {name!r} must be a letter then letters, digits or '_' (at most 64)")
    base_vehicle = load_vehicle(base)
    specs = schema()
    lines = ["# Written by auvsym identification: fitted entries on top of the base vehicle.", "",
             "[vehicle]", f"name = {json.dumps(name)}", f"base = {json.dumps(_base_reference(base, out))}",
             f"title = {json.dumps(title or _fitted_title(base_vehicle.title))}",
             f"description = {json.dumps(description or 'coefficients fitted by auvsym from measured data')}"]
    overrides = {}
    for entry in entries:
        spec = specs[entry.key]
        if not math.isfinite(entry.value):
            raise AuvsymError(f"fitted {entry.key} is not finite ({entry.value})")
        item = {"value": float(entry.value), "units": spec.units, "source": entry.source,
                "confidence": entry.confidence, "note": entry.note}
        overrides[entry.key] = item
        lines += ["", f"[{spec.group}.{entry.key}]"]
        lines += [f"{name} = {json.dumps(item[name])}" for name in ("value", "units", "source", "confidence", "note")]
    base_vehicle.with_overrides(**overrides)  # validates values and physics before anything is written
    text = "\n".join(lines) + "\n"
    tomllib.loads(text)
    atomic_write_text(out, text)
    return load_vehicle(out)

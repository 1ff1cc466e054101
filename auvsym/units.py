"""Unit checking and conversion at the user boundary (values are stored in the schema's units)."""

from __future__ import annotations

import functools

from .errors import UnitError

__all__ = ["convert"]

_MAX_UNIT_LENGTH = 64


@functools.cache
def _registry():
    import pint  # imported lazily: only files written in other units pay for it

    registry = pint.UnitRegistry()
    registry.define("RPM = revolution / minute")
    return registry


def _parse(units: str):
    if not isinstance(units, str) or not units.strip() or len(units) > _MAX_UNIT_LENGTH:
        raise UnitError(f"units must be a non-empty string of at most {_MAX_UNIT_LENGTH} characters")
    text = "dimensionless" if units.strip() == "-" else units
    try:
        parsed = _registry().parse_expression(text.replace("^", "**"))
    except Exception as exc:  # pint raises many types for bad text; all mean "not a unit"
        raise UnitError(f"cannot read units {units!r} ({type(exc).__name__})") from None
    if not hasattr(parsed, "units") or parsed.magnitude != 1:
        raise UnitError(f"units {units!r} must be a unit, not a number or a scaled quantity")
    return parsed.units


def convert(value: float, units: str, target: str) -> float:
    """Convert ``value`` from ``units`` to ``target`` units.

    Parameters
    ----------
    value : float
        The number as written by the user.
    units, target : str
        Unit strings such as ``"kg/(m rad)"``, ``"deg"``, ``"N/RPM^2"``; ``"-"`` means dimensionless.

    Returns
    -------
    float
        ``value`` expressed in ``target`` units.

    Raises
    ------
    UnitError
        If either string is not a unit or the dimensions differ.
    """
    if units == target:
        return value
    source_units, target_units = _parse(units), _parse(target)
    registry = _registry()
    quantity = registry.Quantity(value, source_units)
    if not quantity.is_compatible_with(target_units):
        raise UnitError(f"units {units!r} do not match the expected {target!r}")
    return float(quantity.to(target_units).magnitude)

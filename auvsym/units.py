"""Unit checking and conversion at the user boundary (values are stored in the schema's units)."""

from __future__ import annotations

import functools
import math
import re

from .errors import UnitError

__all__ = ["is_finite_number", "convert", "base_units"]

#: pint base units -> SI base-unit symbols, with the radian as a base unit (as FMI and Modelica count it).
_BASE_SYMBOLS = {"kilogram": "kg", "meter": "m", "second": "s", "ampere": "A", "kelvin": "K", "mole": "mol",
                 "candela": "cd", "radian": "rad"}

_MAX_UNIT_LENGTH = 64
_MAX_EXPONENT = 12
_TOKEN = re.compile(r"\s*(?:(?P<name>[A-Za-z_][A-Za-z_0-9]*)|(?P<number>[0-9]+(?:\.[0-9]+)?)|(?P<op>\*\*|[-*/^()]))")
_POWER = ("^", "**")
#: Conversions done without pint, each a product by a factor that is bit for bit pint's (the tests compare
#: them): the bundled vehicles write their angles in degrees, and importing pint and building its registry
#: costs most of a second of every run that loads one.
_EXACT_FACTORS = {("deg", "rad"): math.pi / 180}


@functools.cache
def _registry():
    import pint  # imported lazily: only files written in other units pay for it

    registry = pint.UnitRegistry()
    registry.define("RPM = revolution / minute")
    return registry


def is_finite_number(value: object) -> bool:
    """True for a finite real number from a file: not a bool, and not a TOML integer too large for a float.

    Parameters
    ----------
    value : object
        A value as parsed (TOML, JSON).

    Returns
    -------
    bool
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def _check_syntax(units: str) -> None:
    """Accept unit names, ``*``, ``/``, parentheses, a leading ``1`` and small integer powers only.

    pint evaluates arithmetic in unit strings; a chain such as ``9^9^9`` would run for ever, so
    anything beyond products and quotients of units with exponents up to 12 is refused first.
    """
    rule = (f"units {units!r} may contain only unit names, '*', '/', parentheses and integer powers "
            f"'^n' with |n| <= {_MAX_EXPONENT}")
    tokens, position = [], 0
    stripped = units.rstrip()
    while position < len(stripped):
        match = _TOKEN.match(stripped, position)
        if not match:
            raise UnitError(rule)
        tokens.append((match.lastgroup, match.group(match.lastgroup)))
        position = match.end()
    for i, (kind, text) in enumerate(tokens):
        previous = tokens[i - 1][1] if i else None
        following = tokens[i + 1][1] if i + 1 < len(tokens) else None
        if text == "-" and previous not in _POWER:
            raise UnitError(rule)
        if kind == "number":
            exponent = previous in _POWER or (previous == "-" and i >= 2 and tokens[i - 2][1] in _POWER)
            if exponent and (float(text) != int(float(text)) or float(text) > _MAX_EXPONENT or following in _POWER):
                raise UnitError(rule)
            if not exponent and text != "1":
                raise UnitError(rule)


def _parse(units: str):
    if not isinstance(units, str) or not units.strip() or len(units) > _MAX_UNIT_LENGTH:
        raise UnitError(f"units must be a non-empty string of at most {_MAX_UNIT_LENGTH} characters")
    text = "dimensionless" if units.strip() == "-" else units
    if text != "dimensionless":
        _check_syntax(text)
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
    factor = _EXACT_FACTORS.get((units, target))
    if factor is not None and is_finite_number(value):
        return float(value) * factor
    source_units, target_units = _parse(units), _parse(target)
    registry = _registry()
    try:
        quantity = registry.Quantity(value, source_units)
        compatible = quantity.is_compatible_with(target_units)
        converted = float(quantity.to(target_units).magnitude) if compatible else None
    except Exception as exc:  # pint: offset units in products, overflow, ...; all mean "cannot convert"
        raise UnitError(f"cannot convert {units!r} to {target!r} ({type(exc).__name__})") from None
    if converted is None:
        raise UnitError(f"units {units!r} do not match the expected {target!r}")
    return converted


def base_units(units: str) -> tuple[float, dict[str, int]]:
    """Express ``units`` in SI base units, the radian counted as a base unit (as FMI and Modelica do).

    Parameters
    ----------
    units : str
        A unit string as in the vehicle tables (``"kg/(m rad)"``, ``"N/RPM^2"``, ``"deg"``; ``"-"`` is
        dimensionless).

    Returns
    -------
    factor : float
        The value of one ``units`` in the base units (``RPM`` -> 2 pi / 60).
    exponents : dict of str to int
        Base-unit symbol (``kg``, ``m``, ``s``, ``A``, ``K``, ``mol``, ``cd``, ``rad``) -> integer
        exponent, zero exponents left out (``"N/RPM^2"`` -> ``{"kg": 1, "m": 1, "rad": -2}``).

    Raises
    ------
    UnitError
        The string is not a unit, or it reduces to a base unit outside the list above or to a
        non-integer power.
    """
    quantity = _registry().Quantity(1.0, _parse(units)).to_base_units()
    exponents: dict[str, int] = {}
    for name, power in quantity.unit_items():
        symbol = _BASE_SYMBOLS.get(name)
        if symbol is None or power != int(power):
            raise UnitError(f"units {units!r} do not reduce to integer powers of {', '.join(_BASE_SYMBOLS.values())}")
        if int(power):
            exponents[symbol] = exponents.get(symbol, 0) + int(power)
    return float(quantity.magnitude), exponents

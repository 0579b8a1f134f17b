"""Units as people read them: the PI core's unit strings (``"m*s^-1/2"``, ``"1/s*s"``) simplified
and written with SI typography (``"m/√s"``, ``"1"``).

The PI core builds the units of derived PIs mechanically (pi_algorithms.pipeline._stat_unit): the
integral of a quantity in ``u`` has unit ``u*s``, its duration-normalised L2 norm
``√(∫ x² dt) / T`` has ``u*s^-1/2``. This module only rewrites such products of powers; a unit it
cannot parse (``"% knee height"``, ``"frames"``) is returned unchanged.
"""

from __future__ import annotations

import re
from collections import defaultdict
from fractions import Fraction
from functools import lru_cache

_FACTOR = re.compile(r"\s*([*/·])?\s*([A-Za-z]+|1)(?:\^\(?(-?\d+(?:/\d+)?)\)?)?")
_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


def exponents(unit: str) -> dict[str, Fraction] | None:
    """``{"m": 1, "s": -1/2}`` for ``"m*s^-1/2"``; None when ``unit`` is not a product of powers."""
    out: dict[str, Fraction] = defaultdict(Fraction)
    position = 0
    while position < len(unit):
        match = _FACTOR.match(unit, position)
        if match is None or (position == 0) != (match.group(1) is None):
            return None
        operator, symbol, power = match.groups()
        if symbol != "1":
            sign = -1 if operator == "/" else 1
            out[symbol] += sign * Fraction(power or 1)
        position = match.end()
    return {symbol: power for symbol, power in out.items() if power != 0}


def _power(symbol: str, power: Fraction) -> str:
    if power == 1:
        return symbol
    if power == Fraction(1, 2):
        return f"√{symbol}"
    if power.denominator == 1:
        return symbol + str(power.numerator).translate(_SUPERSCRIPT)
    return f"{symbol}^({power})"


@lru_cache(maxsize=256)
def pretty_unit(unit: str | None) -> str:
    """``"m*s^-1/2"`` -> ``"m/√s"``, ``"1/s*s"`` -> ``"1"``, ``"N*m"`` -> ``"N·m"``,
    ``"rad*s^-1/2"`` -> ``"rad/√s"``, ``"s^-1/2"`` -> ``"1/√s"``; others unchanged ('' for None).
    """
    if not unit:
        return ""
    powers = exponents(unit.strip())
    if powers is None:
        return unit
    above = "·".join(_power(s, p) for s, p in powers.items() if p > 0) or "1"
    below = [_power(s, -p) for s, p in powers.items() if p < 0]
    if not below:
        return above
    return f"{above}/{below[0]}" if len(below) == 1 else f"{above}/({'·'.join(below)})"

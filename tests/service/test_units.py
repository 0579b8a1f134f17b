"""app.services.units: the PI core's mechanically built units simplified (exponents summed per
symbol, zero powers dropped) and written as people read them.
"""

from __future__ import annotations

from fractions import Fraction

import pytest

from app.services.units import exponents, pretty_unit


@pytest.mark.parametrize(
    "raw, shown",
    [
        ("m*s^-1/2", "m/√s"),  # L2 norm of a distance over the duration: √(∫ d² dt) / T
        ("1/s*s", "1"),  # integral of the normalised angular momentum: dimensionless
        ("rad*s^-1/2", "rad/√s"),
        ("s^-1/2", "1/√s"),
        ("1/s*s^-1/2", "1/s^(3/2)"),
        ("N*m", "N·m"),
        ("kg*m^2", "kg·m²"),
        ("m/s^2", "m/s²"),
        ("m*s", "m·s"),
        ("1/s", "1/s"),
        ("m", "m"),
        ("1", "1"),
        ("%", "%"),
        ("% knee height", "% knee height"),
        ("frames", "frames"),
        ("", ""),
        (None, ""),
    ],
)
def test_units_read_naturally(raw, shown):
    assert pretty_unit(raw) == shown


def test_exponents_are_summed_per_symbol():
    assert exponents("m*s^-1/2*s") == {"m": 1, "s": Fraction(1, 2)}
    assert exponents("1/s*s") == {}
    assert exponents("m s") is None and exponents("*m") is None

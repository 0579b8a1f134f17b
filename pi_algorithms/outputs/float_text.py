"""Vectorised float64 → CSV text (numpy only, no per-value Python): 15 significant digits.

Every finite non-zero value is written with 15 significant digits, trailing zeros removed:
``-1.2345e-03``, ``5.5``, ``1``, ``2.5e+12`` (the exponent is left out when it is 0). The written
decimal is within 1e-14 of the value, relatively (``RELATIVE_ERROR``): the digits are
``rint(|x| · 10^(14 − e))`` in float64 (at most 0.33 unit of the last digit off the exact product),
exact integers below 2^53. Zeros are ``0`` (``-0`` for
negative zero), NaN is ``nan``, infinities are ``inf`` / ``-inf``. Lossless output is Parquet.

Each value fills a fixed 32-byte slot: word 0 (sign, lead digit, '.', pad), four 4-digit fraction
groups (14 digits and 2 pads) gathered from a lookup table, 4 pads, then 8 bytes of exponent and
separator from another table; a keep-mask built from tables as well zeroes the bytes not to write,
and ``bytes.translate`` drops them in one pass.
"""

from __future__ import annotations

import sys

import numpy as np

DIGITS = 15
#: bound of |written − x| / |x| (0.5 unit rounding + 0.33 unit float64 error in the 15th digit)
RELATIVE_ERROR = 1e-14
SLOT = 32  # bytes per value: 8 words of 4
_E_MIN, _E_MAX = -330, 330

if sys.byteorder != "little":  # pragma: no cover - the tables below are little-endian words
    raise ImportError("float_text assumes a little-endian machine")


def _table(rows: list[bytes], dtype) -> np.ndarray:
    """Equal-length byte strings as rows of ``dtype`` words."""
    return np.frombuffer(b"".join(rows), dtype=dtype).reshape(len(rows), -1)


#: 4-digit group k (0..9999) as 4 ASCII bytes; trailing zero digits of k (k > 0)
_QUADS = _table([f"{k:04d}".encode() for k in range(10_000)], np.uint32)[:, 0]
_TRAILING_ZEROS = np.array([4 - len(f"{k:04d}".rstrip("0")) for k in range(10_000)], dtype=np.int8)
#: significant fraction digits s (0..14) -> keep-mask of the 16 fraction bytes
_FRACTION_KEEP = _table([bytes([1] * s + [0] * (16 - s)) for s in range(DIGITS)], np.uint32)
#: decimal exponent e (row e − _E_MIN) -> bytes 24..31: 'e', sign, 3 digits, separator, 2 pads
_EXPONENT_TEXT = _table([f"e{e:+04d},\0\0".encode() for e in range(_E_MIN, _E_MAX)], np.uint64)[
    :, 0
]
_EXPONENT_KEEP = _table(
    [
        bytes([0] * 5 + [1, 0, 0]) if e == 0 else bytes([1, 1, abs(e) >= 100, 1, 1, 1, 0, 0])
        for e in range(_E_MIN, _E_MAX)
    ],
    np.uint64,
)[:, 0]
_TENS = 10.0 ** np.arange(-170, 171)  # 10^k at row k + 170 (|k| ≤ 170: finite, normal)
#: word 0 text (sign, lead digit added, '.', pad) and keep-mask (sign, lead, '.' added)
_WORD0 = int(np.frombuffer(b"-\0.\0", dtype=np.uint32)[0])
#: word 0 text and keep-mask (sign byte added) of 0, nan and inf
_SPECIAL = {"zero": (b"-0\0\0", b"\0\1\0\0"), "nan": (b"\0nan", b"\0\1\1\1"),
            "inf": (b"-inf", b"\0\1\1\1")}


def format_block(values: np.ndarray) -> bytes:
    r"""CSV text of the rows of ``values`` (N, C) float64: C fields per line, comma-separated,
    each line ending with ``\n``.
    """
    values = np.ascontiguousarray(values, dtype=np.float64)
    n, c = values.shape
    if n == 0 or c == 0:
        return b""
    flat = values.ravel()
    text = np.zeros((flat.size, SLOT // 4), dtype=np.uint32)
    keep = np.zeros((flat.size, SLOT // 4), dtype=np.uint32)
    nan, finite = np.isnan(flat), np.isfinite(flat)
    regular = finite & (flat != 0.0)
    negative = np.signbit(flat) & ~nan
    exponent, digits = _decimal(np.where(regular, np.abs(flat), 1.0))
    lead = np.floor((digits + 0.5) * 1e-14)
    fraction = digits - lead * 1e14  # 14 digits, exact

    significant = np.zeros(flat.size, dtype=np.int8)  # fraction digits up to the last non-zero one
    for k, scale in enumerate((1e10, 1e6, 1e2, None)):
        if scale is None:  # the last 2 digits, then 2 zeros
            quad = (fraction * 100).astype(np.intp)
        else:
            group = np.floor((fraction + 0.5) / scale)
            fraction -= group * scale
            quad = group.astype(np.intp)
        text[:, 1 + k] = _QUADS[quad]
        np.copyto(significant, 4 * (k + 1) - _TRAILING_ZEROS[quad], where=quad != 0)
    keep[:, 1:5] = _FRACTION_KEEP[significant]
    text[:, 0] = _WORD0 | (lead.astype(np.uint32) + ord("0")) << 8
    keep[:, 0] = negative | np.uint32(0x100) | (significant > 0).astype(np.uint32) << 16
    index = exponent - _E_MIN
    text.view(np.uint64)[:, 3] = _EXPONENT_TEXT[index]
    keep.view(np.uint64)[:, 3] = _EXPONENT_KEEP[index]

    for name, which in (("zero", finite & ~regular), ("nan", nan), ("inf", ~finite & ~nan)):
        if which.any():
            word_text, word_keep = (np.frombuffer(w, dtype=np.uint32)[0] for w in _SPECIAL[name])
            text[which, 0] = word_text
            keep[which, 0] = word_keep | negative[which]
            keep[which, 1:5] = 0
            keep.view(np.uint64)[which, 3] = _EXPONENT_KEEP[-_E_MIN]

    text.view(np.uint8).reshape(n, c, SLOT)[:, -1, 29] = ord("\n")
    text &= keep * np.uint32(0xFF)  # bytes not kept become NUL, then dropped
    return text.tobytes().translate(None, b"\0")


def _decimal(magnitude: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Decimal exponent e and 15-digit integer d (10^14 ≤ d < 10^15, a float64) of each positive
    finite value: value ≈ d · 10^(e − 14).
    """
    exponent = np.floor(np.log10(magnitude)).astype(np.intp)
    digits = np.rint(_scaled(magnitude, DIGITS - 1 - exponent))
    for _ in range(2):  # log10 may be one off next to powers of ten
        fix = np.flatnonzero((digits >= 1e15) | (digits < 1e14))
        if not fix.size:
            break
        exponent[fix] += np.where(digits[fix] >= 1e15, 1, -1)
        digits[fix] = np.rint(_scaled(magnitude[fix], DIGITS - 1 - exponent[fix]))
    return exponent, digits


def _scaled(magnitude: np.ndarray, power: np.ndarray) -> np.ndarray:
    """``magnitude · 10^power``; in two factors where 10^power alone would overflow."""
    if -170 <= power.min() and power.max() <= 170:
        return magnitude * _TENS[power + 170]
    half = np.where(np.abs(power) > 170, power // 2, 0)
    return magnitude * _TENS[power - half + 170] * _TENS[half + 170]

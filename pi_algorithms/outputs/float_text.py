"""Vectorised float64 → CSV text (numpy only, no per-value Python): fixed point, 9 decimals.

A finite value with |x| < ``LIMIT`` (1e6) is written in fixed point with ``DECIMALS`` (9)
decimals, trailing zeros and a bare ``.`` dropped: ``-0.034989435``, ``12.345``, ``1``, ``0``. The
written decimal is ``rint(|x| · 10^9) / 10^9`` with x's sign, so it is within ``ABSOLUTE_ERROR``
(5e-10, in the column's unit) plus the rounding of the float64 product, 2^-53 · |x|, of the value:
within 6.2e-10 (read back as float64: 5e-10 + 2^-52 · |x|, < 7.3e-10); a value that rounds to 0 is
``0``. NaN is ``nan``, infinities are ``inf`` / ``-inf``, and a finite |x| ≥ 1e6 is written as
Python's ``repr`` (the shortest text that reads back exactly). Lossless output is Parquet.

Each value fills a slot of 4-byte words (little-endian): the integer part in groups of 3 digits
(leading zeros NUL, the sign in the first byte), then ``.ddd``, ``dddd`` and ``dd`` + separator,
all gathered from tables (for the values whose last decimals are 0, from tables with the trailing
zeros NUL); ``bytes.translate`` drops the NUL bytes in one pass (~1.5 ns a byte, a third of the
cost: the slot is 4 words whenever every value of the block is below 1000).

``benchmarks/compute_e2e.py`` on the 7.3 M values of its 100,000-frame run, one core, at load
10.5 (a shared machine): the whole metrics.csv writer 4.84 M values/s CPU; in the same run the
formatter of 21b24b0 (the same text, a fresh array for every step) 5.21 on blocks stacked
beforehand, the 15-digit text this replaced 2.17 and ``DataFrame.to_csv`` 0.22 (quiet machine:
5.25 for the 21b24b0 writer). Not used: ``pyarrow.csv.write_csv`` (3.4 M values/s at load 14)
and polars' one-thread ``write_csv`` (8.1 for the shortest round-trip text, 70 % larger files;
slower than this with ``float_precision=9``).
"""

from __future__ import annotations

import sys

import numpy as np

DECIMALS = 9
#: values at or above this magnitude are written as ``repr`` (below it, |x| · 10^9 < 2^53: the
#: scaled value is an exact integer but for the product's rounding)
LIMIT = 1e6
#: |written − x| ≤ ABSOLUTE_ERROR + 2^-53 · |x| for finite |x| < LIMIT
ABSOLUTE_ERROR = 0.5 * 10.0**-DECIMALS

if sys.byteorder != "little":  # pragma: no cover - the tables below are little-endian words
    raise ImportError("float_text assumes a little-endian machine")


def _digit_words(count: int, width: int, trim: str = "", dot: bool = False) -> np.ndarray:
    """Word k (k < ``count``): k as ``width`` ASCII digits (``'.'`` first with ``dot``) in a 4-byte
    word, at its end (integer groups: byte 0 stays NUL for the sign) or, with ``dot`` or
    ``trim="trailing"``, at its start. ``trim="leading"``: leading zeros NUL (0: all NUL);
    ``"trailing"``: trailing zeros NUL, with the ``'.'`` when no digit is left.
    """
    digits = (np.arange(count)[:, None] // 10 ** np.arange(width - 1, -1, -1)) % 10
    chars = (digits + ord("0")).astype(np.uint8)
    if trim == "leading":
        chars[np.cumsum(digits, axis=1) == 0] = 0
    elif trim == "trailing":
        chars[np.cumsum(digits[:, ::-1], axis=1)[:, ::-1] == 0] = 0
    if dot:
        dots = np.full((count, 1), ord("."), dtype=np.uint8)
        if trim == "trailing":
            dots[digits.sum(axis=1) == 0] = 0
        chars = np.hstack([dots, chars])
    text = np.zeros((count, 4), dtype=np.uint8)
    if dot or trim == "trailing" or width == 4:
        text[:, :chars.shape[1]] = chars
    else:
        text[:, 4 - chars.shape[1]:] = chars
    return text.view("<u4")[:, 0].copy()


_FULL3 = _digit_words(1000, 3)  # "\0ddd"
_LEAD3 = _digit_words(1000, 3, "leading")  # leading zeros NUL, 0: nothing
_LAST3 = _LEAD3.copy()
_LAST3[0] = ord("0") << 24  # the units group of a zero integer part: "0"
#: the first integer group, [positive, negative] ('-' in byte 0), for 1 group and for more
_FIRST_GROUP = {True: np.concatenate([_LAST3, _LAST3 | ord("-")]),
                False: np.concatenate([_LEAD3, _LEAD3 | ord("-")])}
#: a later group: [every digit, leading zeros NUL when every group before it is 0]
_INNER_GROUP = np.concatenate([_FULL3, _LEAD3])
_LAST_GROUP = np.concatenate([_FULL3, _LAST3])
#: fraction words with every digit, and with trailing zeros NUL (where the rest is zero)
_DOT3, _DOT3_TRIMMED = _digit_words(1000, 3, dot=True), _digit_words(1000, 3, "trailing", True)
_MID4, _MID4_TRIMMED = _digit_words(10_000, 4), _digit_words(10_000, 4, "trailing")
_TAIL2 = _digit_words(100, 2, "trailing")
#: the last 2 decimals and the separator in byte 2 of the slot's last word
_TAIL2_COMMA, _TAIL2_NEWLINE = _TAIL2 | ord(",") << 16, _TAIL2 | ord("\n") << 16


def format_block(values: np.ndarray) -> bytes:
    r"""CSV text of the rows of ``values`` (N, C) float64: C fields per line, comma-separated,
    each line ending with ``\n`` (``BlockFormatter``, for one block).
    """
    return BlockFormatter()(values)


class BlockFormatter:
    r"""``format_block`` for a stream of blocks: its work arrays are kept from block to block, as
    large as the largest block yet (a fresh array for every step of every block has its pages
    mapped and zeroed anew by the kernel each time), and the digit tables are read with
    ``take(mode="clip")`` into them (the indices are in range by construction).
    """

    def __init__(self) -> None:
        self._size = 0
        self._text = np.empty(0, dtype=np.uint32)

    def _arrays(self, size: int) -> None:
        """Work arrays for blocks of ``size`` values."""
        if size > self._size:
            self._size = size
            self._scaled, self._work = np.empty(size), np.empty(size)
            self._magnitude, self._integer, self._fraction, self._first, self._other = (
                np.empty(size, dtype=np.int64) for _ in range(5))
            self._negative = np.empty(size, dtype=bool)
            self._regular = np.empty(size, dtype=bool)
            self._word = np.empty(size, dtype=np.uint32)

    def __call__(self, values: np.ndarray) -> bytes:
        r"""CSV text of the rows of ``values`` (N, C) float64: C fields per line, comma-separated,
        each line ending with ``\n``.
        """
        values = np.ascontiguousarray(values, dtype=np.float64)
        n, c = values.shape
        if n == 0 or c == 0:
            return b""
        flat = values.ravel()
        self._arrays(flat.size)
        m = flat.size
        scaled, regular = self._scaled[:m], self._regular[:m]
        with np.errstate(over="ignore", invalid="ignore"):  # huge: inf, written as repr below
            np.multiply(flat, 10.0**DECIMALS, out=scaled)
            np.less(np.abs(scaled, out=self._work[:m]), LIMIT * 10.0**DECIMALS, out=regular)
        index = np.flatnonzero(~regular) if not regular.all() else np.empty(0, dtype=np.intp)
        scaled[index] = 0.0
        magnitude, negative = self._magnitude[:m], self._negative[:m]
        np.copyto(magnitude, np.rint(scaled, out=scaled), casting="unsafe")
        np.less(magnitude, 0, out=negative)  # not for a value that rounds to 0
        np.abs(magnitude, out=magnitude)
        integer, fraction = self._integer[:m], self._fraction[:m]
        np.floor_divide(magnitude, 10**DECIMALS, out=integer)
        np.subtract(magnitude, np.multiply(integer, 10**DECIMALS, out=fraction), out=fraction)
        groups = max(1, -(-len(str(int(integer.max()))) // 3))
        special = _special_text(flat[index])
        words = max(groups + 3, -(-(special.shape[1] + 2) // 4))
        if self._text.size < m * words:
            self._text = np.empty(m * words, dtype=np.uint32)
        text = self._text[:m * words].reshape(m, words)
        self._integer_words(text[:, :words - 3], groups)
        self._fraction_words(text[:, words - 3:], c)
        if index.size:
            separator = np.full(c, ord(","), dtype=np.uint8)
            separator[-1] = ord("\n")
            slot = np.zeros((index.size, 4 * words), dtype=np.uint8)
            slot[:, :special.shape[1]] = special
            slot[:, -2] = separator[index % c]
            text[index] = slot.view(np.uint32)
        return text.tobytes().translate(None, b"\0")

    def _integer_words(self, text: np.ndarray, groups: int) -> None:
        """The words before the fraction: the signed integer part in ``groups`` groups of 3
        digits, most significant first, without leading zeros (a zero integer part is ``0``), NUL
        after.
        """
        m = len(text)
        integer, first = self._integer[:m], self._first[:m]
        np.multiply(self._negative[:m], 1000, out=first)
        if groups == 1:
            lookup = np.add(first, integer, out=first)
            text[:, 0] = _gather(_FIRST_GROUP[True], lookup, self._word[:m])
            return
        power = 1000 ** (groups - 1)
        text[:, 0] = _FIRST_GROUP[False][np.add(first, integer // power, out=first)]
        for g in range(1, groups):
            power = 1000 ** (groups - 1 - g)
            above_zero = integer < power * 1000  # every group before this one is 0
            table = _LAST_GROUP if g == groups - 1 else _INNER_GROUP
            text[:, g] = table[integer // power % 1000 + 1000 * above_zero]
        text[:, groups:] = 0

    def _fraction_words(self, text: np.ndarray, columns: int) -> None:
        r"""The 3 last words of each slot: ``.ddd``, ``dddd``, ``dd`` + separator (``,``, ``\n``
        in the last of the ``columns``) of the 9-digit fraction, trailing zeros NUL (and the
        ``.`` when the fraction is 0): the words of every digit first, then the few values whose
        last two digits are 0 trimmed further.
        """
        m = len(text)
        rest, first, other = self._fraction[:m], self._first[:m], self._other[:m]
        np.floor_divide(rest, 1_000_000, out=first)
        np.subtract(rest, np.multiply(first, 1_000_000, out=other), out=rest)
        text[:, 0] = _gather(_DOT3, first, self._word[:m])
        middle = np.floor_divide(rest, 100, out=other)
        last = np.subtract(rest, np.multiply(middle, 100, out=self._magnitude[:m]), out=rest)
        text[:, 1] = _gather(_MID4, middle, self._word[:m])
        tail = _gather(_TAIL2_COMMA, last, self._word[:m]).reshape(-1, columns)
        tail[:, -1] = _TAIL2_NEWLINE[last.reshape(-1, columns)[:, -1]]
        text[:, 2] = tail.ravel()
        short = np.flatnonzero(last == 0)
        if short.size:
            text[short, 1] = _MID4_TRIMMED[middle[short]]
            shorter = short[middle[short] == 0]
            text[shorter, 0] = _DOT3_TRIMMED[first[shorter]]


def _gather(table: np.ndarray, index: np.ndarray, out: np.ndarray) -> np.ndarray:
    """``table[index]`` into ``out`` (``index`` in range: not checked again, 3 times faster)."""
    return table.take(index, out=out, mode="clip")


def _special_text(values: np.ndarray) -> np.ndarray:
    """(K, L) uint8, NUL-padded: ``nan``, ``inf``, ``-inf``, else ``repr`` of each value (numpy's
    shortest round-trip text, used for the few finite values at or above ``LIMIT``).
    """
    nan, infinite = np.isnan(values), np.isinf(values)
    huge = ~(nan | infinite)
    width = 4
    if huge.any():
        spelled = values[huge].astype("S32").view(np.uint8).reshape(-1, 32)
        width = max(width, int(np.flatnonzero(spelled.any(axis=0)).max()) + 1)
    text = np.zeros((values.size, width), dtype=np.uint8)
    text[nan, :3] = np.frombuffer(b"nan", dtype=np.uint8)
    text[infinite, :4] = np.frombuffer(b"-inf", dtype=np.uint8)
    text[infinite & (values > 0), 0] = 0  # "inf" (the NUL is dropped)
    if huge.any():
        text[huge] = spelled[:, :width]
    return text

"""Read one CSV time series of the unified format into a validated numeric table.

The separator (``;`` or ``,``) is detected from the header line. Every value must be a finite
number; the ``time`` column (s), when present, must be strictly increasing. Errors name the file,
the 1-based line number (header = line 1) and the column.
"""

from __future__ import annotations

import codecs
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pi_algorithms.errors import InputError

if TYPE_CHECKING:  # imported where used: ``pibench list-pis`` and ``--help`` do not load pandas
    import pandas as pd


@dataclass(frozen=True)
class Table:
    """A numeric CSV table: ``values[i, j]`` is row ``i`` (line ``i + 2``) of column
    ``columns[j]``.
    """

    path: Path
    columns: list[str]
    values: np.ndarray

    def index(self, name: str) -> int:
        """Column index of ``name``; ``InputError`` naming the file and column if it is missing."""
        try:
            return self.columns.index(name)
        except ValueError:
            raise InputError("missing column", file=self.path, column=name) from None

    def column(self, name: str) -> np.ndarray:
        """Values of the column ``name``, (N,)."""
        return self.values[:, self.index(name)]

    def select(self, names: list[str]) -> np.ndarray:
        """The columns ``names`` in that order, (N, len(names))."""
        return self.values[:, [self.index(n) for n in names]]

    @property
    def time(self) -> np.ndarray:
        """The ``time`` column, s."""
        return self.column("time")

    def rows(self, keep: np.ndarray) -> "Table":
        """The table of the rows where the boolean mask ``keep`` (N,) is true."""
        return Table(path=self.path, columns=self.columns, values=self.values[keep])


def detect_separator(header: str) -> str:
    """``;`` or ``,``: whichever the header line uses (``;`` wins a tie, as in EUROBENCH data)."""
    return "," if header.count(",") > header.count(";") else ";"


def read_table(path: str | Path, required: list[str] | tuple[str, ...] = ()) -> Table:
    """Read ``path`` (header row, numeric rows) and check ``required`` columns exist.

    Raises ``InputError`` for a missing file, an empty file, a missing or duplicated column,
    a non-numeric/empty/NaN/inf cell (with its line and column) and non-increasing ``time``.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("file not found", file=path)
    try:
        return _read_table(path, required)
    except UnicodeDecodeError:
        raise not_utf8(path) from None


def not_utf8(path: Path) -> InputError:
    """The error for a file that is not UTF-8 text, at the line of its first invalid byte."""
    with path.open("rb") as handle:
        if handle.read(2) in (b"\xff\xfe", b"\xfe\xff"):
            return InputError("UTF-16 text: save the file as UTF-8", file=path, row=1)
        handle.seek(0)
        decoder, row = codecs.getincrementaldecoder("utf-8")(), 1
        while chunk := handle.read(1 << 20):
            try:
                decoder.decode(chunk)
            except UnicodeDecodeError as exc:
                row += chunk.count(b"\n", 0, exc.start)
                break
            row += chunk.count(b"\n")
    return InputError("not UTF-8 text: save the file as UTF-8", file=path, row=row)


def _read_table(path: Path, required) -> Table:
    sep = file_separator(path)
    numbers = _parse_numbers(path, sep)
    text = None if numbers else parse_text(path, sep)  # a bad cell or row: located in the text
    columns = numbers[0] if numbers else [c.strip() for c in text.columns]
    duplicated = sorted({c for c in columns if columns.count(c) > 1})
    if duplicated:
        raise InputError("duplicated column", file=path, column=duplicated[0])
    for name in required:
        if name not in columns:
            raise InputError("missing column", file=path, column=name)
    if (len(numbers[1]) if numbers else len(text)) == 0:
        raise InputError("no data rows", file=path, row=2)
    values = numbers[1] if numbers else cells_to_float(text, columns, path)
    table = Table(path=path, columns=columns, values=values)
    if "time" in columns:
        check_increasing(table.time, path, "time")
    return table


def file_separator(path: Path) -> str:
    """The separator of the CSV file ``path`` (``detect_separator`` of its header line);
    ``InputError`` for a missing file or an empty header.
    """
    if not path.is_file():
        raise InputError("file not found", file=path)
    with path.open(encoding="utf-8-sig") as handle:
        header = handle.readline().strip()
    if not header:
        raise InputError("empty file (a header row is expected)", file=path, row=1)
    return detect_separator(header)


_CSV_OPTIONS = dict(keep_default_na=False, skipinitialspace=True, encoding="utf-8-sig")


def _parse_numbers(path: Path, sep: str) -> tuple[list[str], np.ndarray] | None:
    """Columns and values when every cell is a finite number (numpy's C parser, correctly rounded,
    no pandas import); None otherwise (an empty, non-numeric or non-finite cell, a row of another
    length, no data rows).
    """
    with path.open(encoding="utf-8-sig") as handle:
        columns = [c.strip() for c in handle.readline().rstrip("\r\n").split(sep)]
        try:
            with warnings.catch_warnings():  # "input contained no data": reported below
                warnings.simplefilter("ignore", UserWarning)
                values = np.loadtxt(handle, delimiter=sep, dtype=np.float64, comments=None, ndmin=2)
        except ValueError:  # a non-numeric cell or a malformed row
            return None
    if values.shape[0] == 0 or values.shape[1] != len(columns) or not np.isfinite(values).all():
        return None
    return columns, values


def parse_text(path: Path, sep: str) -> pd.DataFrame:
    """Every cell as text (to report the first bad one); ``InputError`` on a malformed row."""
    import pandas as pd

    try:
        return pd.read_csv(path, sep=sep, dtype=str, **_CSV_OPTIONS)
    except pd.errors.ParserError as exc:
        match = re.search(r"line (\d+)", str(exc))
        raise InputError(f"malformed row: {exc}", file=path,
                         row=int(match.group(1)) if match else None) from None


def cells_to_float(frame: pd.DataFrame, columns: list[str], path: Path) -> np.ndarray:
    """Parse all cells of the text table ``frame`` (columns named ``columns``) as floats; report the
    first non-numeric or non-finite cell (its line: row index + 2).
    """
    import pandas as pd

    values = frame.apply(pd.to_numeric, errors="coerce").to_numpy(dtype=float)
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        cell = frame.iat[row, col].strip()
        what = "empty value" if cell == "" else f"not a finite number: {cell!r}"
        raise InputError(what, file=path, row=int(row) + 2, column=columns[col])
    return values


def check_increasing(time: np.ndarray, path: Path, column: str = "time") -> None:
    """Raise ``InputError`` at the first row whose time is not larger than the previous one."""
    steps = np.diff(time)
    if (steps <= 0).any():
        row = int(np.argmax(steps <= 0)) + 1
        raise InputError(f"time not increasing ({time[row - 1]!r} then {time[row]!r})",
                         file=path, row=row + 2, column=column)

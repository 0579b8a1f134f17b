"""Read one CSV time series of the unified format into a validated numeric table.

The separator (``;`` or ``,``) is detected from the header line. Every value must be a finite
number; the ``time`` column (s), when present, must be strictly increasing. Errors name the file,
the 1-based line number (header = line 1) and the column.

The text is parsed in blocks of about ``BLOCK_BYTES`` (whole lines): by polars' float parser for
big blocks when polars is installed (the ``fastcsv`` extra; about twice numpy's speed), by numpy's
C parser otherwise; both round correctly, so the values are the same bit for bit. A block with a
bad cell is parsed again as text to name it. The values are column-major (polars' own layout:
a column, or a span of neighbouring columns, is a view). With a ``store_dir`` a table of more than
one block is kept on disk as float64 (``StoredTable``), to read a long run in bounded memory; a
file of one block (up to ~150,000 rows of REEM-C's 37 columns) is read in one piece and stays in
memory.
"""

from __future__ import annotations

import codecs
import io
import re
import sys
import tempfile
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pi_algorithms.errors import InputError

if TYPE_CHECKING:  # imported where used: ``pibench list-pis`` and ``--help`` do not load pandas
    import pandas as pd

#: text bytes parsed at once (whole lines); bounds the reader's working memory (a block's text,
#: polars' columns and their float64 copy: ~2.5 times this)
BLOCK_BYTES = 1 << 26
#: blocks of at least this many bytes go to polars when it is installed (below, its import costs
#: more than it saves), of at least ``POLARS_LOADED_MIN_BYTES`` once it is imported
POLARS_MIN_BYTES = 1 << 23
POLARS_LOADED_MIN_BYTES = 1 << 16
_CSV_OPTIONS = dict(keep_default_na=False, skipinitialspace=True, encoding="utf-8-sig")


def as_slice(indices: Sequence[int] | np.ndarray) -> slice | Sequence[int] | np.ndarray:
    """``indices`` as a slice when they are consecutive (columns by a slice: a view, and a copy
    into or out of them several times faster than by a list), else themselves.
    """
    if len(indices) and np.array_equal(indices, np.arange(indices[0], indices[0] + len(indices))):
        return slice(int(indices[0]), int(indices[0]) + len(indices))
    return indices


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
        """The columns ``names`` in that order, (N, len(names)): a view when they are neighbours
        in the file's order (as a run's joint columns are), else a copy.
        """
        return self.values[:, as_slice([self.index(n) for n in names])]

    @property
    def time(self) -> np.ndarray:
        """The ``time`` column, s."""
        return self.column("time")

    def rows(self, keep: np.ndarray) -> "Table":
        """The table of the rows where the boolean mask ``keep`` (N,) is true."""
        return Table(path=self.path, columns=self.columns, values=self.values[keep])

    @property
    def n_rows(self) -> int:
        """Number of data rows."""
        return len(self.values)

    def block(self, start: int, stop: int) -> "Table":
        """The rows ``start`` to ``stop`` (excluded), a view."""
        return Table(path=self.path, columns=self.columns, values=self.values[start:stop])


@dataclass(frozen=True)
class StoredTable:
    """A numeric CSV table kept on disk as float64 rows (``store``), with its ``time`` column in
    memory (empty without one): ``block`` reads any span of rows back as a ``Table``.
    """

    path: Path
    columns: list[str]
    n_rows: int
    time: np.ndarray
    store: Path

    index = Table.index

    @classmethod
    def write(cls, path: Path, columns: list[str], first: list[np.ndarray],
              rest: Iterable[np.ndarray], store_dir: Path) -> "StoredTable":
        """Store the value blocks ``first`` then ``rest`` of the CSV file ``path`` in a new file
        of ``store_dir``.
        """
        handle = tempfile.NamedTemporaryFile(dir=store_dir, suffix=".f64", delete=False)
        k = columns.index("time") if "time" in columns else None
        times, n_rows = [], 0
        with handle:
            for values in (*first, *rest):
                handle.write(np.ascontiguousarray(values).data)
                times.append(values[:, k] if k is not None else values[:, :0])
                n_rows += len(values)
        time = np.concatenate(times) if k is not None else np.empty(0)
        return cls(path=path, columns=columns, n_rows=n_rows, time=time, store=Path(handle.name))

    def block(self, start: int, stop: int) -> Table:
        """The rows ``start`` to ``stop`` (excluded) read from the store."""
        start, stop = max(start, 0), min(stop, self.n_rows)
        width = len(self.columns)
        values = np.fromfile(self.store, dtype=np.float64, count=max(stop - start, 0) * width,
                             offset=start * width * 8)
        return Table(path=self.path, columns=self.columns, values=values.reshape(-1, width))


def detect_separator(header: str) -> str:
    """``;`` or ``,``: whichever the header line uses (``;`` wins a tie, as in EUROBENCH data)."""
    return "," if header.count(",") > header.count(";") else ";"


def read_table(path: str | Path, required: list[str] | tuple[str, ...] = (),
               store_dir: Path | None = None) -> Table | StoredTable:
    """Read ``path`` (header row, numeric rows) and check ``required`` columns exist; with
    ``store_dir`` a table longer than one block is a ``StoredTable`` there, else a ``Table``.

    Raises ``InputError`` for a missing file, an empty file, a missing or duplicated column,
    a non-numeric/empty/NaN/inf cell (with its line and column) and non-increasing ``time``.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("file not found", file=path)
    try:
        return _read_table(path, required, store_dir)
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


def _read_table(path: Path, required, store_dir: Path | None) -> Table | StoredTable:
    sep = file_separator(path)
    with path.open("rb") as handle:
        header = handle.readline()
        columns = [c.strip() for c in header.decode("utf-8-sig").rstrip("\r\n").split(sep)]
        duplicated = sorted({c for c in columns if columns.count(c) > 1})
        if duplicated:
            raise InputError("duplicated column", file=path, column=duplicated[0])
        for name in required:
            if name not in columns:
                raise InputError("missing column", file=path, column=name)
        blocks = _value_blocks(path, handle, header, sep, columns)
        first = next(blocks, None)
        if first is None:
            raise InputError("no data rows", file=path, row=2)
        second = next(blocks, None)
        if second is None:  # one block: in memory
            table = Table(path=path, columns=columns, values=first)
        elif store_dir is None:
            table = Table(path=path, columns=columns, values=_stacked([first, second, *blocks]))
        else:
            table = StoredTable.write(path, columns, [first, second], blocks, store_dir)
    if "time" in columns:
        check_increasing(table.time, path, "time")
    return table


def _stacked(blocks: list[np.ndarray]) -> np.ndarray:
    """The value blocks (rows, columns) one under the other, column-major."""
    values = np.empty((sum(len(b) for b in blocks), blocks[0].shape[1]), order="F")
    np.concatenate(blocks, out=values)
    return values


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


def _value_blocks(path: Path, handle, header: bytes, sep: str, columns: list[str]):
    """The values of the data lines of the open file ``handle`` (after ``header``), blocks of
    whole lines of about ``BLOCK_BYTES``: arrays (rows, columns); ``InputError`` at the first bad
    cell or row (its line counted from the file's start). A file of one block big enough for
    polars is given to polars as a file first (one block); the text is read only if it refuses.
    """
    text_bytes = path.stat().st_size - len(header)
    if _polars_min_bytes() <= text_bytes <= BLOCK_BYTES:
        values = _finite(_parse_polars(path, sep, len(columns)), len(columns))
        if values is not None:
            yield values
            return
    rows_before, rest = 0, b""
    while True:
        chunk = handle.read(BLOCK_BYTES)
        data = rest + chunk
        if chunk:
            end = data.rfind(b"\n") + 1
            data, rest = (data[:end], data[end:]) if end else (b"", data)
        else:
            rest = b""
        if data and not data.isspace():  # (isspace stops at the first other byte)
            values = _parse_numbers(data, sep, len(columns))
            if values is None:  # a bad cell or row: located in the text
                values = cells_to_float(parse_text(header + data, sep, path, rows_before),
                                        columns, path, rows_before)
            rows_before += len(values)
            yield values
        if not chunk:
            return


def _parse_numbers(data: bytes, sep: str, n_columns: int) -> np.ndarray | None:
    """Values (rows, ``n_columns``) of the CSV lines ``data`` (no header) when every cell is a
    finite number (correctly rounded: polars' parser for big blocks when installed, numpy's C
    parser otherwise, the same bits); None otherwise (an empty, non-numeric or non-finite cell, a
    row of another length).
    """
    values = _parse_polars(data, sep, n_columns) if len(data) >= _polars_min_bytes() else None
    if values is None:
        try:
            with warnings.catch_warnings():  # "input contained no data": reported by the caller
                warnings.simplefilter("ignore", UserWarning)
                values = np.loadtxt(io.StringIO(data.decode("utf-8")), delimiter=sep,
                                    dtype=np.float64, comments=None, ndmin=2)
        except ValueError:  # a non-numeric cell or a malformed row
            return None
    return _finite(values, n_columns)


def _polars_min_bytes() -> int:
    """The smallest text parsed by polars: ``POLARS_LOADED_MIN_BYTES`` once it is imported."""
    return POLARS_LOADED_MIN_BYTES if "polars" in sys.modules else POLARS_MIN_BYTES


def _finite(values: np.ndarray | None, n_columns: int) -> np.ndarray | None:
    """``values`` when it has rows, ``n_columns`` columns and only finite numbers, else None."""
    if (values is None or values.shape[0] == 0 or values.shape[1] != n_columns
            or not np.isfinite(values).all()):
        return None
    return values


def _parse_polars(data: bytes | Path, sep: str, n_columns: int) -> np.ndarray | None:
    """``_parse_numbers`` by polars (Rust, correctly rounded) of the lines ``data``, or of the
    CSV file ``data`` after its header line (read by polars itself, without a copy of its text);
    None without polars or when it refuses the text (the numpy path then decides).
    """
    try:
        import polars as pl
    except ImportError:  # the fastcsv extra is not installed
        return None
    schema = {f"c{k}": pl.Float64 for k in range(n_columns)}
    try:
        frame = pl.read_csv(data, has_header=False, separator=sep, schema=schema,
                            skip_rows=1 if isinstance(data, Path) else 0)
    except (pl.exceptions.PolarsError, ValueError):
        return None
    return frame.to_numpy(order="fortran")


def parse_text(source: str | Path | bytes, sep: str, path: Path | None = None,
               rows_before: int = 0) -> pd.DataFrame:
    """Every cell of the CSV file ``source`` (a path, or the bytes of a header line and data
    lines from ``path`` that follow ``rows_before`` other data rows) as text, to report the first
    bad one; ``InputError`` on a malformed row (its line counted from the file's start).
    """
    import pandas as pd

    path = Path(source) if path is None else path
    try:
        return pd.read_csv(io.BytesIO(source) if isinstance(source, bytes) else source, sep=sep,
                           dtype=str, **_CSV_OPTIONS)
    except pd.errors.ParserError as exc:
        match = re.search(r"line (\d+)", str(exc))
        if match is None:
            raise InputError(f"malformed row: {exc}", file=path) from None
        line = int(match.group(1)) + rows_before
        message = f"{str(exc)[:match.start(1)]}{line}{str(exc)[match.end(1):]}"
        raise InputError(f"malformed row: {message}", file=path, row=line) from None


def cells_to_float(frame: pd.DataFrame, columns: list[str], path: Path,
                   rows_before: int = 0) -> np.ndarray:
    """Parse all cells of the text table ``frame`` (columns named ``columns``; the rows of the file
    ``path`` after its first ``rows_before`` data rows) as floats; report the first non-numeric or
    non-finite cell (its line: row index + 2 + ``rows_before``).
    """
    import pandas as pd

    values = frame.apply(pd.to_numeric, errors="coerce").to_numpy(dtype=float)
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        cell = frame.iat[row, col].strip()
        what = "empty value" if cell == "" else f"not a finite number: {cell!r}"
        raise InputError(what, file=path, row=int(row) + 2 + rows_before,
                         column=columns[col])
    return values


def check_increasing(time: np.ndarray, path: Path, column: str = "time") -> None:
    """Raise ``InputError`` at the first row whose time is not larger than the previous one."""
    steps = np.diff(time)
    if (steps <= 0).any():
        row = int(np.argmax(steps <= 0)) + 1
        raise InputError(f"time not increasing ({time[row - 1]!r} then {time[row]!r})",
                         file=path, row=row + 2, column=column)

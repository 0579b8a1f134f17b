"""The per-frame metrics table: one row per frame of the kinematic clock, ``metrics.csv`` or
Parquet.

Comma-separated, one header row, SI units (s, m, m/s; ``am_*`` is the angular momentum about the
CoM normalized by m·l², 1/s), NaN written as ``nan`` where a quantity is undefined. The columns of
``METRICS_COLUMNS`` come first, in that order; further columns may follow. CSV values are fixed
point with 9 decimals (within 6.2e-10 of the value in its SI unit below 1e6, exact above;
``outputs.float_text``), written by vectorised formatting in blocks of ``BLOCK_VALUES`` values;
``metrics.parquet`` (``MetricsParquetWriter``) holds the same columns as float64, exactly.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pi_algorithms.errors import InputError
from pi_algorithms.extras import require_extra
from pi_algorithms.outputs.float_text import BlockFormatter

if TYPE_CHECKING:  # imported where used: ``pibench list-pis`` and ``--help`` do not load pandas
    import pandas as pd

#: values formatted at once: ~30 arrays of 8 bytes a value stay in cache (at 75 columns, 1024-row
#: blocks wrote 40 % slower than 436-row ones: benchmarks/compute_e2e.py)
BLOCK_VALUES = 32_768

METRICS_COLUMNS: tuple[str, ...] = (
    "time",
    "com_x", "com_y", "com_z",
    "com_vx", "com_vy", "com_vz",
    "am_x", "am_y", "am_z",
    "zmp_x", "zmp_y",
    "cop_x", "cop_y",
    "cp_x", "cp_y",
    "fpe_x", "fpe_y",
    "d_bos_zmp", "d_bos_cop", "d_bos_cp", "d_bos_fpe",
)


def ordered_columns(
    path: str | Path, table: Mapping[str, np.ndarray] | pd.DataFrame
) -> dict[str, np.ndarray]:
    """The columns of ``table`` as float64 arrays, ``METRICS_COLUMNS`` first; ``InputError``
    (naming ``path`` and the column) for a missing column or one of another length.
    """
    missing = [c for c in METRICS_COLUMNS if c not in table]
    if missing:
        raise InputError(f"metrics table lacks columns {', '.join(missing)}", file=path,
                         column=missing[0])
    frames = len(np.asarray(table["time"]))
    data = {}
    for name in [*METRICS_COLUMNS, *(c for c in table.keys() if c not in METRICS_COLUMNS)]:
        values = np.asarray(table[name], dtype=float)
        if values.shape != (frames,):
            raise InputError(f"column has shape {values.shape}, expected ({frames},)", file=path,
                             column=name)
        data[name] = values
    return data


class TableWriter(ABC):
    """A per-frame table written chunk by chunk (a run streamed through the pipeline): the first
    ``write`` fixes the columns (``METRICS_COLUMNS`` first), every later chunk must have the same
    ones; ``close`` finishes the file. Usable as a context manager.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.columns: list[str] | None = None
        self.rows = 0

    def write(self, table: Mapping[str, np.ndarray] | pd.DataFrame) -> None:
        """Append the rows of ``table`` (column name -> (N,) array, all the same length)."""
        data = ordered_columns(self.path, table)
        if self.columns is None:
            self.columns = list(data)
            self._start(self.columns)
        elif list(data) != self.columns:
            raise ValueError(f"{self.path}: chunk columns differ from the first chunk's")
        self.rows += len(data["time"])
        self._append(data)

    @abstractmethod
    def close(self) -> None:
        """Finish the file."""

    @abstractmethod
    def _start(self, columns: list[str]) -> None:
        """Begin the file for these columns (called by the first ``write``)."""

    @abstractmethod
    def _append(self, data: dict[str, np.ndarray]) -> None:
        """Add the rows of one chunk (columns checked, in ``self.columns`` order)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class MetricsCsvWriter(TableWriter):
    """``metrics.csv`` chunk by chunk: the header row once, then the rows of each chunk
    (``outputs.float_text``, ``BLOCK_VALUES`` values formatted at a time).
    """

    def __init__(self, path: str | Path) -> None:
        super().__init__(path)
        self._handle = self.path.open("wb")
        self._format = BlockFormatter()
        self._block = np.empty(0)

    def _start(self, columns: list[str]) -> None:
        self._handle.write((",".join(columns) + "\n").encode())

    def _append(self, data: dict[str, np.ndarray]) -> None:
        columns = list(data.values())
        rows = max(1, BLOCK_VALUES // len(columns))
        if self._block.shape != (rows, len(columns)):  # rows of the columns, kept for each block
            self._block = np.empty((rows, len(columns)))
        for start in range(0, len(columns[0]), rows):
            block = self._block[:len(columns[0][start:start + rows])]
            np.stack([column[start:start + len(block)] for column in columns], axis=1, out=block)
            self._handle.write(self._format(block))

    def close(self) -> None:
        """Close the file."""
        self._handle.close()


class MetricsParquetWriter(TableWriter):
    """``metrics.parquet`` chunk by chunk (float64 columns, exactly the values given): one Parquet
    row group per ``ROW_GROUP_ROWS`` rows, chunks gathered until then.
    """

    #: rows per row group (a 75-column group is ~60 MB of float64 before compression)
    ROW_GROUP_ROWS = 100_000

    def __init__(self, path: str | Path) -> None:
        require_extra("parquet", "metrics.parquet (--format parquet)")
        super().__init__(path)
        self._writer = None
        self._pending: list[dict[str, np.ndarray]] = []
        self._pending_rows = 0

    def _start(self, columns: list[str]) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        schema = pa.schema([(name, pa.float64()) for name in columns])
        self._writer = pq.ParquetWriter(self.path, schema)

    def _append(self, data: dict[str, np.ndarray]) -> None:
        self._pending.append(data)
        self._pending_rows += len(data["time"])
        if self._pending_rows >= self.ROW_GROUP_ROWS:
            self._flush()

    def _flush(self) -> None:
        import pyarrow as pa

        if not self._pending:
            return
        columns = {name: np.concatenate([chunk[name] for chunk in self._pending])
                   for name in self._pending[0]}
        self._writer.write_table(pa.table(columns))
        self._pending, self._pending_rows = [], 0

    def close(self) -> None:
        """Write the rows still gathered and the Parquet footer."""
        if self._writer is None:  # no chunk: a table without columns
            import pyarrow as pa
            import pyarrow.parquet as pq

            pq.write_table(pa.table({}), self.path)
            return
        self._flush()
        self._writer.close()


#: --format -> (file name, chunk writer class) of the per-frame table
TABLE_WRITERS: dict[str, tuple[str, type[TableWriter]]] = {
    "csv": ("metrics.csv", MetricsCsvWriter),
    "parquet": ("metrics.parquet", MetricsParquetWriter),
}


def open_table_writer(out_dir: str | Path, table_format: str = "csv") -> TableWriter:
    """A chunk writer of the per-frame table in ``out_dir`` (``metrics.csv`` or
    ``metrics.parquet``): ``write(chunk)`` as often as needed, then ``close()``.
    """
    if table_format not in TABLE_WRITERS:
        raise ValueError(
            f"table format must be one of {tuple(TABLE_WRITERS)}, got {table_format!r}"
        )
    file_name, writer = TABLE_WRITERS[table_format]
    return writer(Path(out_dir) / file_name)


def write_metrics_csv(path: str | Path, table: Mapping[str, np.ndarray] | pd.DataFrame) -> Path:
    """Write ``table`` (column name -> 1-D array, all the same length) to ``path``; every column
    of ``METRICS_COLUMNS`` must be present.
    """
    with MetricsCsvWriter(path) as writer:
        writer.write(table)
    return writer.path


def write_metrics_parquet(path: str | Path, table: Mapping[str, np.ndarray] | pd.DataFrame) -> Path:
    """Write ``table`` as Parquet (float64 columns, ``METRICS_COLUMNS`` first) to ``path``."""
    with MetricsParquetWriter(path) as writer:
        writer.write(table)
    return writer.path


def read_metrics_csv(path: str | Path) -> pd.DataFrame:
    """Read a ``metrics.csv`` back: a DataFrame of floats with at least ``METRICS_COLUMNS``."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise InputError("metrics table not found", file=path)
    # the C parser on clean numbers (correctly rounded); the checked text path locates a bad cell
    try:
        frame = pd.read_csv(path, sep=",", dtype=float, keep_default_na=False, na_values=["nan"],
                            float_precision="round_trip")
    except ValueError:
        frame = None
    if frame is not None:
        missing = [c for c in METRICS_COLUMNS if c not in frame.columns]
        if not missing:
            return frame
    frame = pd.read_csv(path, sep=",", dtype=str, keep_default_na=False)
    missing = [c for c in METRICS_COLUMNS if c not in frame.columns]
    if missing:
        raise InputError(f"missing columns {', '.join(missing)}", file=path, column=missing[0])
    out = {}
    for name in frame.columns:
        values = pd.to_numeric(frame[name], errors="coerce")
        bad = values.isna() & (frame[name].str.strip().str.lower() != "nan")
        if bad.any():
            index = int(np.flatnonzero(bad.to_numpy())[0])
            raise InputError(f"not a number: {frame[name].iloc[index]!r}", file=path,
                             row=index + 2, column=name)
        out[name] = values.to_numpy(dtype=float)
    return pd.DataFrame(out)

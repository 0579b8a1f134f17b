"""The per-frame metrics table: one row per frame of the kinematic clock, ``metrics.csv`` or
Parquet.

Comma-separated, one header row, SI units (s, m, m/s; ``am_*`` is the angular momentum about the
CoM normalized by m·l², 1/s), NaN written as ``nan`` where a quantity is undefined. The columns of
``METRICS_COLUMNS`` come first, in that order; further columns may follow. CSV values have 15
significant digits (relative error below 1e-14, ``outputs.float_text``), written by vectorised
formatting in blocks of ``BLOCK_ROWS`` rows; ``metrics.parquet`` (``write_metrics_parquet``) holds
the same columns as float64, exactly.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pi_algorithms.errors import InputError
from pi_algorithms.extras import require_extra
from pi_algorithms.outputs.float_text import format_block

if TYPE_CHECKING:  # imported where used: ``pibench list-pis`` and ``--help`` do not load pandas
    import pandas as pd

#: rows formatted at once (about 2.4 MB of slots for 75 columns)
BLOCK_ROWS = 1024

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


class MetricsCsvWriter:
    """``metrics.csv`` written block by block (a run streamed through the pipeline): the header
    from the first block's columns, which every later block must repeat in the same order.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._handle = self.path.open("wb")
        self.columns: list[str] | None = None

    def write(self, table: Mapping[str, np.ndarray] | pd.DataFrame) -> None:
        """Append the rows of ``table`` (the first call fixes the columns and writes the header)."""
        data = ordered_columns(self.path, table)
        if self.columns is None:
            self.columns = list(data)
            self._handle.write((",".join(self.columns) + "\n").encode())
        elif list(data) != self.columns:
            raise ValueError(f"{self.path}: block columns differ from the header's")
        block = np.column_stack(list(data.values()))
        for start in range(0, len(block), BLOCK_ROWS):
            self._handle.write(format_block(block[start:start + BLOCK_ROWS]))

    def close(self) -> None:
        """Close the file."""
        self._handle.close()

    def __enter__(self) -> MetricsCsvWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def write_metrics_csv(path: str | Path, table: Mapping[str, np.ndarray] | pd.DataFrame) -> Path:
    """Write ``table`` (column name -> 1-D array, all the same length) to ``path``; every column
    of ``METRICS_COLUMNS`` must be present.
    """
    with MetricsCsvWriter(path) as writer:
        writer.write(table)
    return writer.path


def write_metrics_parquet(path: str | Path, table: Mapping[str, np.ndarray] | pd.DataFrame) -> Path:
    """Write ``table`` as Parquet (float64 columns, ``METRICS_COLUMNS`` first) to ``path``."""
    require_extra("parquet", "metrics.parquet (--format parquet)")
    import pyarrow as pa
    import pyarrow.parquet as pq

    data = ordered_columns(path, table)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(pa.table(data), path)
    return path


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

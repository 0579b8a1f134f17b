"""The per-frame metrics table ``metrics.csv``: one row per frame of the kinematic clock.

Comma-separated, one header row, SI units (s, m, m/s; ``am_*`` is the angular momentum about the
CoM normalized by m·l², 1/s), NaN written as ``nan`` where a quantity is undefined. The columns of
``METRICS_COLUMNS`` come first, in that order; further columns may follow.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from pi_algorithms.errors import InputError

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


def write_metrics_csv(path: str | Path, table: Mapping[str, np.ndarray] | pd.DataFrame) -> Path:
    """Write ``table`` (column name -> 1-D array, all the same length) to ``path``.

    Every column of ``METRICS_COLUMNS`` must be present; floats are written so that they read
    back exactly.
    """
    missing = [c for c in METRICS_COLUMNS if c not in table]
    if missing:
        raise InputError(f"metrics table lacks columns {', '.join(missing)}", file=path,
                         column=missing[0])
    columns = list(METRICS_COLUMNS) + [c for c in table.keys() if c not in METRICS_COLUMNS]
    data = {}
    for name in columns:
        values = np.asarray(table[name], dtype=float)
        if values.ndim != 1 or len(values) != len(np.asarray(table["time"])):
            raise InputError(f"column has shape {values.shape}, expected ({len(table['time'])},)",
                             file=path, column=name)
        data[name] = values
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(data).to_csv(path, index=False, na_rep="nan")
    return path


def read_metrics_csv(path: str | Path) -> pd.DataFrame:
    """Read a ``metrics.csv`` back: a DataFrame of floats with at least ``METRICS_COLUMNS``."""
    path = Path(path)
    if not path.is_file():
        raise InputError("metrics table not found", file=path)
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

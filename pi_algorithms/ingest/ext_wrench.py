"""``ext_wrench.csv``: the external wrenches the environment applies to the robot besides the foot
and seat contacts (pushes, hand contacts, carried payloads), one file per run.

Format (``;`` or ``,`` separated, header as below, one row per source per time stamp)::

    time;source;frame;force_x;force_y;force_z;torque_x;torque_y;torque_z;point_x;point_y;point_z

- ``time`` s, on the run's clock (``pos.csv``'s ``time``); several sources may share a time; a
  source absent at a frame applies nothing then.
- ``source``: a name (``push``, ``hand_l``, ``payload``, ...), ``frame``: ``world`` or a URDF frame
  (link) name, in whose axes force, torque and point are given.
- ``force_*`` N: what the environment applies ON the robot; ``torque_*`` N m: its moment about the
  point (a pure force: zeros); ``point_*`` m: the point of application, in ``frame``.

Each row is taken at the ``pos.csv`` frame nearest to its time; a row farther than
``CLOCK_TOLERANCE`` of a frame step from every frame (not on the run's clock) is an error naming it;
several rows of one (source, frame) in one frame are averaged. Every problem is an ``InputError``
naming the file, row (header = line 1) and column.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pi_algorithms.errors import InputError
from pi_algorithms.ingest.csv_reader import cells_to_float, file_separator, not_utf8, parse_text

if TYPE_CHECKING:  # imported where used: ``pibench list-pis`` and ``--help`` do not load pandas
    import pandas as pd

WORLD = "world"
TEXT_COLUMNS = ("source", "frame")
VALUE_COLUMNS = ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z",
                 "point_x", "point_y", "point_z")
COLUMNS = ("time", *TEXT_COLUMNS, *VALUE_COLUMNS)
#: a row's time may differ from its frame's by this share of the median frame step (rounded stamps)
CLOCK_TOLERANCE = 0.25


@dataclass(frozen=True)
class ExternalWrenches:
    """External wrenches on the kinematic clock (N frames), per (source, frame) pair s.

    ``sources[s]``, ``frames[s]``: the names (``frames[s]`` is ``world`` or a URDF frame);
    ``force``, ``torque`` (S, N, 3) N, N m: force on the robot and its moment about ``point`` (S, N,
    3) m, all in the axes of ``frames[s]`` (zero where the source is absent); ``active`` (S, N)
    bool.
    """

    sources: tuple[str, ...]
    frames: tuple[str, ...]
    force: np.ndarray
    torque: np.ndarray
    point: np.ndarray
    active: np.ndarray

    def span(self, start: int, stop: int) -> "ExternalWrenches":
        """The wrenches of the frames ``start`` to ``stop`` (excluded) of the clock (views)."""
        span = slice(start, stop)
        return ExternalWrenches(sources=self.sources, frames=self.frames, force=self.force[:, span],
                                torque=self.torque[:, span], point=self.point[:, span],
                                active=self.active[:, span])


def read_ext_wrench(path: str | Path, time: np.ndarray, frame_exists=None) -> ExternalWrenches:
    """Read ``ext_wrench.csv`` onto the kinematic clock ``time`` (N,) s (module docstring).

    ``frame_exists(name) -> bool`` checks a ``frame`` against the URDF (None: not checked).
    """
    path = Path(path)
    table = _read_text_table(path)
    values = cells_to_float(table[["time", *VALUE_COLUMNS]], ["time", *VALUE_COLUMNS], path)
    names = {c: table[c].str.strip().to_numpy() for c in TEXT_COLUMNS}
    for column, cells in names.items():
        empty = np.flatnonzero(cells == "")
        if empty.size:
            raise InputError("empty value", file=path, row=int(empty[0]) + 2, column=column)
    if frame_exists is not None:
        for frame in dict.fromkeys(names["frame"]):
            if frame != WORLD and not frame_exists(frame):
                row = int(np.argmax(names["frame"] == frame)) + 2
                raise InputError(
                    f"frame {frame!r} is neither 'world' nor a frame of the URDF",
                    file=path,
                    row=row,
                    column="frame",
                )
    frame_of_row = _frame_indices(values[:, 0], time, path)
    pairs = list(dict.fromkeys(zip(names["source"], names["frame"], strict=True)))
    n = len(time)
    sums, counts = np.zeros((len(pairs), n, 9)), np.zeros((len(pairs), n))
    pair_of_row = np.array(
        [pairs.index(p) for p in zip(names["source"], names["frame"], strict=True)], dtype=int
    )
    _check_increasing_per_source(values[:, 0], pair_of_row, path)
    np.add.at(sums, (pair_of_row, frame_of_row), values[:, 1:])
    np.add.at(counts, (pair_of_row, frame_of_row), 1.0)
    active = counts > 0
    mean = sums / np.where(active, counts, 1.0)[..., None]
    return ExternalWrenches(
        sources=tuple(p[0] for p in pairs),
        frames=tuple(p[1] for p in pairs),
        force=mean[..., 0:3],
        torque=mean[..., 3:6],
        point=mean[..., 6:9],
        active=active,
    )


def _read_text_table(path: Path) -> pd.DataFrame:
    """The file as text cells with exactly the ``COLUMNS`` (any order); errors name the
    file/row/column.
    """
    try:
        table = parse_text(path, file_separator(path))
    except UnicodeDecodeError:
        raise not_utf8(path) from None
    table.columns = [c.strip() for c in table.columns]
    for column in table.columns:
        if column not in COLUMNS:
            raise InputError(
                f"unknown column (expected {';'.join(COLUMNS)})", file=path, column=column
            )
    for column in COLUMNS:
        if column not in table.columns:
            raise InputError("missing column", file=path, column=column)
    if table.empty:
        raise InputError("no data rows", file=path, row=2)
    return table


def _frame_indices(stamps: np.ndarray, time: np.ndarray, path: Path) -> np.ndarray:
    """Index (M,) of the kinematic frame nearest to each row's time; an error beyond
    ``CLOCK_TOLERANCE`` steps.
    """
    step = float(np.median(np.diff(time))) if len(time) > 1 else np.inf
    right = (
        np.clip(np.searchsorted(time, stamps), 1, len(time) - 1)
        if len(time) > 1
        else np.zeros(len(stamps), int)
    )
    left = np.maximum(right - 1, 0)
    nearest = np.where(np.abs(stamps - time[left]) <= np.abs(stamps - time[right]), left, right)
    far = np.abs(stamps - time[nearest]) > CLOCK_TOLERANCE * step + 1e-9
    if far.any():
        row = int(np.argmax(far))
        raise InputError(
            f"time {stamps[row]!r} s is not on the run's clock (pos.csv: {time[0]:g} to "
            f"{time[-1]:g} s, "
            f"step {step:g} s)",
            file=path,
            row=row + 2,
            column="time",
        )
    return nearest


def _check_increasing_per_source(stamps: np.ndarray, pair_of_row: np.ndarray, path: Path) -> None:
    """Within one (source, frame), times must strictly increase; the first row that does not is an
    error.
    """
    order = np.lexsort((np.arange(len(stamps)), pair_of_row))
    same = pair_of_row[order][1:] == pair_of_row[order][:-1]
    back = same & (np.diff(stamps[order]) <= 0)
    if back.any():
        row = int(order[1:][np.argmax(back)])
        raise InputError(
            f"time not increasing for this source ({stamps[row]!r} s after a later or equal one)",
            file=path,
            row=row + 2,
            column="time",
        )

"""Small edited copies of the real REEM-C trial and robot files, and an analytic base trajectory:
the inputs of the ingest, CLI, model and dynamics tests.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import yaml

from helpers.data import REEMC_ROBOT_YAML, STS_EXPERIMENT

TRIAL = STS_EXPERIMENT / "477_104"
ROBOT_FILES = ("robot.yaml", "reemc_identified.urdf")
RUN_FILES = ("pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv")


def small_trial(dest: Path, rows: int = 80, start: int = 480) -> Path:
    """Copy robot files to ``dest`` and rows [start, start+rows) of the trial's CSVs to ``dest/run``
    (around seat-off, so the chair unloading is inside).
    """
    dest.mkdir(parents=True, exist_ok=True)
    for name in ROBOT_FILES:
        shutil.copy(STS_EXPERIMENT / name, dest / name)
    run = dest / "run"
    run.mkdir(exist_ok=True)
    for name in RUN_FILES:
        lines = (TRIAL / name).read_text().splitlines()
        (run / name).write_text("\n".join([lines[0], *lines[1 + start:1 + start + rows]]) + "\n")
    return run


def edit_cell(path: Path, line: int, column: str, text: str) -> None:
    """Replace the cell of ``column`` on 1-based ``line`` of a ';' CSV with ``text``."""
    lines = path.read_text().splitlines()
    header = lines[0].split(";")
    cells = lines[line - 1].split(";")
    cells[header.index(column)] = text
    lines[line - 1] = ";".join(cells)
    path.write_text("\n".join(lines) + "\n")


def drop_column(path: Path, column: str) -> None:
    """Remove ``column`` from a ';' CSV."""
    rows = [line.split(";") for line in path.read_text().splitlines()]
    k = rows[0].index(column)
    path.write_text("\n".join(";".join(r[:k] + r[k + 1:]) for r in rows) + "\n")


def rename_column(path: Path, old: str, new: str) -> None:
    """Rename the header cell ``old`` of a ';' CSV to ``new``."""
    lines = path.read_text().splitlines()
    lines[0] = ";".join(new if c == old else c for c in lines[0].split(";"))
    path.write_text("\n".join(lines) + "\n")


def write_robot(tmp_path: Path, **changes) -> Path:
    """The REEM-C robot.yaml with ``changes`` (None: key removed) and its URDF in ``tmp_path``."""
    doc = yaml.safe_load(REEMC_ROBOT_YAML.read_text())
    for key, value in changes.items():
        if value is None:
            doc.pop(key)
        else:
            doc[key] = value
    shutil.copy(STS_EXPERIMENT / "reemc_identified.urdf", tmp_path / "reemc_identified.urdf")
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def base_trajectory(t: np.ndarray):
    """Smooth base trajectory: (pos, vel, acc) base columns (N, 6), analytic derivatives."""
    amp = np.array([0.3, -0.2, 0.1, 0.9, 0.6, -0.7])
    freq = np.array([1.1, 0.7, 1.9, 1.3, 0.9, 1.7])
    phase = np.array([0.2, 1.0, -0.5, 0.3, -1.2, 0.8])
    arg = freq * t[:, None] + phase
    return amp * np.sin(arg), amp * freq * np.cos(arg), -amp * freq**2 * np.sin(arg)

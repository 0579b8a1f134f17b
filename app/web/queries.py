"""Read-only queries the pages need beyond ``app.services`` (recent experiments, robot names),
and the run plots' data: the plotted columns of ``metrics.csv`` plus the overlay derived from the
run's stored files, serialised once per content and cached.
"""

from __future__ import annotations

import json
from functools import lru_cache

import numpy as np
from sqlalchemy import ColumnElement, select
from sqlalchemy.orm import Session

from app.db.models import Experiment, Robot
from app.services.pi_core import invalid_from, materialize
from app.services.robots import ROBOT_YAML
from app.storage.filestore import FileStore
from pi_algorithms.errors import InputError

#: metrics.csv columns the run plots draw (chair* columns are added when present)
PLOT_COLUMNS = ("time", "zmp_x", "zmp_y", "cop_x", "cop_y", "cp_x", "cp_y", "fpe_x", "fpe_y",
                "d_bos_zmp", "d_bos_cop", "d_bos_cp", "d_bos_fpe", "am_x", "am_y", "am_z")


def recent_experiments(
    session: Session, limit: int, visible: ColumnElement[bool]
) -> list[Experiment]:
    """The ``limit`` most recently created experiments matching ``visible``, newest first."""
    return list(
        session.scalars(
            select(Experiment)
            .where(visible)
            .order_by(Experiment.created_at.desc(), Experiment.id.desc())
            .limit(limit)
        )
    )


def robot_names(session: Session, ids: set[int]) -> dict[int, str]:
    """Robot id -> name for ``ids`` (one query; empty for no ids)."""
    return (
        dict(session.execute(select(Robot.id, Robot.name).where(Robot.id.in_(ids))).all())
        if ids
        else {}
    )


@lru_cache(maxsize=16)
def plot_data(store: FileStore, metrics_key: str, robot_files: tuple[tuple[str, str], ...],
              run_files: tuple[tuple[str, str], ...]) -> str:
    """JSON text ``{"columns": {name: [...]}, "bos": [{"label", "polygon"}, ...]}``: the plotted
    metrics columns (SI units, NaN -> null) and the base of support (``app.web.overlay``).

    Cached per content: storage keys are content addresses, so equal keys mean equal files.
    """
    from app.web.overlay import support_polygons
    from pi_algorithms.outputs.metrics_table import read_metrics_csv

    frame = read_metrics_csv(store.path(metrics_key))
    names = [c for c in frame.columns if c in PLOT_COLUMNS or c.startswith("chair")]
    split = json.loads(frame[names].to_json(orient="split", double_precision=6))
    columns = {name: [row[i] for row in split["data"]] for i, name in enumerate(split["columns"])}
    contact = {side: frame[f"contact_{side}"].to_numpy() > 0.5 if f"contact_{side}" in frame
               else np.ones(len(frame), dtype=bool) for side in ("l", "r")}
    with store.scratch() as scratch:  # swept at the next start if this process is killed
        robot_dir, run_dir = scratch.folder("robot"), scratch.folder("run")
        materialize(store, robot_files, robot_dir)
        materialize(store, run_files, run_dir)
        try:
            bos = support_polygons(robot_dir / ROBOT_YAML, run_dir, contact)
        except InputError as exc:
            raise invalid_from(exc) from None
    return json.dumps({"columns": columns, "bos": bos}, separators=(",", ":"))

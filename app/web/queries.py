"""Read-only queries the pages need beyond ``app.services`` (recent experiments, robot names),
and the run plots' data: the plotted columns of ``metrics.csv`` plus the overlay derived from the
run's stored files, serialised once per content and cached.
"""

from __future__ import annotations

import json
from functools import lru_cache

from sqlalchemy import ColumnElement, select
from sqlalchemy.orm import Session

from app.db.models import Experiment, Robot
from app.services.overlay import base_of_support
from app.storage.filestore import FileStore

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
    metrics columns (SI units, NaN -> null) and the base of support (``app.services.overlay``).

    Cached per content: storage keys are content addresses, so equal keys mean equal files.
    """
    from pi_algorithms.outputs.metrics_table import read_metrics_csv

    frame = read_metrics_csv(store.path(metrics_key))
    names = [c for c in frame.columns if c in PLOT_COLUMNS or c.startswith("chair")]
    split = json.loads(frame[names].to_json(orient="split", double_precision=6))
    columns = {name: [row[i] for row in split["data"]] for i, name in enumerate(split["columns"])}
    bos = list(base_of_support(store, metrics_key, robot_files, run_files))
    return json.dumps({"columns": columns, "bos": bos}, separators=(",", ":"))

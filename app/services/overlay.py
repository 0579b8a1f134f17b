"""The base of support the run plots draw under the trajectories.

``metrics.csv`` holds the trajectories, the BoS distances and which foot is in contact per frame
(``contact_l``, ``contact_r``) but not the polygon itself, so it is rebuilt here with the PI core
(reader, model, hull) exactly as the pipeline does: the convex hull of the usable sole polygons
(robot.yaml's ``bos_*`` reduction of the soles) of the feet in contact, at the first frame and,
when it differs, at the last frame. ``base_of_support`` does so for a stored run (cached per
content), for the run page's plots (app.web.queries) and the comparison (app.services.compare).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from app.services.pi_core import invalid_from
from app.services.robots import ROBOT_YAML
from app.storage.filestore import FileStore
from pi_algorithms.errors import InputError

#: the last frame's polygon is drawn too when a vertex moved more than this, m
POLYGON_TOLERANCE = 0.005


def support_polygon(robot, q: np.ndarray, feet: tuple[str, ...]) -> list[list[float]]:
    """Convex hull (x, y), m, world frame, counter-clockwise, of the usable soles of ``feet`` at
    configuration ``q`` (one forward-kinematics pass).
    """
    import pinocchio as pin

    from pi_algorithms.metrics.support import convex_hull_vertices

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    corners = []
    for side in feet:
        placement = data.oMf[robot.foot_frames[side]]
        corners.append(robot.bos_polygons[side] @ placement.rotation.T + placement.translation)
    return convex_hull_vertices(np.vstack(corners)[:, :2]).round(6).tolist()


def same_polygon(a: list, b: list, tolerance: float = POLYGON_TOLERANCE) -> bool:
    """True when every vertex of each polygon lies within ``tolerance`` (m) of one of the
    other's.
    """
    gaps = np.linalg.norm(np.asarray(a)[:, None, :] - np.asarray(b)[None, :, :], axis=-1)
    return max(gaps.min(axis=0).max(), gaps.min(axis=1).max()) <= tolerance


def support_polygons(robot_yaml: Path, run_dir: Path, contact: dict[str, np.ndarray]) -> list[dict]:
    """``[{"label", "polygon"}, ...]``: the base of support at the first and last frame.

    ``contact[side]`` (N,) bool per frame, for sides ``l`` and ``r`` (the pipeline's
    ``contact_*`` columns); a frame with neither foot in contact uses both.
    """
    from pi_algorithms.ingest.run import read_run
    from pi_algorithms.model import SIDES, RobotModel

    robot = RobotModel.from_config(robot_yaml)
    run = read_run(run_dir, robot)
    polygons: list[dict] = []
    for frame, when in ((0, "start"), (run.n_frames - 1, "end")):
        feet = tuple(s for s in SIDES if contact[s][frame]) or SIDES
        polygon = support_polygon(robot, run.q[frame], feet)
        if not any(same_polygon(polygon, other["polygon"]) for other in polygons):
            polygons.append({"label": f"base of support at {when} (t = {run.time[frame]:.2f} s)",
                             "polygon": polygon})
    return polygons


@lru_cache(maxsize=32)
def base_of_support(store: FileStore, metrics_key: str, robot_files: tuple[tuple[str, str], ...],
                    run_files: tuple[tuple[str, str], ...]) -> tuple[dict, ...]:
    """``support_polygons`` of a stored run: contact from its ``metrics.csv`` (``metrics_key``;
    both feet when it has no ``contact_*`` column), robot and run rebuilt from the stored files
    (``(name, storage key)`` pairs) in a store scratch folder. Cached per content: storage keys
    are content addresses. An input the PI core rejects is a 422 naming it.
    """
    from pi_algorithms.outputs.metrics_table import read_metrics_csv

    frame = read_metrics_csv(store.path(metrics_key))
    contact = {side: frame[f"contact_{side}"].to_numpy() > 0.5 if f"contact_{side}" in frame
               else np.ones(len(frame), dtype=bool) for side in ("l", "r")}
    with store.scratch() as scratch:  # swept at the next start if this process is killed
        robot_dir, run_dir = scratch.folder("robot"), scratch.folder("run")
        store.materialize(robot_files, robot_dir)
        store.materialize(run_files, run_dir)
        try:
            return tuple(support_polygons(robot_dir / ROBOT_YAML, run_dir, contact))
        except InputError as exc:
            raise invalid_from(exc) from None

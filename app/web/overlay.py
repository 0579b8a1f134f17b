"""What the run plots draw besides the per-frame metrics table: base of support and chair force.

``metrics.csv`` holds the trajectories but not the support polygon nor the chair force, so they
are derived here from the run's own input files with the PI core (reader, model, hull): the usable
base of support (robot.yaml's ``bos_*`` reduction of the soles) at the first and last frame, and
the vertical chair force already aligned by the reader on the kinematic clock.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

#: a foot counts as in contact when it carries more than this share of the robot's weight
CONTACT_SHARE = 0.05
#: the last frame's support polygon is drawn too when a vertex moved more than this, m
POLYGON_TOLERANCE = 0.005


def support_polygon(robot, q: np.ndarray, feet: tuple[str, ...]) -> list[list[float]]:
    """Convex hull (x, y), m, world frame, of the usable soles of ``feet`` at configuration ``q``."""
    import pinocchio as pin

    from pi_algorithms.metrics.support import convex_hull_vertices

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    corners = []
    for side in feet:
        placement = data.oMf[robot.foot_frames[side]]
        corners.append(robot.bos_polygons[side] @ placement.rotation.T + placement.translation)
    hull = convex_hull_vertices(np.vstack(corners)[:, :2])
    return hull.round(6).tolist()


def feet_in_contact(run, frame: int, weight: float) -> tuple[str, ...]:
    """Sides whose F/T vertical force at ``frame`` exceeds CONTACT_SHARE of ``weight`` (N);
    both feet when the run has no F/T data or neither foot qualifies."""
    from pi_algorithms.model import SIDES

    wrenches = {"l": run.wrench_l, "r": run.wrench_r}
    sides = tuple(s for s in SIDES if wrenches[s] is not None
                  and abs(wrenches[s][frame, 2]) > CONTACT_SHARE * weight)
    return sides or SIDES


def _same_polygon(a: list, b: list) -> bool:
    """True when every vertex of each polygon lies within POLYGON_TOLERANCE of one of the other's."""
    gaps = np.linalg.norm(np.asarray(a)[:, None, :] - np.asarray(b)[None, :, :], axis=-1)
    return max(gaps.min(axis=0).max(), gaps.min(axis=1).max()) <= POLYGON_TOLERANCE


def run_overlay(robot_yaml: Path, run_dir: Path) -> dict:
    """JSON-ready ``{"bos": [{"label", "polygon"}, ...], "chair": {"time", "force_z"} | None,
    "chair_alignment"}``.

    ``bos`` holds the support polygon at the first frame and, when it differs, at the last frame
    (``polygon``: [x, y] vertices, m, counter-clockwise). Chair force in N on the run's ``time``
    (s). NaN becomes None.
    """
    from pi_algorithms.ingest.run import read_run
    from pi_algorithms.model import RobotModel

    robot = RobotModel.from_config(robot_yaml)
    run = read_run(run_dir, robot)
    weight = robot.config.mass * float(np.linalg.norm(robot.gravity))
    polygons = []
    for frame, when in ((0, "start"), (run.n_frames - 1, "end")):
        polygon = support_polygon(robot, run.q[frame], feet_in_contact(run, frame, weight))
        if not any(_same_polygon(polygon, other["polygon"]) for other in polygons):
            polygons.append({"label": f"base of support at {when} (t = {run.time[frame]:.2f} s)",
                             "polygon": polygon})
    chair = None
    if run.chair_force is not None:
        chair = {"time": run.time.tolist(),
                 "force_z": [None if not math.isfinite(f) else float(f) for f in run.chair_force]}
    return {"bos": polygons, "chair": chair, "chair_alignment": run.chair_alignment or None}

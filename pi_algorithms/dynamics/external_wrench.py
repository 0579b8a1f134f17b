"""The total external wrench of ``ext_wrench.csv`` (``ingest.ext_wrench``) in the world frame."""

from __future__ import annotations

import numpy as np

from pi_algorithms.ingest.ext_wrench import WORLD, ExternalWrenches
from pi_algorithms.metrics import wrench_to_world


def external_wrench_world(
    ext: ExternalWrenches, placements: dict[str, tuple[np.ndarray, np.ndarray]]
) -> np.ndarray:
    """Sum (N, 6) ``[f; tau_O]`` of every source, world axes, moment about the world origin (N, N
    m).

    ``placements[frame]``: (world_R_frame (N, 3, 3), frame origin (N, 3) m) of each non-world
    ``ext.frames``. A source's moment about its frame's origin is ``tau + point x f`` (frame axes),
    then ``f_W = R f``, ``tau_O = R (tau + point x f) + p x f_W``.
    """
    n = ext.force.shape[1]
    total = np.zeros((n, 6))
    for s, frame in enumerate(ext.frames):
        local = np.hstack([ext.force[s], ext.torque[s] + np.cross(ext.point[s], ext.force[s])])
        rotation, origin = (np.eye(3), np.zeros(3)) if frame == WORLD else placements[frame]
        total += wrench_to_world(local, rotation, origin)
    return total

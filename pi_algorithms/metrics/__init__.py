"""Per-frame balance metrics: pure functions over numpy arrays (one row per frame).

World coordinates, z up, SI units (m, m/s, N, N·m, kg·m²/s). Undefined frames give NaN rows.
"""

from pi_algorithms.metrics.capture_point import capture_point
from pi_algorithms.metrics.cop import cop_in_sensor_frame, cop_of_wrenches, wrench_to_world
from pi_algorithms.metrics.fpe import foot_placement_estimator, step_direction
from pi_algorithms.metrics.support import (
    convex_hull_vertices,
    scale_polygon,
    signed_distance_to_hull,
)
from pi_algorithms.metrics.torque import torque_usage
from pi_algorithms.metrics.zmp import zero_tangential_moment_point, zmp_on_plane

__all__ = [
    "capture_point",
    "convex_hull_vertices",
    "cop_in_sensor_frame",
    "cop_of_wrenches",
    "foot_placement_estimator",
    "scale_polygon",
    "signed_distance_to_hull",
    "step_direction",
    "torque_usage",
    "wrench_to_world",
    "zero_tangential_moment_point",
    "zmp_on_plane",
]

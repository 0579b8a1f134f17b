"""The Pinocchio robot model (free-flyer base, feet, sole polygons, limits)."""

from pi_algorithms.model.robot_model import SIDE_NAMES, SIDES, RobotModel

__all__ = ["SIDE_NAMES", "SIDES", "RobotModel"]

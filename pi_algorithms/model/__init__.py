"""The Pinocchio robot model (free-flyer base, feet, sole polygons, limits)."""

from pi_algorithms.model.robot_model import SIDES, RobotModel

__all__ = ["SIDES", "RobotModel"]

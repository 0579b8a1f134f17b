"""The single Pinocchio pass per frame (CoM, centroidal momentum and its rate, inertia, feet)."""

from pi_algorithms.dynamics.frame_quantities import MODES, FrameQuantities, compute_frame_quantities

__all__ = ["MODES", "FrameQuantities", "compute_frame_quantities"]

"""Joint torque usage relative to the URDF effort limits."""

from __future__ import annotations

import numpy as np


def torque_usage(tau: np.ndarray, effort_limit: np.ndarray) -> np.ndarray:
    """Torque usage |τ| / τ_max per joint (dimensionless, 1 = at the limit).

    Args:
        tau: (N, J) joint torques, N·m (N for prismatic joints).
        effort_limit: (J,) effort limits in the same units; a joint whose limit is not a
            positive finite number (0, negative, inf, NaN: unlimited) gives NaN.

    Returns:
        (N, J) usage.
    """
    limit = np.asarray(effort_limit, dtype=float)
    limited = np.isfinite(limit) & (limit > 0)
    return np.abs(np.asarray(tau, dtype=float)) / np.where(limited, limit, np.nan)

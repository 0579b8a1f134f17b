"""Heavy-interaction PIs (payload lift, table push) of one run, as pure functions over arrays.

- **balance kept** at a frame: no fall (CoM above ``FALL_HEIGHT_RATIO`` (0.8) of its initial
  height) and both feet loaded (their summed normal force >= ``FEET_LOAD`` (0.05) of the weight);
  once lost, balance counts as lost for the rest of the run.
- **max sustained hand force** (N): the largest force the hands hold for at least ``HOLD`` (1 s)
  while balance is kept: the maximum over the run of the sliding ``HOLD``-window minimum of the
  hand-force magnitude, with the force set to 0 where balance is lost.
"""

from __future__ import annotations

import numpy as np

FALL_HEIGHT_RATIO = 0.8
FEET_LOAD = 0.05
HOLD = 1.0


def balance_kept(com_z: np.ndarray, feet_force_z: np.ndarray | None, weight: float) -> np.ndarray:
    """Per-frame flags (N,): balance kept up to and including that frame."""
    ok = com_z >= FALL_HEIGHT_RATIO * com_z[0]
    if feet_force_z is not None:
        ok &= np.nan_to_num(feet_force_z, nan=0.0) >= FEET_LOAD * weight
    return np.cumprod(ok).astype(bool)


def max_sustained_force(
    time: np.ndarray, hand_force: np.ndarray, kept: np.ndarray, hold: float = HOLD
) -> float:
    """Max over the run of the ``hold``-window minimum of |hand force| (N,) N while ``kept``."""
    dt = float(np.median(np.diff(time)))
    size = max(1, int(round(hold / dt)) + 1)
    if size > len(time):
        return 0.0
    force = np.where(kept, np.abs(hand_force), 0.0)
    from scipy.ndimage import minimum_filter1d  # here: ``pibench list-pis`` does not load scipy

    window_min = minimum_filter1d(force, size=size, mode="constant", cval=0.0, origin=-(size // 2))
    return float(np.max(window_min[: len(time) - size + 1]))

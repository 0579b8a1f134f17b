"""Per-run and per-phase reductions of per-frame metrics, and the one naming rule for them.

Statistics of one series over the frames selected by a mask (NaN frames are skipped and counted):

- ``mean``, ``std`` (population, ddof = 0), ``min``, ``max``: over the valid frames, in the unit
  of the series;
- ``integral``: trapezoid rule with the real time steps, ∫ x dt (unit × s); only intervals whose
  two end frames are both valid contribute (no interpolation across undefined frames);
- ``duration``: the time covered by those intervals, s;
- ``l2_per_duration``: the paper's "norm normalized by duration" |x|₂ / t, as a sampling-rate
  independent quantity: √(∫ x² dt) / duration (unit · s^-1/2);
- ``n_frames``: valid frames used, ``n_nan``: selected frames skipped as NaN.

For signed base-of-support distances also ``percent_inside`` (d ≥ 0) and ``percent_outside``
(d < 0), in % of the valid frames.

Names: ``pi_name(metric, stat, phase)`` -> ``<metric>_<stat>[_<phase>]``, e.g.
``zmp_bos_distance_mean`` or ``zmp_bos_distance_mean_after_seat_off``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from functools import lru_cache

import numpy as np

from pi_algorithms.errors import InputError

_NAME_PART = re.compile(r"[a-z0-9]+(_[a-z0-9]+)*")

SERIES_STATS = ("mean", "std", "min", "max", "integral", "duration", "l2_per_duration",
                "n_frames", "n_nan")
BOS_STATS = ("percent_inside", "percent_outside")


@lru_cache(maxsize=4096)
def pi_name(metric: str, stat: str, phase: str | None = None) -> str:
    """The PI name of a statistic: ``<metric>_<stat>`` or ``<metric>_<stat>_<phase>`` (kept: a
    run's aggregates ask for the same few hundred names, ~20 µs each to check).
    """
    parts = [metric, stat] if phase is None else [metric, stat, phase]
    for part in parts:
        if not isinstance(part, str) or not _NAME_PART.fullmatch(part):
            raise InputError(
                f"invalid name part {part!r}: use lower-case words [a-z0-9] joined by '_'",
                key="name",
            )
    return "_".join(parts)


def aggregate_series(values: np.ndarray, time: np.ndarray,
                     mask: np.ndarray | None = None) -> dict[str, float]:
    """Statistics of ``values`` (N,) sampled at ``time`` (N,) s over the frames in ``mask``.

    Returns a dict with the keys of ``SERIES_STATS`` (see the module docstring); all NaN (and
    the counts 0) when no frame is valid.
    """
    values, time, selected = _series(values, time, mask)
    valid = selected & ~np.isnan(values)
    x = values[valid]
    interval = valid[1:] & valid[:-1]
    dt = np.diff(time)[interval]
    a, b = values[:-1][interval], values[1:][interval]
    duration = float(np.sum(dt))
    stats = {
        "mean": np.nan, "std": np.nan, "min": np.nan, "max": np.nan,
        "integral": float(np.sum(0.5 * (a + b) * dt)) if len(dt) else np.nan,
        "duration": duration,
        "l2_per_duration": np.nan,
        "n_frames": float(len(x)),
        "n_nan": float(np.count_nonzero(selected) - len(x)),
    }
    if len(x):
        stats.update(mean=float(np.mean(x)), std=float(np.std(x)), min=float(np.min(x)),
                     max=float(np.max(x)))
    if duration > 0:
        # ∫ x² dt of the linear interpolant (exact for piecewise-linear x)
        square = np.sum((a * a + a * b + b * b) / 3.0 * dt)
        stats["l2_per_duration"] = float(np.sqrt(square) / duration)
    return stats


def percent_inside(signed_distance: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Percentage of the valid selected frames with signed distance ≥ 0 (inside or on the BoS)."""
    d = _selected_valid(signed_distance, mask)
    return float(100.0 * np.count_nonzero(d >= 0) / len(d)) if len(d) else np.nan


def percent_outside(signed_distance: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Percentage of the valid selected frames with signed distance < 0 (outside the BoS)."""
    d = _selected_valid(signed_distance, mask)
    return float(100.0 * np.count_nonzero(d < 0) / len(d)) if len(d) else np.nan


def phase_masks(
    time: np.ndarray, phases: Mapping[str, tuple[float, float]]
) -> dict[str, np.ndarray]:
    """Boolean masks of the frames with t0 ≤ time ≤ t1 for each phase ``name: (t0, t1)`` (s).

    Intervals are closed so that the integrals of adjacent phases add up to the whole.
    """
    time = np.asarray(time, dtype=float)
    masks = {}
    for name, interval in phases.items():
        try:
            t0, t1 = (float(t) for t in interval)
        except (TypeError, ValueError):
            raise InputError(f"a phase must be a pair (t0, t1) of times in s, got {interval!r}",
                             key=f"phases.{name}") from None
        if not (t0 <= t1):
            raise InputError(f"phase ends before it starts: ({t0}, {t1})", key=f"phases.{name}")
        masks[name] = (time >= t0) & (time <= t1)
    return masks


def aggregate_phases(
    metric: str,
    values: np.ndarray,
    time: np.ndarray,
    phases: Mapping[str, tuple[float, float]] | None = None,
    mask: np.ndarray | None = None,
    bos_distance: bool = False,
) -> dict[str, float]:
    """All statistics of one metric for the whole selection and for each phase, flat by PI name.

    Args:
        metric: metric name, e.g. ``zmp_bos_distance``.
        values: (N,) per-frame values.
        time: (N,) frame times, s.
        phases: ``name: (t0, t1)`` intervals (s), intersected with ``mask``.
        mask: (N,) frames of the analysed window (default: all).
        bos_distance: add ``percent_inside`` / ``percent_outside`` (values are signed distances).

    Returns:
        ``{pi_name(metric, stat[, phase]): value}``.
    """
    time = np.asarray(time, dtype=float)
    base = np.ones(len(time), dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    selections: dict[str | None, np.ndarray] = {None: base}
    selections.update({name: base & m for name, m in phase_masks(time, phases or {}).items()})
    out = {}
    for phase, selection in selections.items():
        stats = aggregate_series(values, time, selection)
        if bos_distance:
            stats["percent_inside"] = percent_inside(values, selection)
            stats["percent_outside"] = percent_outside(values, selection)
        out.update({pi_name(metric, stat, phase): value for stat, value in stats.items()})
    return out


def _series(values, time, mask):
    values = np.asarray(values, dtype=float)
    time = np.asarray(time, dtype=float)
    if values.shape != time.shape or values.ndim != 1:
        raise ValueError(f"values {values.shape} and time {time.shape} must be equal 1-D shapes")
    selected = np.ones(len(values), dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    if selected.shape != values.shape:
        raise ValueError(f"mask {selected.shape} does not match values {values.shape}")
    return values, time, selected


def _selected_valid(values, mask) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    selected = np.ones(len(values), dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    values = values[selected]
    return values[~np.isnan(values)]

"""Sit-to-stand events and PIs (Aller, Harant, Mombaur 2022), as pure functions over arrays.

Events, all in s on the kinematic clock (``pos.csv`` time):

The events use the motion joints (``motion_joints``: robot.yaml ``sts_joints`` if given, else every
joint except head, neck, hand and wrist joints).

- **motion start**: the first frame at which any motion joint leaves its resting band (min -
  0.03 rad, max + 0.03 rad over the rest window = the first ``min(5 s, 10 % of the run)``), moved
  back by ``START_BACKOFF`` (0.04 s, i.e. 2 frames of the 50 Hz REEM-C data: the time a joint needs
  to cross the band; it reproduces Table 1's T1 on the real trials). No joint leaving the band:
  start = first frame. A ``motion_start_time`` in condition.yaml (a recorded trigger, or the
  generator's plan) replaces the detection: slow onsets (minimum-jerk plans) leave the band late.
- **seat-off**: the chair force falls below ``F0 + 5 % (Fs - F0)`` and stays below for
  ``SEAT_OFF_HOLD`` (0.1 s), where Fs is the seated load (median of the chair force before the
  motion start) and F0 the unloaded level (median of the last 10 % of the chair samples); the
  crossing is interpolated linearly. A 5 % threshold ignores the slow tail of the unloading and
  load-cell noise (about 1 N) and is insensitive to a constant load-cell offset.
- **standing** (end): the first frame after seat-off from which every motion-joint speed stays below
  ``REST_SPEED`` (0.2 rad/s) to the end of the recording, which must last ``REST_HOLD`` (0.2 s)
  more (the OCP's end condition: at rest in the standing pose).

Phase 1 (T1) = seat-off - start, phase 2 (T2) = end - seat-off, duration = end - start.
**Success**: seat-off and standing detected, the base at the end at least ``STANDING_HEIGHT``
(0.9) x leg length above the ground (REEM-C: 0.97 standing, 0.85-0.87 seated), the base never
below ``FALL_HEIGHT`` (0.5) x leg length, and, when the foot F/T data exist, the feet carrying at
least ``FEET_LOAD`` (50 %) of the weight at the end (the rest may hang in a safety harness).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from pi_algorithms.ingest.run import interpolate_rows

REST_WINDOW = 5.0
REST_FRACTION = 0.1
REST_BAND = 0.03
START_BACKOFF = 0.04
SEAT_OFF_RATIO = 0.05
SEAT_OFF_HOLD = 0.1
REST_SPEED = 0.2
REST_HOLD = 0.2
STANDING_HEIGHT = 0.9
FALL_HEIGHT = 0.5
FEET_LOAD = 0.5
#: joints not used for the events by default (they move on their own, e.g. the head looking around)
IGNORED_JOINTS = re.compile(r"head|neck|gripper|hand|finger|wrist|eye", re.IGNORECASE)


def motion_joints(joint_names: list[str], selected: list[str] | None = None) -> np.ndarray:
    """Indices of the joints that define the events: ``selected`` names, else all but
    IGNORED_JOINTS.
    """
    if selected:
        return np.array([joint_names.index(n) for n in selected], dtype=int)
    return np.array(
        [i for i, n in enumerate(joint_names) if not IGNORED_JOINTS.search(n)], dtype=int
    )


def motion_start(time: np.ndarray, q_joints: np.ndarray) -> float:
    """Motion start (s) from joint angles (N, J) rad; see the module docstring."""
    rest = time <= time[0] + min(REST_WINDOW, REST_FRACTION * (time[-1] - time[0]))
    lo = q_joints[rest].min(axis=0) - REST_BAND
    hi = q_joints[rest].max(axis=0) + REST_BAND
    outside = np.any((q_joints < lo) | (q_joints > hi), axis=1)
    if not outside.any():
        return float(time[0])
    return float(max(time[0], time[int(np.argmax(outside))] - START_BACKOFF))


def _first_lasting(time: np.ndarray, below: np.ndarray, hold: float) -> int | None:
    """Index of the first sample starting a run of ``below`` lasting >= ``hold`` s (or to the
    end).
    """
    edges = np.flatnonzero(np.diff(np.concatenate([[0], below.astype(int), [0]])))
    for begin, end in zip(edges[::2], edges[1::2], strict=True):
        if time[end - 1] - time[begin] >= hold or end == len(time):
            return int(begin)
    return None


@dataclass(frozen=True)
class SeatOff:
    """Seat-off time (s, NaN if not found), threshold and the seated / unloaded levels (N)."""

    time: float
    threshold: float
    seated: float
    unloaded: float


def seat_off(time: np.ndarray, chair_force: np.ndarray, start: float) -> SeatOff:
    """Seat-off from the chair force (N,) N on the kinematic clock (NaN where not recorded)."""
    ok = np.isfinite(chair_force)
    t, f = time[ok], chair_force[ok]
    if len(f) < 3:
        return SeatOff(np.nan, np.nan, np.nan, np.nan)
    before = t < start
    seated = float(np.median(f[before] if before.sum() >= 3 else f[: max(1, len(f) // 10)]))
    unloaded = float(np.median(f[-max(1, len(f) // 10):]))
    threshold = unloaded + SEAT_OFF_RATIO * (seated - unloaded)
    after = t >= start
    i = _first_lasting(t[after], f[after] < threshold, SEAT_OFF_HOLD) if seated > unloaded else None
    if i is None:
        return SeatOff(np.nan, threshold, seated, unloaded)
    k = int(np.flatnonzero(after)[0]) + i
    if k == 0:
        return SeatOff(float(t[0]), threshold, seated, unloaded)
    f0, f1 = f[k - 1], f[k]
    crossing = t[k - 1] + (t[k] - t[k - 1]) * (f0 - threshold) / (f0 - f1)
    return SeatOff(float(crossing), threshold, seated, unloaded)


def standing_time(time: np.ndarray, joint_speed: np.ndarray, after: float) -> float:
    """First time >= ``after`` from which all |joint speeds| (N, J) rad/s stay below REST_SPEED."""
    if not np.isfinite(after):
        return np.nan
    moving = np.any(np.abs(joint_speed) >= REST_SPEED, axis=1) | (time < after)
    i = len(time) if not moving.any() else int(np.flatnonzero(moving)[-1]) + 1
    if i >= len(time) or time[-1] - time[i] < REST_HOLD:
        return np.nan
    return float(time[i])


@dataclass(frozen=True)
class StsEvents:
    """Motion start, seat-off and standing times (s); durations follow."""

    start: float
    seat_off: float
    end: float

    @property
    def phase1(self) -> float:
        """T1 = seat-off - start (s)."""
        return self.seat_off - self.start

    @property
    def phase2(self) -> float:
        """T2 = end - seat-off (s)."""
        return self.end - self.seat_off

    @property
    def duration(self) -> float:
        """End - start (s)."""
        return self.end - self.start


def detect_events(
    time, q_joints, v_joints, chair_force, start: float | None = None
) -> tuple[StsEvents, SeatOff]:
    """All sit-to-stand events of a run (arrays on the kinematic clock, see the functions above);
    ``start`` (s), when known (e.g. a trigger recorded with the run), replaces the detected one.
    """
    start = motion_start(time, q_joints) if start is None else float(start)
    off = seat_off(time, chair_force, start)
    return StsEvents(start, off.time, standing_time(time, v_joints, off.time)), off


def sts_success(
    events: StsEvents, time, base_height, leg_length, feet_force_z=None, weight=None
) -> bool:
    """Success as defined in the module docstring; ``base_height`` (N,) m, ``feet_force_z`` (N,)
    N.
    """
    if not (np.isfinite(events.seat_off) and np.isfinite(events.end)):
        return False
    moving = time >= events.start
    at_end = np.argmin(np.abs(time - events.end))
    if base_height[at_end] < STANDING_HEIGHT * leg_length:
        return False
    if np.nanmin(base_height[moving]) < FALL_HEIGHT * leg_length:
        return False
    if feet_force_z is not None and weight is not None:
        final = feet_force_z[time >= events.end]
        if not np.nanmedian(final) >= FEET_LOAD * weight:
            return False
    return True


def window_max(time: np.ndarray, signal: np.ndarray, t0: float, t1: float) -> float:
    """Max of ``signal`` (N,), in its own unit, over the frames with ``time`` (N,) s in [t0, t1] s
    (NaN when the window is empty or undefined).
    """
    if not (np.isfinite(t0) and np.isfinite(t1)):
        return np.nan
    inside = (time >= t0) & (time <= t1) & np.isfinite(signal)
    return float(np.max(signal[inside])) if inside.any() else np.nan


def joint_deviation(time, q_joints, ref_time, ref_q, start: float) -> tuple[np.ndarray, np.ndarray]:
    """d_RS = |q - q_ref| per joint over the reference's span, with reference t = 0 at ``start``.

    ``q_joints`` (N, J) and ``ref_q`` (M, J) rad (same joint order), ``ref_time`` (M,) s from the
    reference's own start. Returns (mean |d| (J,) rad, ``sqrt(integral d^2 dt) / T`` (J,)
    rad/sqrt(s): the paper's |d_RS|_2 x 1/t with the time integral instead of a sum over samples, so
    that it does not depend on the sampling rate).
    """
    t_ref = np.asarray(ref_time, dtype=float) - ref_time[0] + start
    inside = (time >= t_ref[0]) & (time <= t_ref[-1])
    t = time[inside]
    if len(t) < 2:
        nan = np.full(q_joints.shape[1], np.nan)
        return nan, nan
    ref_on_clock = interpolate_rows(t_ref, np.asarray(ref_q, dtype=float), t, tolerance=0.0)
    d = np.abs(q_joints[inside] - ref_on_clock)
    span = t[-1] - t[0]
    mean = np.trapezoid(d, t, axis=0) / span
    l2 = np.sqrt(np.trapezoid(d**2, t, axis=0)) / span
    return mean, l2

"""Robustness of the sit-to-stand events and PIs to the ways real sensors fail.

A trial folder in the unified format is copied with one sensor fault applied to its CSV files
(``PERTURBATIONS``), both are computed (``pipeline.compute_run`` +
``scenarios.programs.sit_to_stand_pis``) and the events and PIs compared (``compare``). The faults,
with the amplitudes used:

- ``chair_spikes``: 3 single-sample spikes of +300 N in the chair force (during the seated phase,
  the unloading and the unloaded tail);
- ``chair_dropout``: the chair force reads 0 N for 0.1 s while the robot sits;
- ``ft_spikes``: 3 single-sample spikes of +300 N in each foot's ``force_z``;
- ``chair_peak_spike``, ``ft_peak_spike``: one single-sample spike of +300 N on the largest sample
  of the chair force / of each foot's ``force_z`` (where a spike would set the max-load PIs);
- ``ft_dropout``: the left foot F/T reads 0 (all six channels) for 0.1 s while seated;
- ``chair_offset``, ``ft_offset``: constant offsets of +20 N (chair), +10 N (each foot ``force_z``);
- ``chair_drift``, ``ft_drift``: linear load-cell drift from 0 to +20 N over the chair recording /
  0 to +10 N over the run (each foot ``force_z``);
- ``ft_clock_offset``: the F/T files' ``time`` 10 ms late against pos.csv;
- ``chair_clock_offset``: the chair's wall-clock stamps 1 h 0.5 s later (the fit must not care);
- ``chair_disconnected``, ``vel_short``: faults that must be refused with a clear error (a chair
  that never unloads, ``vel.csv`` cut to 299 rows);
- ``resample_200hz``: every per-frame file resampled from 50 to 200 Hz (cubic spline for the
  kinematics and torques, linear for the forces) on one common clock;
- ``noise``: white noise added to every channel at the level measured in the trial itself
  (``noise_levels``: robust standard deviation of a Savitzky-Golay high-pass residual), and
  ``noise_10x`` at ten times that level.

The random choices (spike positions, noise) come from a seeded generator: the table is reproducible.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline
from scipy.signal import savgol_filter

PER_FRAME = ("pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv")
FT_FILES = ("ftl.csv", "ftr.csv")
CHAIR = "chair_z_pre.csv"
SEED = 11
#: Savitzky-Golay high-pass used to measure the noise: window (samples), order, and the factor
#: turning the residual's std into the white-noise std (1 / sqrt(1 - central coefficient 1/3))
NOISE_WINDOW, NOISE_ORDER = 7, 3
NOISE_GAIN = 1.0 / np.sqrt(1.0 - 1.0 / 3.0)

#: events (s) and PIs compared, with their units
EVENTS = ("sts_motion_start", "sts_seat_off_time", "sts_end")
PIS = (
    "sts_phase1_duration",
    "sts_phase2_duration",
    "sts_duration",
    "chair_max_load",
    "foot_max_impact_force",
    "zmp_bos_distance_percent_inside_motion",
    "zmp_bos_distance_min_phase2",
    "cop_bos_distance_mean_motion",
    "angular_momentum_norm_max_motion",
    "com_velocity_norm_max_motion",
    "chair_alignment_residual_pct",
)


class Trial:
    """The CSV files of a trial folder as DataFrames (``frames[name]``), plus its other files."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.frames = {p.name: pd.read_csv(p, sep=";") for p in sorted(self.folder.glob("*.csv"))}

    def copy(self) -> dict[str, pd.DataFrame]:
        """A copy of every CSV of the trial, by file name, for one perturbation to change."""
        return {name: frame.copy() for name, frame in self.frames.items()}

    def write(self, frames: dict[str, pd.DataFrame], dest: Path) -> Path:
        """Write ``frames`` (and the trial's non-CSV files) into the folder ``dest``."""
        dest.mkdir(parents=True, exist_ok=True)
        for path in self.folder.iterdir():
            if path.suffix != ".csv":
                shutil.copy(path, dest / path.name)
        for name, frame in frames.items():
            frame.to_csv(dest / name, sep=";", index=False, float_format="%.10g")
        return dest


def chair_seconds(chair: pd.DataFrame) -> np.ndarray:
    """Chair stamps (s) from its first ``secs``."""
    return (chair["secs"] - chair["secs"].iloc[0] + chair["nsecs"] * 1e-9).to_numpy()


def _seated(chair: pd.DataFrame) -> np.ndarray:
    """Row mask of the chair samples while seated (above 90 % of the seated median)."""
    force = chair["force_z"].to_numpy()
    return force > 0.9 * np.median(force[: max(1, len(force) // 10)])


def _spikes(frame: pd.DataFrame, column: str, amplitude: float, rng, count: int = 3) -> None:
    rows = rng.choice(np.arange(1, len(frame) - 1), size=count, replace=False)
    frame.loc[rows, column] += amplitude


def chair_spikes(frames, rng):
    """Chair force spikes of +-300 N at a few seated and loaded frames."""
    chair = frames[CHAIR]
    force = chair["force_z"].to_numpy()
    seated, loaded = np.flatnonzero(_seated(chair)), np.flatnonzero(force > 0.5 * force.max())
    rows = [
        rng.choice(seated[: len(seated) // 2]),
        loaded[-1] + 1,
        len(chair) - 1 - rng.integers(1, 10),
    ]
    chair.loc[rows, "force_z"] += 300.0


def chair_dropout(frames, rng):
    """The chair force reads 0 N for 0.1 s while seated."""
    chair = frames[CHAIR]
    t = chair_seconds(chair)
    start = t[np.flatnonzero(_seated(chair))[len(chair) // 10]]
    chair.loc[(t >= start) & (t < start + 0.1), "force_z"] = 0.0


def ft_spikes(frames, rng):
    """Foot F/T normal force spikes of 300 N at a few frames of both feet."""
    for name in FT_FILES:
        _spikes(frames[name], "force_z", 300.0, rng)


def chair_peak_spike(frames, rng):
    """A chair-force spike of 300 N on its largest sample."""
    chair = frames[CHAIR]
    chair.loc[chair["force_z"].idxmax(), "force_z"] += 300.0


def ft_peak_spike(frames, rng):
    """A normal-force spike of 300 N on each foot F/T's largest sample."""
    for name in FT_FILES:
        frames[name].loc[frames[name]["force_z"].idxmax(), "force_z"] += 300.0


def ft_dropout(frames, rng):
    """The left foot F/T reads all-zero for 0.1 s at 30 % of the run."""
    ft = frames["ftl.csv"]
    t = ft["time"].to_numpy()
    ft.loc[(t >= 0.3 * t[-1]) & (t < 0.3 * t[-1] + 0.1), ft.columns[1:]] = 0.0


def chair_offset(frames, rng):
    """A constant +20 N on the chair force."""
    frames[CHAIR]["force_z"] += 20.0


def ft_offset(frames, rng):
    """A constant +10 N on both feet's normal force."""
    for name in FT_FILES:
        frames[name]["force_z"] += 10.0


def chair_drift(frames, rng):
    """The chair force drifts linearly from 0 to +20 N over the recording."""
    t = chair_seconds(frames[CHAIR])
    frames[CHAIR]["force_z"] += 20.0 * (t - t[0]) / (t[-1] - t[0])


def ft_drift(frames, rng):
    """Both feet's normal force drifts linearly from 0 to +10 N over the run."""
    for name in FT_FILES:
        t = frames[name]["time"]
        frames[name]["force_z"] += 10.0 * t / t.iloc[-1]


def ft_clock_offset(frames, rng):
    """The F/T clocks run 10 ms late against pos.csv."""
    for name in FT_FILES:
        frames[name]["time"] += 0.010


def chair_clock_offset(frames, rng):
    """The chair clock is 1 h 0.5 s ahead (the alignment must find it)."""
    chair = frames[CHAIR]
    nsecs = chair["nsecs"] + 500_000_000
    chair["secs"] += 3600 + nsecs // 1_000_000_000
    chair["nsecs"] = nsecs % 1_000_000_000


def chair_disconnected(frames, rng):
    """The chair sensor is unplugged: 0.5 +- 0.3 N noise only."""
    chair = frames[CHAIR]
    chair["force_z"] = 0.5 + 0.3 * rng.standard_normal(len(chair))


def vel_short(frames, rng):
    """vel.csv stops after 299 rows (shorter than pos.csv)."""
    frames["vel.csv"] = frames["vel.csv"].iloc[:299]


def resample_200hz(frames, rng):
    """Every per-frame file resampled to 200 Hz (linear interpolation)."""
    pos_time = frames["pos.csv"]["time"].to_numpy()
    clock = np.arange(pos_time[0], pos_time[-1] + 1e-9, 0.005)
    for name in PER_FRAME:
        frame = frames[name]
        t, values = frame["time"].to_numpy(), frame.drop(columns="time").to_numpy()
        inside = clock[(clock >= t[0]) & (clock <= t[-1])]
        if name in FT_FILES:
            new = np.column_stack([np.interp(inside, t, col) for col in values.T])
        else:
            new = CubicSpline(t, values, axis=0)(inside)
        frames[name] = pd.DataFrame(np.column_stack([inside, new]), columns=frame.columns)


def noise_levels(frames: dict[str, pd.DataFrame]) -> dict[str, pd.Series]:
    """White-noise standard deviation per column (its unit) of every CSV: the robust std (1.4826 ×
    median absolute deviation) of the Savitzky-Golay (window 7, order 3) high-pass residual, scaled
    to the noise itself (``NOISE_GAIN``).
    """
    levels = {}
    for name, frame in frames.items():
        columns = ["force_z"] if name == CHAIR else [c for c in frame.columns if c != "time"]
        values = frame[columns].to_numpy(dtype=float)
        residual = values - savgol_filter(values, NOISE_WINDOW, NOISE_ORDER, axis=0)
        mad = np.median(np.abs(residual - np.median(residual, axis=0)), axis=0)
        levels[name] = pd.Series(1.4826 * mad * NOISE_GAIN, index=columns)
    return levels


def noise(frames, rng, gain: float = 1.0):
    """Gaussian noise of ``gain`` times each signal's own noise level (``noise_levels``)."""
    for name, sigma in noise_levels(frames).items():
        frame = frames[name]
        frame[sigma.index] += (
            gain * rng.standard_normal((len(frame), len(sigma))) * sigma.to_numpy()
        )


@dataclass(frozen=True)
class Perturbation:
    """One perturbation of a real trial: name, what it models, how it changes the frames, and the
    PIs it may move by how much.
    """
    name: str
    what: str
    apply: Callable[[dict[str, pd.DataFrame], np.random.Generator], None]


PERTURBATIONS = (
    Perturbation("chair_spikes", "3 spikes +300 N in the chair force", chair_spikes),
    Perturbation("chair_dropout", "chair force 0 N for 0.1 s while seated", chair_dropout),
    Perturbation("ft_spikes", "3 spikes +300 N in each foot force_z", ft_spikes),
    Perturbation("ft_dropout", "left F/T all 0 for 0.1 s while seated", ft_dropout),
    Perturbation(
        "chair_peak_spike", "a spike +300 N on the chair force's peak sample", chair_peak_spike
    ),
    Perturbation(
        "ft_peak_spike", "a spike +300 N on each foot force_z's peak sample", ft_peak_spike
    ),
    Perturbation("chair_offset", "chair +20 N", chair_offset),
    Perturbation("ft_offset", "each foot force_z +10 N", ft_offset),
    Perturbation("chair_drift", "chair drift 0 to +20 N", chair_drift),
    Perturbation("ft_drift", "foot force_z drift 0 to +10 N", ft_drift),
    Perturbation("ft_clock_offset", "F/T time +10 ms against pos.csv", ft_clock_offset),
    Perturbation("chair_clock_offset", "chair wall clock +3600.5 s", chair_clock_offset),
    Perturbation(
        "chair_disconnected", "chair load cell unplugged (0.5 +- 0.3 N)", chair_disconnected
    ),
    Perturbation("vel_short", "vel.csv cut to its first 299 rows", vel_short),
    Perturbation("resample_200hz", "all per-frame files 50 -> 200 Hz", resample_200hz),
    Perturbation("noise", "white noise at the measured level, every channel", noise),
    Perturbation(
        "noise_10x",
        "white noise at 10 x the measured level, every channel",
        partial(noise, gain=10.0),
    ),
)


def perturbed_folder(
    trial: Trial, perturbation: Perturbation, dest: Path, seed: int = SEED
) -> Path:
    """Write ``trial`` with ``perturbation`` applied into ``dest``."""
    frames = trial.copy()
    perturbation.apply(frames, np.random.default_rng(seed))
    return trial.write(frames, dest)


def outcome(pis: dict[str, dict]) -> dict[str, float]:
    """The compared values of a run's sit-to-stand PIs: ``EVENTS`` (s; the end = start +
    duration), ``PIS`` and ``sts_success``.
    """
    values = {name: float(pis[name]["value"]) for name in (*PIS, "sts_success", *EVENTS[:2])}
    values["sts_end"] = values["sts_motion_start"] + values["sts_duration"]
    return values


def compare(clean: dict[str, float], perturbed: dict[str, float]) -> dict[str, float]:
    """Perturbed − clean for every compared value."""
    return {name: perturbed[name] - clean[name] for name in clean}


def run_outcome(robot, folder: Path) -> dict[str, float] | str:
    """``outcome`` of the run folder ``folder`` for ``robot`` (a ``RobotModel``), or the text of
    the ``InputError`` that refused it.
    """
    from pi_algorithms.errors import InputError
    from pi_algorithms.pipeline import compute_run
    from pi_algorithms.scenarios.programs import sit_to_stand_pis

    try:
        return outcome(sit_to_stand_pis(compute_run(robot, folder)))
    except InputError as exc:
        return str(exc)

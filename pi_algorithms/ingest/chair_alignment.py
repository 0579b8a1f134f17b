"""Place a chair force recorded on its own clock onto the kinematic clock by its own signal.

While the robot sits and rises, the chair and the feet carry it together: with the chair stamps
``s`` (s, from the file's first ``secs``) and the kinematic clock ``t``,

    chair(s_i) + feet(s_i + δ) ≈ b      for every chair sample i,

where ``feet`` is the summed normal force of both foot F/T sensors (N) and ``b`` (N) the part of the
weight the two sensors see (REEM-C trials: 0.87 and 0.80 × m·g; the rest hangs in the safety
harness or sits below the F/T sensors). The offset δ (s) minimises a truncated quadratic loss

    L(δ) = mean_i min((r_i − median r)², k²),
    r_i = chair(s_i) + feet(s_i + δ),   k = OUTLIER · m·g,

over the whole chair recording: a coarse grid (``COARSE_STEP``) over every δ that keeps the shorter
recording inside the longer one, then a fine grid (``FINE_STEP``) around the best coarse point.
Samples farther than k from the level count k² only, so a spike or a dropout adds a constant to
every δ instead of pulling the fit (the former half-way-point match locked onto such a glitch and
put seat-off 0.5 s late). k = 40 % keeps the foot-force swing after standing (±320 N on 498_125)
mostly inside and a dropout of the seated load (~530 N) outside. The dynamics term m·c̈_z is left
out: on the REEM-C trials it is below 40 N and changes the residual by less than 3 N RMS, while the
F/T sum itself swings ±250 N at 2.3 Hz after standing (harness), which the kinematics do not show.

The fit reports the residual r − b (N RMS over the non-outlier samples, also relative to m·g) and
the number of outlier samples. Above ``REFUSE_RESIDUAL`` × m·g (RMS) or with more than
``MAX_OUTLIER_FRACTION`` of the samples outliers the alignment is refused (``InputError``: give
``chair_start_time`` in condition.yaml); above ``WARN_RESIDUAL`` it is accepted with a warning in
the alignment note. The REEM-C trials: 6.7 % and 14.6 % of the weight, 0 and 3 outliers (the
foot-force swing after standing); robustness to sensor faults: docs/robustness.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pi_algorithms.errors import InputError

#: grid steps of the offset search (s): coarse over the whole range, fine around its best point
COARSE_STEP = 0.005
FINE_STEP = 1e-4
#: a residual beyond this fraction of the weight (N / N) is an outlier (spike, dropout)
OUTLIER = 0.4
#: residual RMS of the non-outliers (fraction of the weight) above which a warning is noted
WARN_RESIDUAL = 0.2
#: residual RMS (fraction of the weight) above which, or outlier share above which, it is refused
REFUSE_RESIDUAL = 0.35
MAX_OUTLIER_FRACTION = 0.2
#: the chair must unload at least this fraction of the weight (start vs end level) to be aligned
MIN_UNLOADING = 0.1
#: bound of the (offsets x chair samples) block evaluated at once
BLOCK_ELEMENTS = 2_000_000


@dataclass(frozen=True)
class ChairFit:
    """Result of the alignment: ``offset`` (s) added to the chair stamps gives the kinematic clock;
    ``level`` b (N); ``residual_rms`` (N) over the ``n_samples − n_outliers`` non-outlier samples;
    ``weight`` m·g (N).
    """

    offset: float
    level: float
    residual_rms: float
    n_samples: int
    n_outliers: int
    weight: float

    @property
    def relative_residual(self) -> float:
        """Residual RMS over the weight (N / N)."""
        return self.residual_rms / self.weight

    def note(self) -> str:
        """One sentence for the run's notes, with a warning above ``WARN_RESIDUAL``."""
        text = (
            f"aligned by its own signal: least-squares fit (truncated at {OUTLIER:.0%} of the "
            "weight) "
            f"of chair + feet = constant over the chair recording, offset {self.offset:.4f} s, "
            f"level {self.level:.1f} N ({self.level / self.weight:.0%} of the weight), residual "
            f"{self.residual_rms:.1f} N RMS ({self.relative_residual:.1%} of the weight), "
            f"{self.n_outliers} of {self.n_samples} samples outliers"
        )
        if self.relative_residual > WARN_RESIDUAL:
            text += (
                f"; WARNING: residual above {WARN_RESIDUAL:.0%} of the weight, check the alignment "
                f"or give chair_start_time in condition.yaml"
            )
        return text


def _residuals(offsets: np.ndarray, stamps: np.ndarray, chair: np.ndarray,
               t_feet: np.ndarray, feet: np.ndarray) -> np.ndarray:
    """R (G, M) = chair + feet(stamps + δ) for each offset δ (G,); NaN outside the feet's span."""
    shifted = stamps[None, :] + offsets[:, None]
    r = chair[None, :] + np.interp(shifted, t_feet, feet)
    r[(shifted < t_feet[0]) | (shifted > t_feet[-1])] = np.nan
    return r


def _loss(r: np.ndarray, cap: float) -> np.ndarray:
    """Truncated quadratic loss (G,) of residual rows (G, M) about their medians (NaN ignored)."""
    e = r - _row_medians(r)
    return np.nanmean(np.minimum(e**2, cap**2), axis=1)


def _row_medians(r: np.ndarray) -> np.ndarray:
    """The median (G, 1) of the non-NaN values of each row of ``r`` (G, M), NaN for a row of NaN
    only: ``np.nanmedian(r, axis=1, keepdims=True)``, value for value (the mean of the two middle
    values of an even count), ~8x faster (one sort, no masked arrays).
    """
    ordered = np.sort(r, axis=1)  # NaN last
    count = np.count_nonzero(~np.isnan(r), axis=1)[:, None]
    low = np.take_along_axis(ordered, np.maximum((count - 1) // 2, 0), axis=1)
    high = np.take_along_axis(ordered, np.minimum(count // 2, r.shape[1] - 1), axis=1)
    return (low + high) / 2


def _best_offset(grid: np.ndarray, stamps, chair, t_feet, feet, cap: float) -> float:
    """The offset of ``grid`` with the least loss, evaluated in blocks of bounded size."""
    rows = max(1, BLOCK_ELEMENTS // len(stamps))
    losses = np.concatenate([_loss(_residuals(grid[i:i + rows], stamps, chair, t_feet, feet), cap)
                             for i in range(0, len(grid), rows)])
    return float(grid[int(np.nanargmin(losses))])


def offset_range(stamps: np.ndarray, t_feet: np.ndarray) -> tuple[float, float]:
    """Offsets (s) that keep the shorter of the two recordings inside the longer one."""
    low, high = t_feet[0] - stamps[0], t_feet[-1] - stamps[-1]
    return (low, high) if low <= high else (high, low)


def fit_chair_offset(stamps: np.ndarray, chair: np.ndarray, t_feet: np.ndarray, feet: np.ndarray,
                     weight: float, path: Path) -> ChairFit:
    """Fit the offset (module docstring) of the chair force ``chair`` (M,) N at ``stamps`` (M,) s
    to the summed foot force ``feet`` (N,) N at ``t_feet`` (N,) s (finite samples only);
    ``weight`` m·g (N). ``InputError`` (naming ``path``) when the chair does not unload or the
    residual is above the refusal threshold.
    """
    k = max(1, len(chair) // 20)
    unloading = np.median(chair[:k]) - np.median(chair[-k:])
    if len(chair) < 3 or len(t_feet) < 2 or unloading < MIN_UNLOADING * weight:
        raise InputError(
            f"cannot align the chair force: it does not unload (by at least "
            f"{MIN_UNLOADING:.0%} of the weight); give chair_start_time in condition.yaml",
            file=path,
            column="force_z",
        )
    cap = OUTLIER * weight
    low, high = offset_range(stamps, t_feet)
    coarse = np.arange(low, high + COARSE_STEP / 2, COARSE_STEP)
    best = _best_offset(coarse, stamps, chair, t_feet, feet, cap)
    fine = np.arange(
        max(low, best - COARSE_STEP), min(high, best + COARSE_STEP) + FINE_STEP / 2, FINE_STEP
    )
    best = _best_offset(fine, stamps, chair, t_feet, feet, cap)
    r = _residuals(np.array([best]), stamps, chair, t_feet, feet)[0]
    r = r[np.isfinite(r)]
    level = float(np.median(r))
    inlier = np.abs(r - level) <= cap
    fit = ChairFit(
        offset=best,
        level=level,
        residual_rms=float(np.sqrt(np.mean((r[inlier] - level) ** 2))),
        n_samples=len(r),
        n_outliers=int((~inlier).sum()),
        weight=weight,
    )
    if (
        fit.relative_residual > REFUSE_RESIDUAL
        or fit.n_outliers > MAX_OUTLIER_FRACTION * fit.n_samples
    ):
        raise InputError(
            f"chair force does not fit the foot forces (chair + feet = constant): residual "
            f"{fit.residual_rms:.0f} N RMS ({fit.relative_residual:.0%} of the weight, limit "
            f"{REFUSE_RESIDUAL:.0%}), {fit.n_outliers} of {fit.n_samples} samples off by more "
            f"than {OUTLIER:.0%} of the weight; give chair_start_time in condition.yaml",
            file=path,
            column="force_z",
        )
    return fit

"""Spikes out of a sampled signal: a Hampel identifier about a local robust line.

For each sample i, the ``2 half_width + 1`` samples centred on it (NaN samples and the ends left
out) get a robust straight line: the Theil-Sen slope (median of the pairwise slopes) and the median
of the samples minus the slope times their offset, its value at i being ``line_i``. The residuals
of the window's samples about that line have a median absolute deviation MAD; sample i is an outlier
when ``|x_i - line_i| > sigmas * 1.4826 * MAD`` (1.4826 MAD: the standard deviation of Gaussian
residuals) and is replaced by ``line_i``.

Why a line and not the plain Hampel filter's median: on the steep flanks of a foot impact (100 N
per frame) the window's spread is the ramp itself, and a +300 N spike there stays within 3 MAD of
the median; about the line, the ramp leaves residuals of its curvature only. A real peak spanning
several samples bends the residuals of its whole window alike and stays; medians ignore up to
``half_width`` outliers, so a spike that a resampling spreads over two frames goes too. Pure numpy
(``sliding_window_view``), no per-sample loop.
"""

from __future__ import annotations

import warnings

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

#: window half-width (samples; 3: 7-sample windows, 0.14 s at 50 Hz) and threshold (robust sigmas)
HALF_WIDTH = 3
SIGMAS = 3.0
#: MAD -> standard deviation of Gaussian residuals
MAD_TO_SIGMA = 1.4826


def despike(
    signal: np.ndarray, half_width: int = HALF_WIDTH, sigmas: float = SIGMAS
) -> tuple[np.ndarray, np.ndarray]:
    """The ``signal`` (N,) with its outliers (module docstring) replaced by their window's robust
    line, in the signal's unit, and the (N,) bool mask of the replaced samples.
    """
    x = np.asarray(signal, dtype=float)
    windows = sliding_window_view(np.pad(x, half_width, constant_values=np.nan), 2 * half_width + 1)
    offset = np.arange(-half_width, half_width + 1, dtype=float)
    first, second = np.triu_indices(len(offset), 1)
    pair_slopes = (windows[:, second] - windows[:, first]) / (offset[second] - offset[first])
    with warnings.catch_warnings():  # an all-NaN window gives NaN (no outlier), without a warning
        warnings.simplefilter("ignore", RuntimeWarning)
        slope = np.nanmedian(pair_slopes, axis=1)
        line = np.nanmedian(windows - slope[:, None] * offset, axis=1)
        residual = windows - (line[:, None] + slope[:, None] * offset)
        mad = np.nanmedian(np.abs(residual - np.nanmedian(residual, axis=1)[:, None]), axis=1)
    outlier = np.abs(x - line) > sigmas * MAD_TO_SIGMA * mad
    return np.where(outlier, line, x), outlier

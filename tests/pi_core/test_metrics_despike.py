"""Despiking before the max-load PIs (``metrics.despike``): analytic signals with known spikes."""

from __future__ import annotations

import numpy as np

from pi_algorithms.metrics.despike import despike

T = np.arange(0.0, 3.0, 0.02)  # s, 50 Hz
#: a foot-impact-like load (N): 500 N, a bump of +450 N at 1.5 s (sigma 0.08 s: the real trials'
#: impacts rise by ~40 N over the last frame), a ramp of 100 N per frame from 0.5 to 0.62 s, and
#: 0.5 N of noise
LOAD = (
    500.0
    + 450.0 * np.exp(-0.5 * ((T - 1.5) / 0.08) ** 2)
    + np.clip((T - 0.5) * 5000.0, 0.0, 600.0)
    + 0.5 * np.random.default_rng(0).standard_normal(len(T))
)


def test_a_clean_signal_keeps_its_peak():
    """Only noise moves: samples within 3 robust sigmas of a 7-sample window's MAD, by < 2 N."""
    clean, _ = despike(LOAD)
    assert clean.max() == LOAD.max()
    assert np.abs(clean - LOAD).max() < 2.0


def test_spikes_on_flat_ramp_and_peak_go_and_the_peak_stays():
    """+300 N on one sample of the flat start, of the 100 N/frame ramp, on the peak, and +150 N on
    two adjacent samples (a spike spread by a resampling): the off-peak ones are replaced within
    0.5 N of the clean value (asserted: 5 N); the peak sample by the line through its window, below
    the peak, so the maximum becomes its neighbour's (measured -12 N; raw: +300 N).
    """
    spiked = LOAD.copy()
    peak = int(np.argmax(LOAD))
    ramp = int(np.searchsorted(T, 0.53))
    for index, amplitude in ((10, 300.0), (ramp, 300.0), (peak, 300.0), (120, 150.0), (121, 150.0)):
        spiked[index] += amplitude
    clean, replaced = despike(spiked)
    assert replaced[[10, ramp, peak, 120, 121]].all()
    np.testing.assert_allclose(clean[[10, ramp, 120, 121]], LOAD[[10, ramp, 120, 121]], atol=5.0)
    assert abs(clean.max() - LOAD.max()) < 20.0
    assert spiked.max() - LOAD.max() > 290.0


def test_nan_samples_are_left_out():
    signal = LOAD.copy()
    signal[:5] = np.nan
    signal[40] += 300.0
    clean, replaced = despike(signal)
    assert np.isnan(clean[:5]).all() and not replaced[:5].any()
    assert replaced[40] and abs(clean[40] - LOAD[40]) < 5.0

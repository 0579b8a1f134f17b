"""Aggregates: sampling-rate independent integrals, NaN handling, phases and names."""

import numpy as np
import pytest

from pi_algorithms.aggregates import (
    aggregate_phases,
    aggregate_series,
    percent_inside,
    percent_outside,
    phase_masks,
    pi_name,
)
from pi_algorithms.errors import InputError


@pytest.mark.parametrize("rate", [50.0, 200.0, 1000.0])
def test_integral_is_independent_of_the_sampling_rate(rate):
    t = np.arange(0.0, 2.0 + 0.5 / rate, 1.0 / rate)
    stats = aggregate_series(np.sin(np.pi * t / 2.0), t)  # ∫0^2 sin(πt/2) dt = 4/π
    assert stats["integral"] == pytest.approx(4.0 / np.pi, rel=2e-4)
    assert stats["duration"] == pytest.approx(2.0)


def test_non_uniform_steps_linear_signal_is_exact():
    t = np.array([0.0, 0.1, 0.15, 0.6, 1.0])
    stats = aggregate_series(3.0 * t + 1.0, t)
    assert stats["integral"] == pytest.approx(2.5, abs=1e-14)  # 1.5 t² + t at 1
    # ∫ x² dt exactly for piecewise-linear x: ∫0^1 (3t+1)² dt = 7
    assert stats["l2_per_duration"] == pytest.approx(np.sqrt(7.0) / 1.0, abs=1e-14)


def test_statistics_skip_and_count_nan_frames_and_respect_the_mask():
    t = np.arange(8) * 0.1
    x = np.array([1.0, 2.0, np.nan, 4.0, 5.0, 6.0, np.nan, 100.0])
    mask = t < 0.65  # drops the last frame
    stats = aggregate_series(x, t, mask)
    valid = np.array([1.0, 2.0, 4.0, 5.0, 6.0])
    assert stats["mean"] == pytest.approx(valid.mean())
    assert stats["std"] == pytest.approx(valid.std())
    assert (stats["min"], stats["max"]) == (1.0, 6.0)
    assert (stats["n_frames"], stats["n_nan"]) == (5.0, 2.0)
    # only intervals with both ends valid: [0, .1], [.3, .4], [.4, .5]
    assert stats["integral"] == pytest.approx(0.1 * (1.5 + 4.5 + 5.5))
    assert stats["duration"] == pytest.approx(0.3)


def test_constant_series_l2_per_duration_and_empty_selection():
    t = np.linspace(0.0, 4.0, 41)
    stats = aggregate_series(np.full(41, 2.0), t)
    assert stats["l2_per_duration"] == pytest.approx(2.0 / np.sqrt(4.0))
    empty = aggregate_series(np.full(41, np.nan), t)
    assert empty["n_frames"] == 0.0 and empty["n_nan"] == 41.0
    assert all(
        np.isnan(empty[k]) for k in ("mean", "std", "min", "max", "integral", "l2_per_duration")
    )


def test_percent_inside_and_outside():
    d = np.array([0.01, 0.0, -0.02, np.nan, 0.03, -0.01, 0.02, 0.05])
    assert percent_inside(d) == pytest.approx(100.0 * 5 / 7)
    assert percent_outside(d) == pytest.approx(100.0 * 2 / 7)
    assert np.isnan(percent_inside(d, d > 0.1))  # no valid frame


def test_phase_masks_are_closed_intervals_and_validated():
    t = np.arange(11) * 0.1
    masks = phase_masks(t, {"before_seat_off": (0.0, 0.5), "after_seat_off": (0.5, 1.0)})
    assert masks["before_seat_off"].sum() == 6 and masks["after_seat_off"].sum() == 6
    with pytest.raises(InputError, match="ends before it starts") as err:
        phase_masks(t, {"bad": (0.6, 0.5)})
    assert err.value.key == "phases.bad"
    with pytest.raises(InputError):
        phase_masks(t, {"bad": (0.6,)})


def test_aggregate_phases_names_and_phase_integrals_add_up():
    t = np.linspace(0.0, 2.0, 201)
    d = 0.05 * np.cos(np.pi * t)
    pis = aggregate_phases("zmp_bos_distance", d, t,
                           {"before_seat_off": (0.0, 0.8), "after_seat_off": (0.8, 2.0)},
                           bos_distance=True)
    assert pis["zmp_bos_distance_integral_before_seat_off"] + pis[
        "zmp_bos_distance_integral_after_seat_off"
    ] == pytest.approx(pis["zmp_bos_distance_integral"])
    assert pis["zmp_bos_distance_percent_inside"] + pis["zmp_bos_distance_percent_outside"] == 100.0
    assert pis["zmp_bos_distance_max_before_seat_off"] == pytest.approx(0.05)
    assert "zmp_bos_distance_mean_after_seat_off" in pis
    assert len(pis) == 3 * 11


def test_pi_name():
    assert pi_name("zmp_bos_distance", "mean") == "zmp_bos_distance_mean"
    assert (
        pi_name("zmp_bos_distance", "mean", "after_seat_off")
        == "zmp_bos_distance_mean_after_seat_off"
    )
    for bad in ("ZMP", "a-b", "", "a__b", "_a"):
        with pytest.raises(InputError):
            pi_name(bad, "mean")

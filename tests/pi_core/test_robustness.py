"""The two real REEM-C trials under sensor faults (``pi_algorithms.robustness``): events within
20 ms, PIs within the tolerances of docs/robustness.md, or a clear error.

Events are checked for every fault from the reader alone (fast); the PIs, which need the whole
pipeline, for the faults that touch their inputs most (resampling, noise, offsets, a spike on
the peak of each max-load PI, which the Hampel filter must take out).
``benchmarks/robustness_table.py`` prints the full table.
"""

from __future__ import annotations

import pytest
from helpers.data import STS_EXPERIMENT, STS_TRIALS

from pi_algorithms.errors import InputError
from pi_algorithms.ingest import read_run
from pi_algorithms.model import RobotModel
from pi_algorithms.robustness import PERTURBATIONS, Trial, compare, perturbed_folder, run_outcome
from pi_algorithms.scenarios.programs import run_events

EVENT_TOLERANCE = 0.020          # s
REFUSED = {"chair_disconnected": ("chair_z_pre.csv", "does not unload"),
           "vel_short": ("vel.csv", "shorter than pos.csv")}
#: PI tolerances (docs/robustness.md): durations (s), loads (N), % of frames, distances (m),
#: normalized angular momentum (1/s), CoM speed (m/s)
PI_TOLERANCE = {"sts_phase1_duration": 0.03, "sts_phase2_duration": 0.03, "sts_duration": 0.03,
                "chair_max_load": 5.0, "foot_max_impact_force": 15.0,
                "zmp_bos_distance_percent_inside_motion": 2.0, "zmp_bos_distance_min_phase2": 1e-3,
                "cop_bos_distance_mean_motion": 3e-3, "angular_momentum_norm_max_motion": 2e-3,
                "com_velocity_norm_max_motion": 1e-3}
#: what an offset adds to the PI it measures (N): the chair's +20 N, both feet's +10 N each
ADDED = {"chair_offset": {"chair_max_load": 20.0}, "ft_offset": {"foot_max_impact_force": 20.0}}
#: a spike on the peak sample: despiking replaces the peak itself by the line through its window,
#: which lies below a peak (docs/robustness.md: measured -6.9 N); without despiking +194 to +252 N
PEAK_SPIKE_TOLERANCE = {"chair_peak_spike": {"chair_max_load": 10.0}}
PI_FAULTS = (
    "resample_200hz", "noise", "chair_offset", "ft_offset", "chair_peak_spike", "ft_peak_spike"
)
BY_NAME = {p.name: p for p in PERTURBATIONS}


@pytest.fixture(scope="module")
def robot():
    return RobotModel.from_config(STS_EXPERIMENT / "robot.yaml")


@pytest.fixture(scope="module")
def trials():
    return {name: Trial(STS_EXPERIMENT / name) for name in STS_TRIALS}


def _events(robot, folder):
    events, _, _ = run_events(robot, read_run(folder, robot))
    return events


@pytest.fixture(scope="module")
def clean_events(robot):
    return {name: _events(robot, STS_EXPERIMENT / name) for name in STS_TRIALS}


@pytest.mark.parametrize("trial", STS_TRIALS)
@pytest.mark.parametrize("fault", [p.name for p in PERTURBATIONS])
def test_events_move_less_than_20_ms_or_the_fault_is_refused(
    tmp_path, robot, trials, clean_events, trial, fault
):
    folder = perturbed_folder(trials[trial], BY_NAME[fault], tmp_path / "run")
    if fault in REFUSED:
        with pytest.raises(InputError) as err:
            _events(robot, folder)
        assert (err.value.file.name, REFUSED[fault][1] in err.value.message) == (
            REFUSED[fault][0],
            True,
        )
        return
    clean, moved = clean_events[trial], _events(robot, folder)
    for event in ("start", "seat_off", "end"):
        assert abs(getattr(moved, event) - getattr(clean, event)) < EVENT_TOLERANCE, event


@pytest.fixture(scope="module")
def clean_outcomes(robot):
    return {name: run_outcome(robot, STS_EXPERIMENT / name) for name in STS_TRIALS}


@pytest.mark.parametrize("trial", STS_TRIALS)
@pytest.mark.parametrize("fault", PI_FAULTS)
def test_pis_move_within_the_stated_tolerances(
    tmp_path, robot, trials, clean_outcomes, trial, fault
):
    moved = run_outcome(robot, perturbed_folder(trials[trial], BY_NAME[fault], tmp_path / "run"))
    assert not isinstance(moved, str), moved
    assert moved["sts_success"] == 1.0
    delta = compare(clean_outcomes[trial], moved)
    for name, tolerance in {**PI_TOLERANCE, **PEAK_SPIKE_TOLERANCE.get(fault, {})}.items():
        expected = ADDED.get(fault, {}).get(name, 0.0)
        assert abs(delta[name] - expected) <= tolerance, (name, delta[name])

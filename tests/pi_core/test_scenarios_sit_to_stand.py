"""Sit-to-stand events and PIs: synthetic signals with known events, and the two real REEM-C
trials.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from helpers.data import STS_EXPERIMENT

from pi_algorithms.errors import InputError
from pi_algorithms.ingest import find_run_files
from pi_algorithms.programs import load_result
from pi_algorithms.scenarios import sit_to_stand as sts
from pi_algorithms.scenarios.programs import sit_to_stand_pis

DT = 0.005
T = np.arange(0.0, 4.0, DT)


def test_motion_start_is_the_band_exit_moved_back():
    q = np.zeros((len(T), 3))
    q[:, 1] = np.where(T > 1.0, 0.5 * (T - 1.0), 0.0)  # 0.5 rad/s ramp from t = 1 s
    q[:, 2] = 0.01 * np.sin(20 * T)  # resting noise inside the band
    exit_time = 1.0 + sts.REST_BAND / 0.5
    assert sts.motion_start(T, q) == pytest.approx(exit_time - sts.START_BACKOFF, abs=DT)
    assert sts.motion_start(T, np.zeros((len(T), 2))) == T[0]


def chair_unloading(t_off: float, noise: float = 1.0, offset: float = 3.0) -> np.ndarray:
    """500 N seated, a linear unloading ending exactly at ``t_off``, load-cell noise and offset."""
    rng = np.random.default_rng(1)
    force = np.interp(T, [0.0, t_off - 0.5, t_off], [500.0, 500.0, 0.0]) + offset
    return force + noise * rng.standard_normal(len(T))


def test_seat_off_from_a_known_unloading():
    force = chair_unloading(2.0)
    off = sts.seat_off(T, force, start=1.0)
    assert off.seated == pytest.approx(503.0, abs=1.0) and off.unloaded == pytest.approx(
        3.0, abs=1.0
    )
    # threshold 5 % of the 500 N drop above the unloaded level: crossed 0.05 x 0.5 s before t_off
    assert off.time == pytest.approx(2.0 - sts.SEAT_OFF_RATIO * 0.5, abs=0.01)
    force[(T > 2.2) & (T < 2.21)] = 400.0  # a short bump is not a re-sit: still the first crossing
    assert sts.seat_off(T, force, start=1.0).time == pytest.approx(off.time, abs=1e-9)
    # never leaves the chair
    assert np.isnan(sts.seat_off(T, np.full(len(T), 500.0), start=1.0).time)
    # chair recorded from 1 s only: seated level from its start
    partial = np.where(T < 1.0, np.nan, force)
    assert sts.seat_off(T, partial, start=0.5).time == pytest.approx(off.time, abs=0.01)


def test_standing_time_and_durations():
    speed = np.zeros((len(T), 2))
    speed[(T > 1.0) & (T < 3.0), 0] = 1.0
    assert sts.standing_time(T, speed, after=2.0) == pytest.approx(3.0, abs=DT)
    speed[-10:, 1] = 1.0  # still moving at the end of the recording
    assert np.isnan(sts.standing_time(T, speed, after=2.0))
    events = sts.StsEvents(start=1.0, seat_off=1.4, end=2.9)
    assert (events.phase1, events.phase2, events.duration) == pytest.approx((0.4, 1.5, 1.9))


def test_success_definition():
    events = sts.StsEvents(1.0, 1.4, 2.9)
    leg = 0.86
    base = np.interp(T, [0, 1.4, 2.9], [0.73, 0.73, 0.84])
    assert sts.sts_success(events, T, base, leg)
    assert not sts.sts_success(events, T, base - 0.1, leg)  # never stands upright
    fallen = base.copy()
    fallen[T > 3.2] = 0.3
    assert not sts.sts_success(events, T, fallen, leg)  # falls after standing
    feet = np.where(T > 2.9, 200.0, 100.0)
    assert not sts.sts_success(events, T, base, leg, feet, weight=760.0)  # hangs in the harness
    assert not sts.sts_success(sts.StsEvents(1.0, np.nan, np.nan), T, base, leg)


def test_joint_deviation_of_a_constant_offset_and_a_ramp():
    q = np.column_stack([np.sin(T), np.cos(T)])
    ref_t = np.arange(0.0, 2.0 + 1e-9, 0.01)  # 100 Hz reference from its own t = 0
    ref = np.column_stack([np.sin(ref_t + 1.0) - 0.02, np.cos(ref_t + 1.0) + ref_t * 0.01])
    mean, l2 = sts.joint_deviation(T, q, ref_t, ref, start=1.0)
    np.testing.assert_allclose(mean, [0.02, 0.01], atol=1e-4)  # |ramp| averages 0.01 over 2 s
    np.testing.assert_allclose(
        l2, [0.02 * np.sqrt(2.0) / 2.0, np.sqrt(0.01**2 * 8 / 3) / 2.0], rtol=1e-3
    )


def test_motion_joints_exclude_the_head_unless_chosen():
    names = ["leg_1", "head_1_joint", "arm_wrist", "torso"]
    assert sts.motion_joints(names).tolist() == [0, 3]
    assert sts.motion_joints(names, ["head_1_joint"]).tolist() == [1]


@pytest.fixture(scope="module")
def trial_pis():
    out = {}
    for trial in ("477_104", "498_125"):
        inputs = {**find_run_files(STS_EXPERIMENT / trial), "robot": STS_EXPERIMENT / "robot.yaml"}
        out[trial] = sit_to_stand_pis(load_result(inputs))
    return out


# Table 1 of Aller et al. 2022: P1 115 % lists 1.59 s; P2 30 %: 1.66 s. docs/protocols.md explains
# why these are the trials' conditions and why T1/T2 are not compared with the table.
@pytest.mark.parametrize("trial,duration", [("477_104", 1.59), ("498_125", 1.66)])
def test_real_trials_match_table_1(trial_pis, trial, duration):
    pis = trial_pis[trial]
    assert pis["sts_success"]["value"] == 1.0
    assert pis["sts_duration"]["value"] == pytest.approx(duration, abs=0.015)
    # loads within the ranges the paper reports (chair max load 623-901 N, foot impact 700-1050 N)
    assert 623 < pis["chair_max_load"]["value"] < 901
    assert 700 < pis["foot_max_impact_force"]["value"] < 1050
    assert pis["zmp_bos_distance_min_phase2"]["value"] > 0  # no tipping after seat-off
    assert "no reference motion" in pis["joint_deviation_notes"]["value"]
    # the chair fit's residual (docs/pi_core.md): the foot-force swing after standing, < 20 % of m·g
    assert 0 < pis["chair_alignment_residual_pct"]["value"] < 20
    assert pis["chair_alignment_residual"]["value"] == pytest.approx(
        pis["chair_alignment_residual_pct"]["value"] / 100 * 77.5 * 9.81)


@pytest.mark.parametrize("trial", ["477_104", "498_125"])
def test_real_seat_off_is_where_the_base_starts_to_rise(trial_pis, trial):
    """Independent of the chair signal: the thighs leave the seat when the pelvis, which sinks
    while the robot leans forward, reaches its lowest point (pos.csv base height) and rises: within
    25 ms (the 20 ms frame of the lowest point, whose bottom is flat to 0.2 mm over 3 frames).
    Measured 20 / 1 ms; the former half-way-point alignment put seat-off 24 / 87 ms after it.
    """
    pos = pd.read_csv(STS_EXPERIMENT / trial / "pos.csv", sep=";")
    rising = pos["time"] > trial_pis[trial]["sts_motion_start"]["value"]
    lowest = pos["time"][rising].iloc[int(np.argmin(pos["base_link_tz"][rising].to_numpy()))]
    assert trial_pis[trial]["sts_seat_off_time"]["value"] == pytest.approx(lowest, abs=0.025)


def test_run_without_chair_is_an_input_error():
    inputs = {**find_run_files(STS_EXPERIMENT / "477_104"), "robot": STS_EXPERIMENT / "robot.yaml"}
    del inputs["chair"]
    with pytest.raises(InputError, match="chair"):
        sit_to_stand_pis(load_result(inputs))


def trial_copy(tmp_path, **condition) -> Path:
    """477_104 in ``tmp_path/run`` with ``condition`` added to its condition.yaml."""
    run = tmp_path / "run"
    shutil.copytree(STS_EXPERIMENT / "477_104", run)
    doc = yaml.safe_load((run / "condition.yaml").read_text())
    (run / "condition.yaml").write_text(yaml.safe_dump({**doc, **condition}))
    return run


def sts_pis_of(run: Path) -> dict[str, dict]:
    return sit_to_stand_pis(
        load_result({**find_run_files(run), "robot": STS_EXPERIMENT / "robot.yaml"})
    )


def test_joint_deviation_from_a_reference_input(tmp_path):
    """The trial itself from frame K on, on its own clock (from 100 s), one knee offset by 0.02 rad:
    aligned at the motion start (= time[K]), the deviation is 0.02 rad there and 0 elsewhere.
    """
    pos = pd.read_csv(STS_EXPERIMENT / "477_104" / "pos.csv", sep=";")
    k, knee = 300, "leg_left_4_joint"
    run = trial_copy(tmp_path, motion_start_time=float(pos["time"][k]))
    joints = [c for c in pos.columns if c.endswith("_joint")]
    reference = pos.loc[k:, ["time", *joints]].copy()  # no base columns: only the joints are needed
    reference["time"] += 100.0 - reference["time"].iloc[0]
    reference[knee] += 0.02
    reference.to_csv(run / "reference.csv", sep=";", index=False, float_format="%.17g")
    pis = sts_pis_of(run)
    assert "joint_deviation_notes" not in pis
    mean = dict(
        zip(pis["joint_deviation_mean"]["label"], pis["joint_deviation_mean"]["value"], strict=True)
    )
    l2 = dict(
        zip(pis["joint_deviation_l2"]["label"], pis["joint_deviation_l2"]["value"], strict=True)
    )
    assert set(mean) == {j for j in joints if not j.startswith("head")}  # the motion joints
    span = pos["time"].iloc[-1] - pos["time"][k]
    assert mean[knee] == pytest.approx(0.02, abs=1e-12)
    assert l2[knee] == pytest.approx(0.02 / np.sqrt(span), abs=1e-12)  # sqrt(d^2 T) / T
    assert max(v for j, v in mean.items() if j != knee) < 1e-12
    # starting one frame later, the reference lags by a frame: off wherever the joints move
    reference.iloc[1:].to_csv(run / "reference.csv", sep=";", index=False, float_format="%.17g")
    lagging = sts_pis_of(run)["joint_deviation_mean"]
    assert (
        max(v for j, v in zip(lagging["label"], lagging["value"], strict=True) if j != knee) > 1e-3
    )


def test_reference_errors_name_file_column_and_key(tmp_path):
    run = trial_copy(tmp_path)
    pos = pd.read_csv(run / "pos.csv", sep=";")
    pos.drop(columns=["leg_right_4_joint"]).to_csv(run / "reference.csv", sep=";", index=False)
    with pytest.raises(InputError) as err:
        sts_pis_of(run)
    assert (err.value.file.name, err.value.column) == ("reference.csv", "leg_right_4_joint")
    pos.rename(columns={"torso_1_joint": "waist"}).to_csv(
        run / "reference.csv", sep=";", index=False
    )
    with pytest.raises(InputError) as err:
        sts_pis_of(run)
    assert (err.value.file.name, err.value.column) == ("reference.csv", "waist")
    (run / "reference.csv").unlink()
    old = trial_copy(tmp_path / "old", reference_motion="reference_pos.csv")
    with pytest.raises(InputError) as err:
        sts_pis_of(old)
    assert (err.value.file.name, err.value.key) == ("condition.yaml", "reference_motion")

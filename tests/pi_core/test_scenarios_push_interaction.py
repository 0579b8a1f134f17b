"""Push-recovery and interaction PIs: analytic signals, and MuJoCo runs with their ground truth."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pi_algorithms.ingest import find_run_files
from pi_algorithms.programs import load_result
from pi_algorithms.scenarios import interaction, push_recovery
from pi_algorithms.scenarios.programs import interaction_pis, push_recovery_pis

T = np.arange(0.0, 3.0, 0.01)


def test_com_excursion_and_recovery_time_of_a_damped_sway():
    push = 0.5
    sway = np.where(T > push, 0.03 * np.exp(-3.0 * (T - push)) * np.sin(6.0 * (T - push)), 0.0)
    com = np.column_stack([0.01 + sway, np.zeros_like(T), np.full_like(T, 0.8)])
    vel = np.gradient(com, T, axis=0)
    u = T[T > push] - push
    assert push_recovery.com_excursion(T, com, push) == pytest.approx(
        np.max(np.abs(sway)), abs=1e-12
    )
    speed = np.abs(np.gradient(sway, T))
    last_fast = T[np.flatnonzero(speed >= push_recovery.REST_SPEED)[-1]]
    assert push_recovery.recovery_time(T, vel, push) == pytest.approx(
        last_fast + 0.01 - push, abs=1e-9
    )
    # never at rest
    assert u.size and np.isnan(push_recovery.recovery_time(T, vel + [0.1, 0, 0], push))


def test_fall_and_tilt():
    com = np.column_stack([np.zeros_like(T), np.zeros_like(T), np.where(T < 2.0, 0.8, 0.5)])
    assert push_recovery.fell(T, com, np.zeros_like(T), push_time=0.5)
    upright = com.copy()
    upright[:, 2] = 0.8
    quat = np.tile([np.sin(0.35), 0.0, 0.0, np.cos(0.35)], (len(T), 1))  # 0.7 rad about x
    np.testing.assert_allclose(push_recovery.base_tilt(quat), 0.7)
    assert push_recovery.fell(T, upright, push_recovery.base_tilt(quat), 0.5)
    assert not push_recovery.fell(T, upright, np.zeros_like(T), 0.5)


def test_max_sustained_hand_force():
    kept = np.ones(len(T), dtype=bool)
    force = np.where(T >= 0.5, 100.0, 0.0)
    force[T >= 2.0] = 150.0  # 150 N for 0.99 s only: shorter than HOLD
    assert interaction.max_sustained_force(T, force, kept) == 100.0
    assert interaction.max_sustained_force(T, np.where(T >= 1.5, 150.0, force), kept) == 150.0
    lost = interaction.balance_kept(np.where(T < 1.2, 0.8, 0.5), None, 700.0)
    assert lost[T < 1.2].all() and not lost[T >= 1.2].any()
    # 100 N held 0.7 s before the fall
    assert interaction.max_sustained_force(T, force, lost) == 0.0
    feet = np.where(T < 2.5, 700.0, 10.0)  # a foot lifts at 2.5 s
    assert not interaction.balance_kept(np.full_like(T, 0.8), feet, 700.0)[-1]


@pytest.fixture(scope="module")
def pushes(tmp_path_factory):
    """Two simulated pushes on REEM-C (Hyon controller): a small one it survives, a large one it
    does not.
    """
    from simulation.scenarios.push_recovery import Push, run_push

    out = {}
    for impulse in (12.0, 80.0):
        run_dir = tmp_path_factory.mktemp("push") / f"forward_{impulse:g}"
        run_push("hyon", Push(impulse, "forward", start=0.5), run_dir, duration=2.0)
        out[impulse] = run_dir
    return out


@pytest.mark.parametrize("impulse", [12.0, 80.0])
def test_push_pis_against_the_simulator_ground_truth(pushes, impulse):
    run_dir = pushes[impulse]
    result = load_result({**find_run_files(run_dir), "robot": run_dir / "robot.yaml"})
    run = result.run
    pis = push_recovery_pis(result)
    assert pis["push_recovered"]["value"] == float(run.condition["success"])
    truth = pd.read_csv(run_dir / "ground_truth.csv", sep=";")
    com = truth[["com_x", "com_y", "com_z"]].to_numpy()
    assert pis["push_com_excursion"]["value"] == pytest.approx(
        push_recovery.com_excursion(truth["time"].to_numpy(), com, 0.5), abs=1e-6)
    if run.condition["success"]:
        expected = push_recovery.recovery_time(
            truth["time"].to_numpy(), np.gradient(com, truth["time"].to_numpy(), axis=0), 0.5, 0.1
        )
        assert pis["push_recovery_time"]["value"] == pytest.approx(expected, abs=0.03)
    else:
        assert np.isnan(pis["push_recovery_time"]["value"])


def test_table_push_interaction_against_the_simulator(tmp_path):
    """A simulated table push (40 N per hand, Abi-Farraj controller): balance kept, and the held
    force from condition.yaml within 10 % of the hands' measured contact force held for 1 s.
    """
    from simulation.scenarios.heavy_interaction import run_interaction

    run_dir = tmp_path / "push_40N"
    # full force from condition.yaml load_time (load start 0.5 s + 1 s ramp), then held 1.2 s
    run_interaction("push", 40.0, run_dir, duration=2.7)
    result = load_result({**find_run_files(run_dir), "robot": run_dir / "robot.yaml"})
    pis = interaction_pis(result)
    assert pis["interaction_balance_kept"]["value"] == float(result.run.condition["success"]) == 1.0
    truth = pd.read_csv(run_dir / "ground_truth.csv", sep=";")
    hands = sum(truth[[f"{side}hand_f{axis}" for axis in "xyz"]].to_numpy() for side in "lr")
    t = truth["time"].to_numpy()
    measured = interaction.max_sustained_force(
        t, np.linalg.norm(hands, axis=1), np.ones(len(t), dtype=bool)
    )
    assert pis["interaction_max_sustained_force"]["value"] == 80.0
    assert measured == pytest.approx(80.0, rel=0.1)

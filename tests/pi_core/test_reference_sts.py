"""Against the original EUROBENCH tool's per-frame outputs on the real REEM-C sit-to-stand trials.

Agreement to numerical precision where the original is right (CoM, |CoM velocity|, angular
momentum, ZMP in reference mode); the FPE to the reference solver's tolerance; and where it is
not right (REFERENCE.md §3), the defect is reproduced from our quantities to show it is the only
difference: capture point (defect 9), double-support CoP (defect 1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.data import REEMC_ROBOT_YAML, STS_EXPERIMENT, STS_REFERENCE, STS_TRIALS
from helpers.trials import write_robot

from pi_algorithms.ingest.csv_reader import read_table
from pi_algorithms.model import RobotModel
from pi_algorithms.pipeline import compute_run

#: RBDL's FPE: 15 bisection steps from [0, π/2] around π/4 -> final step π/8 · 2^-14 rad
RBDL_FPE_STEP = math.pi / 8 * 2.0**-14


@pytest.fixture(scope="module")
def robot():
    return RobotModel.from_config(REEMC_ROBOT_YAML)


@pytest.fixture(scope="module", params=STS_TRIALS)
def trial(request, robot):
    name = request.param
    result = compute_run(robot, STS_EXPERIMENT / name, mode="reference")

    def ref(stem):
        return np.loadtxt(STS_REFERENCE / name / f"{stem}.csv", delimiter=",")

    return result, ref


def _errors(ours, theirs):
    err = np.linalg.norm(
        np.atleast_2d((np.asarray(ours) - np.asarray(theirs)).T).T.reshape(len(ours), -1), axis=1
    )
    return float(np.sqrt(np.mean(err**2))), float(err.max())


def test_same_clock(trial):
    result, ref = trial
    np.testing.assert_allclose(result.metrics["time"], ref("center_of_mass_loc")[:, 0], atol=1e-12)


def test_com_velocity_angular_momentum_to_numerical_precision(trial):
    result, ref = trial
    m = result.metrics
    _, com = _errors(m[["com_x", "com_y", "com_z"]], ref("center_of_mass_loc")[:, 1:])
    _, vel = _errors(m["com_v_norm"], ref("center_of_mass_vel")[:, 1])
    am_ref = ref("center_of_mass_ang")[:, 1:]
    _, am = _errors(m[["am_raw_x", "am_raw_y", "am_raw_z"]], am_ref)
    assert com < 1e-8                       # measured 5.1e-9 / 6.5e-9 m
    assert vel < 1e-7                       # measured 3.6e-8 m/s
    assert am < 2e-7 and am / np.abs(am_ref).max() < 1e-7   # measured 1.0e-7 kg m²/s = 2.6e-8 rel
    # the normalized column is the raw one over m·l² = 77.5 · 0.85853²
    np.testing.assert_allclose(m["am_y"] * 77.5 * 0.85853**2, m["am_raw_y"], rtol=1e-14)


def test_zmp_reference_mode_to_numerical_precision(trial):
    result, ref = trial
    rms, worst = _errors(result.metrics[["zmp_x", "zmp_y"]], ref("zero_moment_point_traj")[:, 1:3])
    assert worst < 2e-8 and rms < 3e-9      # measured max 9.7e-9, RMS 1.6e-9 m


def test_fpe_within_the_reference_solver_tolerance(trial):
    """The original solves φ by 15 bisection steps (±RBDL_FPE_STEP): |Δ| ≤ h Δφ / cos²φ."""
    result, ref = trial
    m = result.metrics
    h = m["com_z"] - m["ground_z"]
    offset = np.hypot(m["fpe_x"] - m["com_x"], m["fpe_y"] - m["com_y"])
    phi = np.arctan2(offset, h)
    bound = h * RBDL_FPE_STEP / np.cos(phi + RBDL_FPE_STEP) ** 2
    err = np.hypot(m["fpe_x"] - ref("foot_placement_estimator_traj")[:, 1],
                   m["fpe_y"] - ref("foot_placement_estimator_traj")[:, 2])
    assert (err <= bound + 1e-9).all()
    assert err.max() < 2e-5                 # measured 9.9e-6 / 1.6e-5 m, RMS 5e-6 m


def test_capture_point_differs_only_by_defect_9(trial):
    """The original uses only the CoM velocity along the FPE direction u:
    ξ = P + (u·ċ) √(h/g) u, u = n × k, n ∝ horizontal part of H_P (RBDL normalizes by
    max(|n|, |J_P · 1e-6 (1,1,1)|)). Rebuilt from our quantities it matches to 2e-8 m.
    """
    result, ref = trial
    fq, m = result.quantities, result.metrics
    ground = m["ground_z"].to_numpy()
    p = np.column_stack([fq.com[:, :2], ground])
    r = fq.com - p
    h_p = fq.ang_mom + np.cross(r, fq.mass * fq.com_vel)
    j_p = fq.inertia_com + fq.mass * (np.einsum("ni,ni->n", r, r)[:, None, None] * np.eye(3)
                                      - np.einsum("ni,nj->nij", r, r))
    small = np.linalg.norm(j_p @ np.full(3, 1e-6), axis=1)
    n = h_p * [1.0, 1.0, 0.0]
    n /= np.maximum(np.linalg.norm(n, axis=1), small)[:, None]
    u = np.cross(n, [0.0, 0.0, 1.0])
    v_u = np.einsum("ni,ni->n", u, fq.com_vel)
    defective = p + (v_u * np.sqrt(r[:, 2] / 9.81))[:, None] * u
    cp_ref = ref("capture_point_traj")
    assert _errors(defective, cp_ref[:, 1:4])[1] < 2e-8
    rms, worst = _errors(m[["cp_x", "cp_y"]], cp_ref[:, 1:3])
    assert rms < 2e-3 and worst < 2e-2      # measured RMS 0.9 / 1.2 mm, max 10 / 15 mm


def test_double_support_cop_differs_by_defect_1(trial, robot):
    """The original's double-support CoP gives both contacts force = left force and moment =
    right *force*, and uses the first foot's y twice. Rebuilt from the raw F/T data and the sole
    points it matches to 1e-9 m when the F/T rows are taken by row index as the original does
    (defect 8); our CoP sums both real wrenches, interpolated on the kinematic clock, instead.
    """
    result, ref = trial
    fq, run = result.quantities, result.run
    sole = {s: fq.foot_position[s] + fq.foot_rotation[s] @ robot.config.sole_pos for s in "lr"}
    f = read_table(run.files["ftl"]).select(["force_x", "force_y", "force_z"])
    m = read_table(run.files["ftr"]).select(["force_x", "force_y", "force_z"])
    x = (-2 * m[:, 1] + f[:, 2] * (sole["l"][:, 0] + sole["r"][:, 0])) / (2 * f[:, 2])
    y = (2 * m[:, 0] + 2 * f[:, 2] * sole["l"][:, 1]) / (2 * f[:, 2])
    cop_ref = ref("center_of_pressure_traj")
    assert _errors(np.column_stack([x, y, sole["r"][:, 2]]), cop_ref[:, 1:4])[1] < 1e-9


BOS_REFERENCES = (("d_bos_zmp", "zero_moment_point_dist"), ("d_bos_cp", "capture_point_dist"),
                  ("d_bos_fpe", "foot_placement_estimator_dist"))


@pytest.mark.parametrize("name", STS_TRIALS)
def test_bos_distances_with_full_soles_are_far_off(tmp_path, name):
    """With the full 21 x 14 cm soles the distances differ by up to 4.6 cm (RMS 2.2-2.4 cm):
    the original measured against the smaller usable base of support.
    """
    robot = RobotModel.from_config(write_robot(tmp_path, bos_polygon_l=None, bos_polygon_r=None))
    result = compute_run(robot, STS_EXPERIMENT / name, mode="reference")
    for ours, stem in BOS_REFERENCES:
        theirs = np.loadtxt(STS_REFERENCE / name / f"{stem}.csv", delimiter=",")[:, 1]
        rms, worst = _errors(result.metrics[ours], theirs)
        assert 0.015 < rms < 0.025 and 0.04 < worst < 0.047, (ours, rms, worst)


@pytest.mark.parametrize("name", STS_TRIALS)
def test_bos_distances_with_the_usable_polygon(name):
    """With the usable polygon of the sample robot.yaml (15.5 x 10.6 cm, the paper's; heel -8.0 cm,
    toe +7.5 cm from the ankle axis, fitted to the reference distances), ZMP and FPE distances:
    RMS < 0.1 mm, max < 0.4 mm; the rest is the
    polygon placement (its lateral edge is determined to a few mm only) and the original's
    projection in the first foot's frame (defect 6). CP distances differ as the CP does (defect 9).
    """
    robot = RobotModel.from_config(REEMC_ROBOT_YAML)
    assert robot.config.bos_polygon_l is not None and robot.config.bos_polygon_r is not None
    result = compute_run(robot, STS_EXPERIMENT / name, mode="reference")
    bounds = {"d_bos_zmp": (1e-4, 4e-4), "d_bos_fpe": (1e-4, 4e-4), "d_bos_cp": (1.5e-3, 2e-2)}
    for ours, stem in BOS_REFERENCES:
        theirs = np.loadtxt(STS_REFERENCE / name / f"{stem}.csv", delimiter=",")[:, 1]
        rms, worst = _errors(result.metrics[ours], theirs)
        assert rms < bounds[ours][0] and worst < bounds[ours][1], (ours, rms, worst)
    zmp_ref = np.loadtxt(STS_REFERENCE / name / "zero_moment_point_dist.csv", delimiter=",")[:, 1]
    assert np.array_equal(result.metrics["d_bos_zmp"] > 0, zmp_ref > 0)   # same frames inside

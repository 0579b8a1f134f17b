"""The Pinocchio pass: analytic rigid body, static pose, agreement with an independent algorithm."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml
from helpers.data import REEMC_ROBOT_YAML, STS_EXPERIMENT, STS_TRIALS
from helpers.trials import base_trajectory

from pi_algorithms.dynamics import compute_frame_quantities
from pi_algorithms.dynamics.frame_quantities import BLOCK
from pi_algorithms.ingest import read_run
from pi_algorithms.ingest.base_motion import base_rotation, base_velocity_acceleration
from pi_algorithms.model import RobotModel
from pi_algorithms.pipeline import compute_run

MASS = 2.0
COM_LOCAL = np.array([0.1, -0.05, 0.2])
INERTIA = np.array([[0.3, 0.01, -0.02], [0.01, 0.2, 0.03], [-0.02, 0.03, 0.1]])
BASE = ["tx", "ty", "tz", "rz", "ry", "rx"]

URDF = f"""<robot name="brick">
  <link name="body">
    <inertial>
      <origin xyz="{' '.join(map(str, COM_LOCAL))}" rpy="0 0 0"/>
      <mass value="{MASS}"/>
      <inertia ixx="0.3" ixy="0.01" ixz="-0.02" iyy="0.2" iyz="0.03" izz="0.1"/>
    </inertial>
  </link>
</robot>
"""


def _brick(tmp_path: Path, t: np.ndarray) -> tuple[RobotModel, Path]:
    (tmp_path / "brick.urdf").write_text(URDF)
    sole = [[-0.1, -0.05, 0.0], [0.1, -0.05, 0.0], [0.1, 0.05, 0.0], [-0.1, 0.05, 0.0]]
    doc = {
        "robotmodel": "brick.urdf",
        "base_link": BASE,
        "leg_length": 0.5,
        "mass": MASS,
        "gravity": [0, 0, -9.81],
        "foot_l": "body",
        "foot_r": "body",
        "sole_shape_l": [list(p) for p in sole],
        "sole_shape_r": [list(p) for p in sole],
        "sole_pos": [0, 0, 0],
    }
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(doc))
    run = tmp_path / "run"
    run.mkdir()
    for name, values in zip(("pos", "vel", "acc"), base_trajectory(t), strict=True):
        rows = "\n".join(
            ";".join(f"{x:.17g}" for x in (ti, *row)) for ti, row in zip(t, values, strict=True)
        )
        (run / f"{name}.csv").write_text(";".join(["time", *BASE]) + "\n" + rows + "\n")
    return RobotModel.from_config(tmp_path / "robot.yaml"), run


def test_rigid_body_with_known_motion(tmp_path):
    """C = p + R c_b, ċ = R (v + ω × c_b), c̈ = R (a + ω × v + ω̇ × c_b + ω × (ω × c_b)),
    L = R I ω, L̇ = R (I ω̇ + ω × I ω) for one rigid body with the base motion of the CSVs.
    """
    t = np.linspace(0.0, 3.0, 31)
    robot, run_dir = _brick(tmp_path, t)
    fq = compute_frame_quantities(robot, read_run(run_dir, robot), "reference")
    pos, vel, acc = base_trajectory(t)
    rot = base_rotation(pos[:, 3:], "zyx")
    twist, accel = base_velocity_acceleration(pos, vel, acc, "zyx")
    v, w, a, dw = twist[:, :3], twist[:, 3:], accel[:, :3], accel[:, 3:]
    c = np.broadcast_to(COM_LOCAL, v.shape)
    world = lambda x: np.einsum("nij,nj->ni", rot, x)  # noqa: E731
    np.testing.assert_allclose(fq.com, pos[:, :3] + world(c), atol=1e-12)
    np.testing.assert_allclose(fq.com_vel, world(v + np.cross(w, c)), atol=1e-12)
    com_acc = a + np.cross(w, v) + np.cross(dw, c) + np.cross(w, np.cross(w, c))
    np.testing.assert_allclose(fq.com_acc, world(com_acc), atol=1e-11)
    iw = w @ INERTIA.T
    np.testing.assert_allclose(fq.ang_mom, world(iw), atol=1e-12)
    np.testing.assert_allclose(fq.ang_mom_rate, world(dw @ INERTIA.T + np.cross(w, iw)), atol=1e-11)
    np.testing.assert_allclose(fq.inertia_com, rot @ INERTIA @ rot.transpose(0, 2, 1), atol=1e-12)
    assert fq.mass == MASS


@pytest.fixture(scope="module")
def reemc_run():
    robot = RobotModel.from_config(REEMC_ROBOT_YAML)
    return robot, read_run(STS_EXPERIMENT / "498_125", robot)


def _dccrba_quantities(robot: RobotModel, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> dict:
    """Per frame, what ``pin.dccrba`` (another algorithm: the centroidal map A_g, its derivative
    and the composite inertia Ig) gives: CoM, h_g = A_g v, ḣ_g = A_g a + Ȧ_g v, Ig's rotational
    inertia about the CoM, and the right foot's placement.
    """
    model, data = robot.model, robot.model.createData()
    out = {key: [] for key in ("com", "momentum", "rate", "inertia", "foot_rotation",
                               "foot_position")}
    for qi, vi, ai in zip(q, v, a, strict=True):
        pin.dccrba(model, data, qi, vi)
        out["com"].append(data.com[0].copy())
        out["momentum"].append(data.Ag @ vi)
        out["rate"].append(data.Ag @ ai + data.dAg @ vi)
        out["inertia"].append(data.Ig.inertia)
        pin.updateFramePlacements(model, data)
        foot = data.oMf[robot.foot_frames["r"]]
        out["foot_rotation"].append(foot.rotation.copy())
        out["foot_position"].append(foot.translation.copy())
    return {key: np.array(values) for key, values in out.items()}


def _assert_matches_dccrba(robot: RobotModel, run, fq) -> None:
    expected = _dccrba_quantities(robot, run.q, run.v, run.a)
    mass = robot.model_mass
    np.testing.assert_allclose(fq.com, expected["com"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(fq.com_vel * mass, expected["momentum"][:, :3], rtol=0, atol=1e-10)
    np.testing.assert_allclose(fq.ang_mom, expected["momentum"][:, 3:], rtol=0, atol=1e-10)
    np.testing.assert_allclose(fq.com_acc * mass, expected["rate"][:, :3], rtol=0, atol=1e-10)
    np.testing.assert_allclose(fq.ang_mom_rate, expected["rate"][:, 3:], rtol=0, atol=1e-10)
    np.testing.assert_allclose(fq.inertia_com, expected["inertia"], rtol=0, atol=1e-10)
    np.testing.assert_allclose(fq.foot_rotation["r"], expected["foot_rotation"], rtol=0,
                               atol=1e-14)
    np.testing.assert_allclose(fq.foot_position["r"], expected["foot_position"], rtol=0,
                               atol=1e-14)


@pytest.mark.parametrize("trial", STS_TRIALS)
def test_matches_dccrba_on_the_real_trials(trial):
    """The pass (computeCentroidalMomentumTimeVariation + the composite inertia summed over the
    bodies in numpy) = dccrba's A_g v, A_g a + Ȧ_g v and Ig on every frame of a real trial.
    """
    robot = RobotModel.from_config(REEMC_ROBOT_YAML)
    run = read_run(STS_EXPERIMENT / trial, robot)
    _assert_matches_dccrba(robot, run, compute_frame_quantities(robot, run, "reference"))


def test_matches_dccrba_on_random_states(reemc_run):
    """The same on random configurations (base anywhere within 5 m of the origin, any
    orientation; joints within their limits), velocities and accelerations, over more frames
    than one block.
    """
    robot, run = reemc_run
    model = robot.model
    n = BLOCK + 37
    rng = np.random.default_rng(12)
    np.random.seed(12)  # pin.randomConfiguration draws from numpy's global generator
    low, high = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    low[:3], high[:3] = -5.0, 5.0
    q = np.array([pin.randomConfiguration(model, low, high) for _ in range(n)])
    v, a = rng.normal(0.0, 2.0, (2, n, model.nv))
    random_run = dataclasses.replace(run, time=np.arange(n) * 0.01, q=q, v=v, a=a, tau=None,
                                     wrench_l=None, wrench_r=None, chair_force=None)
    _assert_matches_dccrba(robot, random_run,
                           compute_frame_quantities(robot, random_run, "reference"))


def test_static_pose_zmp_is_com_ground_projection(reemc_run):
    """At rest the ZMP (physical mode, plane through the soles) is the CoM's vertical projection."""
    robot, run = reemc_run
    run.v[:] = 0.0
    run.a[:] = 0.0
    still = compute_run(robot, run)
    table = still.metrics
    np.testing.assert_allclose(table[["zmp_x", "zmp_y"]], table[["com_x", "com_y"]], atol=1e-12)
    np.testing.assert_allclose(table["zmp_z"], table["ground_z"], atol=1e-15)
    np.testing.assert_allclose(table[["cp_x", "cp_y"]], table[["com_x", "com_y"]], atol=1e-12)
    np.testing.assert_allclose(table[["fpe_x", "fpe_y"]], table[["com_x", "com_y"]], atol=1e-12)


def test_zero_base_acceleration_is_derived_in_physical_mode_only(reemc_run):
    robot, run = reemc_run
    run = read_run(STS_EXPERIMENT / "498_125", robot)
    given = run.a[:, :6].copy()
    run.a[:, :6] = 0.0
    run.base_acc_all_zero = True
    physical = compute_frame_quantities(robot, run, "physical")
    reference = compute_frame_quantities(robot, run, "reference")
    assert physical.base_acc_differentiated and not reference.base_acc_differentiated
    derived = np.gradient(run.v[:, :6], run.time, axis=0)
    # the central difference of the recorded base velocity tracks the recorded base acceleration
    assert np.median(np.abs(derived - given)) < 0.1 * np.median(np.abs(given))
    assert np.abs(physical.com_acc - reference.com_acc).max() > 0.01


def test_free_fall_gives_nan_and_flags_not_a_crash(tmp_path):
    """A brick in free fall: no contact force, so ZMP (and, without F/T, CoP) are undefined; turned
    upside down, its CoM is below its sole (the ground), so the CP and FPE are undefined too.
    """
    t = np.linspace(0.0, 0.5, 11)
    robot, run_dir = _brick(tmp_path, t)
    run = read_run(run_dir, robot)
    run.q[:, :3] = [0.0, 0.0, 0.3]
    run.q[:, 2] -= 0.5 * 9.81 * t**2
    run.q[:, 3:7] = [0.0, 0.0, 0.0, 1.0]
    run.v[:] = 0.0
    run.v[:, 2] = -9.81 * t
    run.a[:] = 0.0
    run.a[:, 2] = -9.81
    table = compute_run(robot, run).metrics
    assert table["undefined_zmp"].all() and table["zmp_x"].isna().all()
    assert table["undefined_cop"].all() and table["d_bos_cop"].isna().all()
    assert (table["com_z"] > table["ground_z"]).all()
    assert table[["cp_x", "fpe_x", "d_bos_cp"]].notna().all().all()
    assert not table[["undefined_cp", "undefined_fpe"]].any().any()
    run.q[:, 3:7] = [1.0, 0.0, 0.0, 0.0]         # 180° about x: CoM 0.2 m below the sole
    table = compute_run(robot, run).metrics
    assert (table["com_z"] < table["ground_z"]).all()
    assert table[["undefined_cp", "undefined_fpe"]].all().all() and table["fpe_y"].isna().all()


def test_double_support_cop_from_sensor_frames(reemc_run):
    """Synthetic F/T wrenches in the sole frames: each foot's CoP is where its sensor says, and the
    combined CoP is a point of the ground plane about which the total contact wrench has no
    horizontal moment (computed here from the per-foot wrenches, independently).
    """
    robot, run = reemc_run
    run = read_run(STS_EXPERIMENT / "498_125", robot)
    n = run.n_frames
    # CoP (0.02, 0.0133) in sole frame
    run.wrench_l = np.tile([5.0, -3.0, 300.0, 4.0, -6.0, 0.5], (n, 1))
    run.wrench_r = np.tile([-2.0, 1.0, 150.0, -3.0, 1.5, -0.2], (n, 1))  # CoP (-0.01, -0.02)
    result = compute_run(robot, run)
    fq, m = result.quantities, result.metrics
    total_f, total_m, = np.zeros((n, 3)), np.zeros((n, 3))
    for side, wrench in (("l", run.wrench_l), ("r", run.wrench_r)):
        rot, origin = fq.wrench_rotation[side], fq.wrench_position[side]
        local = np.array([-wrench[0, 4] / wrench[0, 2], wrench[0, 3] / wrench[0, 2], 0.0])
        np.testing.assert_allclose(m[[f"cop_{side}_x", f"cop_{side}_y"]],
                                   (origin + rot @ local)[:, :2], atol=1e-12)
        force = rot @ wrench[0, :3]
        total_f += force
        total_m += rot @ wrench[0, 3:] + np.cross(origin, force)
    cop = np.column_stack([m["cop_x"], m["cop_y"], m["ground_z"]])
    moment_at_cop = total_m - np.cross(cop, total_f)
    assert np.abs(moment_at_cop[:, :2]).max() < 1e-10
    # it lies between the feet, 2:1 towards the left one
    left, right = fq.wrench_position["l"][:, 1], fq.wrench_position["r"][:, 1]
    np.testing.assert_allclose(m["cop_y"], (2 * left + right) / 3, atol=0.01)

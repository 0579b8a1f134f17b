"""MuJoCo scene vs Pinocchio: mass, CoM, state maps, soles, contacts, dataset round trip."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest
import yaml
from helpers.data import REEMC_ROBOT_YAML

from pi_algorithms.errors import InputError
from pi_algorithms.ingest import read_run
from pi_algorithms.ingest.base_motion import base_configuration, base_velocity_acceleration
from pi_algorithms.metrics import cop_in_sensor_frame
from simulation.contact_sums import moment_sum
from simulation.controllers.joint_pd import JointPD, Support
from simulation.dataset_writer import CSV_FORMAT, RunRecorder, _write_csv, euler_coordinates
from simulation.scenarios.push_recovery import standing_configuration
from simulation.scene import BoxObject, Chair, Scene, SceneOptions, sole_box


@pytest.fixture(scope="module")
def scene():
    return Scene(REEMC_ROBOT_YAML)


def pin_com(scene: Scene, q: np.ndarray) -> np.ndarray:
    """CoM (m, world) from Pinocchio for a Pinocchio configuration of the scene's robot."""
    return pin.centerOfMass(scene.pin_model, scene.pin_data, np.asarray(q, dtype=float))


def random_state(scene, rng):
    q = pin.randomConfiguration(scene.pin_model, -np.ones(scene.pin_model.nq),
                                np.ones(scene.pin_model.nq))
    q[3:7] = pin.Quaternion(pin.SE3.Random().rotation).coeffs()
    v = rng.normal(size=scene.pin_model.nv)
    return q, v


def test_mass_and_com_agree_for_random_configurations(scene):
    rng = np.random.default_rng(1)
    assert scene.robot_mass == pytest.approx(pin.computeTotalMass(scene.pin_model), abs=1e-9)
    assert scene.robot_mass == pytest.approx(77.6, abs=1e-3)
    for _ in range(20):
        q, _ = random_state(scene, rng)
        scene.set_state(q)
        np.testing.assert_allclose(scene.mujoco_com(), pin_com(scene, q), atol=1e-9)


def test_joint_maps_and_actuators_follow_names(scene):
    m = scene.model
    assert scene.joint_names[0] == "leg_left_1_joint" and len(scene.joint_names) == 30
    for k, name in enumerate(scene.joint_names):
        assert m.joint(m.actuator_trnid[k, 0]).name == name
        assert m.actuator_forcerange[k, 1] == pytest.approx(scene.effort_limit[k])
    knee = scene.joint_names.index("leg_left_4_joint")
    assert scene.effort_limit[knee] == pytest.approx(138.3)


def test_state_round_trip_and_velocity_frames(scene):
    """Pinocchio v maps to MuJoCo qvel such that body velocities agree (independent check)."""
    rng = np.random.default_rng(2)
    q, v = random_state(scene, rng)
    qpos, qvel = scene.pinocchio_to_mujoco(q, v)
    q2, v2, _ = scene.state_to_pinocchio(qpos, qvel)
    assert pin.isSameConfiguration(scene.pin_model, q, q2, 1e-12)
    np.testing.assert_allclose(v2, v, atol=1e-12)
    scene.set_state(q, v)
    _, v3 = scene.robot_state()
    np.testing.assert_allclose(v3, v, atol=1e-12)
    foot = scene.robot.foot_frames["l"]
    pin.forwardKinematics(scene.pin_model, scene.pin_data, q, v)
    expected = pin.getFrameVelocity(scene.pin_model, scene.pin_data, foot, pin.LOCAL)
    got = np.zeros(6)  # [angular, linear] in the body frame
    mujoco.mj_objectVelocity(scene.model, scene.data, mujoco.mjtObj.mjOBJ_XBODY,
                             scene.foot_body[0], got, 1)
    np.testing.assert_allclose(got[3:], expected.linear, atol=1e-9)
    np.testing.assert_allclose(got[:3], expected.angular, atol=1e-9)


def test_acceleration_map_against_pinocchio_forward_dynamics():
    """In the air, without rotor inertia: MuJoCo qacc mapped to Pinocchio = ABA(q, v, tau)."""
    scene = Scene(REEMC_ROBOT_YAML, options=SceneOptions(armature=0.0, damping=0.0))
    scene.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT  # random poses self-collide
    rng = np.random.default_rng(3)
    q, v = random_state(scene, rng)
    q[2] = 5.0  # far above the floor
    scene.set_state(q, v)
    # clipped: wrists 3-6.6 N m
    tau = scene.apply_torques(rng.uniform(-20, 20, len(scene.joint_names)))
    mujoco.mj_forward(scene.model, scene.data)
    assert scene.data.nefc == 0
    _, _, a = scene.state_to_pinocchio(scene.data.qpos, scene.data.qvel, scene.data.qacc)
    expected = pin.aba(scene.pin_model, scene.pin_data, q, v, np.concatenate([np.zeros(6), tau]))
    np.testing.assert_allclose(a, expected, atol=1e-6 * np.abs(expected).max())


def test_servo_actuators_apply_the_clipped_pd_law():
    """With servo gains the actuator force is clip(ctrl − kp q − kd q̇, ±effort limit) on each
    joint (some saturated), and zero gains give plain torque motors again.
    """
    scene = Scene(REEMC_ROBOT_YAML)
    rng = np.random.default_rng(5)
    q, v = random_state(scene, rng)
    scene.set_state(q, v)
    n = len(scene.joint_names)
    kp, kd, ctrl = rng.uniform(0, 800, n), rng.uniform(0, 20, n), rng.uniform(-60, 60, n)
    scene.set_servo(kp, kd)
    scene.apply_torques(ctrl)
    mujoco.mj_forward(scene.model, scene.data)
    expected = np.clip(ctrl - kp * q[7:] - kd * v[6:], -scene.effort_limit, scene.effort_limit)
    assert (np.abs(expected) == scene.effort_limit).any()
    np.testing.assert_allclose(scene.data.actuator_force, expected, atol=1e-9)
    scene.set_servo(0.0, 0.0)
    mujoco.mj_forward(scene.model, scene.data)
    np.testing.assert_allclose(scene.data.actuator_force,
                               np.clip(ctrl, -scene.effort_limit, scene.effort_limit))


def test_sole_boxes_bottom_face_is_the_robot_yaml_polygon(scene):
    q = pin.neutral(scene.pin_model)
    scene.set_state(q)
    cfg = scene.config
    for k, (side, polygon) in enumerate((("left", cfg.sole_shape_l), ("right", cfg.sole_shape_r))):
        geom = scene.model.geom(f"{side}_sole")
        pos, rot = scene.data.geom_xpos[geom.id], scene.data.geom_xmat[geom.id].reshape(3, 3)
        half = geom.size  # box z = outward sole normal: the bottom face is at +half z
        corners = np.array([pos + rot @ (half * [sx, sy, 1]) for sx in (-1, 1) for sy in (-1, 1)])
        body = scene.foot_body[k]
        world = scene.data.xpos[body] + polygon @ scene.data.xmat[body].reshape(3, 3).T
        for point in world:
            assert np.min(np.linalg.norm(corners - point, axis=1)) < 1e-9


def test_sole_box_spans_the_polygon_and_lies_inside_the_foot():
    square = np.array([[0.1, 0, 0], [0.1, 0, 0.2], [0.1, 0.1, 0.2], [0.1, 0.1, 0]])
    centre, half, quat = sole_box(square, thickness=0.02)
    np.testing.assert_allclose(sorted(half), [0.01, 0.05, 0.1], atol=1e-12)
    np.testing.assert_allclose(centre, [0.09, 0.05, 0.1], atol=1e-12)  # inward of x = 0.1


def test_bad_robot_file_names_the_key(tmp_path):
    doc = yaml.safe_load(REEMC_ROBOT_YAML.read_text())
    doc["foot_l"] = "no_such_joint"
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(doc))
    (tmp_path / doc["robotmodel"]).write_text(
        (REEMC_ROBOT_YAML.parent / doc["robotmodel"]).read_text()
    )
    with pytest.raises(InputError) as err:
        Scene(tmp_path / "robot.yaml")
    assert err.value.key == "foot_l"


def stand(scene: Scene, seconds: float, recorder: RunRecorder | None = None, every: int = 5):
    """Hold the standing posture with PD + stance gravity compensation."""
    q0 = pin.neutral(scene.pin_model)
    for name, value in (("3", -0.3), ("4", 0.6), ("5", -0.3)):
        for side in ("left", "right"):
            q0[7 + scene.joint_names.index(f"leg_{side}_{name}_joint")] = value
    pin.framesForwardKinematics(scene.pin_model, scene.pin_data, q0)
    sole = scene.pin_data.oMf[scene.robot.wrench_frames["l"]]
    q0[2] -= sole.translation[2] - 0.0002
    scene.set_state(q0)
    pd = JointPD(scene, supports=tuple(Support(scene.robot.wrench_frames[s]) for s in "lr"))
    for step in range(round(seconds / scene.model.opt.timestep)):
        scene.control_step(lambda: pd.control(q0[7:]))
        if recorder is not None and step % every == 0:
            recorder.record(scene.frame(), step=step)
    return scene.frame()


def test_standing_contacts_carry_the_weight_under_the_com():
    scene = Scene(REEMC_ROBOT_YAML, chair=Chair(0.3, -0.5))
    frame = stand(scene, 1.0)
    c = frame.contacts
    weight = scene.robot_mass * 9.81
    assert c.floor_force[2] == pytest.approx(weight, rel=5e-3)
    np.testing.assert_allclose(c.cop, frame.com[:2], atol=3e-3)  # quasi-static
    np.testing.assert_allclose(c.foot_wrench[:, :3].sum(axis=0), c.floor_force, atol=1e-9)
    assert np.all(c.chair_force == 0)
    # the F/T readings, read back as the PI core does (sensor frame, height 0), give the same CoP
    rot = scene.data.site_xmat[scene.sensor_site].reshape(2, 3, 3)
    local = cop_in_sensor_frame(c.sensor_wrench, 0.0)
    feet = scene.data.site_xpos[scene.sensor_site] + np.einsum(
        "kij,kj->ki", rot, np.column_stack([local, np.zeros(2)]))
    fz = c.sensor_wrench[:, 2]
    np.testing.assert_allclose((feet[:, :2] * fz[:, None]).sum(0) / fz.sum(), c.cop, atol=1e-3)


def test_contact_sums_of_many_frames_equal_each_frames_own():
    """The recorder's sums over all frames at once (one scatter per sum) equal each frame's
    sums alone, with a table in reach of the hands: forces, moments, counts, mean points, slip.
    """
    scene = Scene(REEMC_ROBOT_YAML, objects=(BoxObject("table", (0.55, 0.0, 0.816),
                                                      (0.3, 0.6, 0.05)),))
    q0 = standing_configuration(scene.robot)
    rng = np.random.default_rng(2)
    raws = []
    for _ in range(12):
        q = q0.copy()
        q[7:] += rng.normal(0.0, 0.3, len(q) - 7)
        q[0] += rng.uniform(0.0, 0.2)
        q[2] -= rng.uniform(0.0, 0.01)
        scene.set_state(q, rng.normal(0.0, 0.5, scene.pin_model.nv))
        raws.append(scene.raw_contacts())
    together = scene.contact_arrays(raws)
    assert (together["hand_object"][:, :, 2] != 0).any() and (together["foot_slip"] > 0).any()
    for k, raw in enumerate(raws):
        alone = scene.contact_arrays([raw])
        for name, values in alone.items():
            np.testing.assert_allclose(together[name][k], values[0], atol=1e-12, err_msg=name)


def test_moment_sum_is_the_sum_of_cross_products():
    """contact_sums.moment_sum (Abi-Farraj's hand moments) against the cross products by hand,
    for a known case and random arms and forces.
    """
    arms = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    forces = np.array([[0.0, 3.0, 0.0], [0.0, 0.0, 5.0]])  # x × 3y = 3z, 2y × 5z = 10x
    np.testing.assert_array_equal(moment_sum(arms, forces), [10.0, 0.0, 3.0])
    rng = np.random.default_rng(7)
    arms, forces = rng.normal(size=(2, 5, 3))
    np.testing.assert_allclose(moment_sum(arms, forces), np.cross(arms, forces).sum(axis=0),
                               atol=1e-12)


def test_csv_tables_are_the_text_numpy_savetxt_writes(tmp_path):
    """The writer's one-operation formatting against np.savetxt (independent): the same bytes,
    values from 1e-12 to 1e8 with nan, inf and -0.
    """
    rng = np.random.default_rng(8)
    values = rng.normal(size=(30, 7)) * 10.0 ** rng.integers(-12, 8, size=(30, 7))
    values[1, 2], values[3, 4], values[5, 6] = np.nan, np.inf, -0.0
    time = np.arange(30) * 0.01
    columns = ["time"] + [f"c{k}" for k in range(7)]
    _write_csv(tmp_path / "ours.csv", columns, time, values)
    np.savetxt(tmp_path / "numpy.csv", np.column_stack([time, values]),
               fmt=["%.6f"] + [CSV_FORMAT] * 7, delimiter=";", header=";".join(columns),
               comments="")
    assert (tmp_path / "ours.csv").read_bytes() == (tmp_path / "numpy.csv").read_bytes()


def test_euler_coordinates_invert_the_core_conversion():
    rng = np.random.default_rng(4)
    n = 50
    base = np.column_stack([rng.normal(size=(n, 3)), rng.uniform(-1.2, 1.2, (n, 3))])
    vel, acc = rng.normal(size=(n, 6)), rng.normal(size=(n, 6))
    q = base_configuration(base, "zyx")
    v, a = base_velocity_acceleration(base, vel, acc, "zyx")
    pos2, vel2, acc2 = euler_coordinates(q, v, a, "zyx")
    np.testing.assert_allclose(pos2, base, atol=1e-12)
    np.testing.assert_allclose(vel2, vel, atol=1e-10)
    np.testing.assert_allclose(acc2, acc, atol=1e-9)


def test_euler_rates_by_finite_differences():
    """Independent truth: θ(t) quadratic; ω, ω̇ from finite differences of R(t)."""
    t, h = 0.3, 1e-4

    def theta(s):
        return (
            np.array([0.3, -0.4, 0.2])
            + np.array([0.5, 0.7, -0.9]) * s
            + np.array([0.2, -0.3, 0.4]) * s**2
        )

    def p(s):
        return (
            np.array([0.1, 0.2, 0.8])
            + np.array([0.3, -0.2, 0.1]) * s
            + np.array([1.0, 0.5, -0.7]) * s**2
        )

    def rot(s):  # Rz Ry Rx
        return pin.rpy.rpyToMatrix(*theta(s)[::-1])

    def omega(s):
        dr = (rot(s + h) - rot(s - h)) / (2 * h)
        return pin.unSkew(rot(s).T @ dr)

    w, dw = omega(t), (omega(t + h) - omega(t - h)) / (2 * h)
    dp, ddp = (p(t + h) - p(t - h)) / (2 * h), (p(t + h) - 2 * p(t) + p(t - h)) / h**2
    r = rot(t)
    v_lin = r.T @ dp
    q = np.concatenate([p(t), pin.Quaternion(r).coeffs()])[None]
    v = np.concatenate([v_lin, w])[None]
    a = np.concatenate([r.T @ ddp - np.cross(w, v_lin), dw])[None]
    pos, vel, acc = euler_coordinates(q, v, a)
    np.testing.assert_allclose(pos[0, 3:], theta(t), atol=1e-12)
    np.testing.assert_allclose(
        vel[0, 3:], [0.5 + 0.4 * t, 0.7 - 0.6 * t, -0.9 + 0.8 * t], atol=1e-6
    )
    np.testing.assert_allclose(acc[0, 3:], [0.4, -0.6, 0.8], atol=1e-4)
    np.testing.assert_allclose(vel[0, :3], dp, atol=1e-9)
    np.testing.assert_allclose(acc[0, :3], ddp, atol=1e-4)


def test_written_run_reads_back_with_the_core_reader(tmp_path):
    scene = Scene(REEMC_ROBOT_YAML, chair=Chair(0.3, -0.5))
    recorder = RunRecorder(scene)
    stand(scene, 0.3, recorder)
    run_dir = recorder.write(tmp_path / "run", {"success": True, "level": np.int64(3)})
    arrays = recorder.arrays()
    run = read_run(run_dir, scene.robot)
    assert run.n_frames == len(recorder) == 30
    np.testing.assert_allclose(run.q[:, 7:], arrays["q"][:, 7:], atol=5e-6)
    np.testing.assert_allclose(run.v, arrays["v"], atol=1e-5 * max(1, np.abs(arrays["v"]).max()))
    np.testing.assert_allclose(run.a, arrays["a"], atol=1e-5 * max(1, np.abs(arrays["a"]).max()))
    np.testing.assert_allclose(run.wrench_l, arrays["sensor_wrench"][:, 0], rtol=1e-5, atol=1e-4)
    np.testing.assert_allclose(run.tau, arrays["tau"], rtol=1e-5, atol=1e-4)
    assert run.condition == {"success": True, "level": 3}
    np.testing.assert_allclose(run.chair_force, 0.0)
    assert (run_dir / "robot.yaml").is_file() and (run_dir / "reemc_identified.urdf").is_file()
    header = (run_dir / "ground_truth.csv").read_text().splitlines()[0].split(";")
    assert header[:3] == ["time", "cop_x", "cop_y"] and header[-1] == "step"
    assert "lhand_fx" not in header

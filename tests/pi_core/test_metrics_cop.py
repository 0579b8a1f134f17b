"""CoP from foot F/T sensors against hand computations from known point loads on the soles;
joint torque usage.
"""

import numpy as np
from scipy.spatial.transform import Rotation

from pi_algorithms.metrics import (
    cop_in_sensor_frame,
    cop_of_wrenches,
    torque_usage,
    wrench_to_world,
)

UP = np.array([0.0, 0.0, 1.0])


def sensor_wrench(points, loads):
    """Wrench [f, τ about the origin] of point loads (K, 3) at points (K, 3), same frame."""
    return np.concatenate([loads.sum(axis=0), np.cross(points, loads).sum(axis=0)])


def test_single_foot_cop_is_load_weighted_mean_of_the_sole_points():
    d = 0.045
    rng = np.random.default_rng(3)
    points = np.column_stack(
        [rng.uniform(-0.1, 0.12, 5), rng.uniform(-0.06, 0.06, 5), np.full(5, -d)]
    )
    loads = np.column_stack([rng.normal(0, 10, 5), rng.normal(0, 10, 5), rng.uniform(20, 150, 5)])
    cop = cop_in_sensor_frame(sensor_wrench(points, loads)[None], d)
    expected = loads[:, 2] @ points[:, :2] / loads[:, 2].sum()
    np.testing.assert_allclose(cop[0], expected, atol=1e-14)


def test_unloaded_foot_gives_nan():
    wrench = np.array([[1.0, 2.0, 0.0, 0.1, 0.2, 0.0], [1.0, 2.0, -30.0, 0.1, 0.2, 0.0],
                       [0.0, 0.0, 100.0, 1.0, -2.0, 0.0]])
    cop = cop_in_sensor_frame(wrench, 0.0)
    assert np.isnan(cop[:2]).all()
    np.testing.assert_allclose(cop[2], [0.02, 0.01], atol=1e-15)


def test_wrench_to_world_matches_moving_each_load():
    rng = np.random.default_rng(4)
    rot = Rotation.from_euler("zyx", [0.4, -0.2, 0.1]).as_matrix()
    pos = np.array([0.1, -0.2, 0.05])
    points = rng.normal(0, 0.1, (4, 3))
    loads = rng.normal(0, 20, (4, 3))
    local = sensor_wrench(points, loads)
    world = wrench_to_world(local[None], rot[None], pos[None])
    expected = sensor_wrench(points @ rot.T + pos, loads @ rot.T)
    np.testing.assert_allclose(world[0], expected, atol=1e-12)
    # a single rotation/position for all frames broadcasts
    np.testing.assert_allclose(wrench_to_world(np.tile(local, (3, 1)), rot, pos),
                               np.tile(expected, (3, 1)), atol=1e-12)


def test_two_feet_non_coplanar_soles_exact_vs_hand_computation():
    """Left sole flat on the floor, right sole 1 cm up and tilted; loads with shear on both.
    Each sensor sits 4.5 cm above its sole. The CoP on the floor z = 0 of the total contact
    wrench: p_x = Σ(x F_z − z F_x)/ΣF_z, p_y = Σ(y F_z − z F_y)/ΣF_z over all loads.
    """
    rng = np.random.default_rng(5)
    d = 0.045
    feet = [
        (Rotation.identity().as_matrix(), np.array([0.0, 0.1, d])),
        (
            Rotation.from_euler("xyz", [0.05, -0.12, 0.3]).as_matrix(),
            np.array([0.05, -0.1, 0.01 + d]),
        ),
    ]
    frames = 4
    world_wrenches, all_points, all_loads = [], [], []
    for rot, pos in feet:
        local_points = np.stack([rng.uniform(-0.1, 0.12, (frames, 4)),
                                 rng.uniform(-0.06, 0.06, (frames, 4)),
                                 np.full((frames, 4), -d)], axis=-1)
        local_loads = np.stack([rng.normal(0, 15, (frames, 4)), rng.normal(0, 15, (frames, 4)),
                                rng.uniform(10, 200, (frames, 4))], axis=-1)
        local = np.array(
            [sensor_wrench(p, f) for p, f in zip(local_points, local_loads, strict=True)]
        )
        world_wrenches.append(wrench_to_world(local, np.broadcast_to(rot, (frames, 3, 3)),
                                              np.broadcast_to(pos, (frames, 3))))
        all_points.append(local_points @ rot.T + pos)
        all_loads.append(local_loads @ rot.T)
    points = np.concatenate(all_points, axis=1)
    loads = np.concatenate(all_loads, axis=1)
    fz = loads[..., 2].sum(axis=1)
    px = (points[..., 0] * loads[..., 2] - points[..., 2] * loads[..., 0]).sum(axis=1) / fz
    py = (points[..., 1] * loads[..., 2] - points[..., 2] * loads[..., 1]).sum(axis=1) / fz
    cop = cop_of_wrenches(world_wrenches, [0.0, 0.0, 0.0], UP)
    np.testing.assert_allclose(cop[:, 0], px, atol=1e-13)
    np.testing.assert_allclose(cop[:, 1], py, atol=1e-13)
    np.testing.assert_allclose(cop[:, 2], 0.0, atol=1e-15)
    # both feet matter: the result is not the left foot's CoP alone
    left_only = cop_of_wrenches(world_wrenches[:1], [0.0, 0.0, 0.0], UP)
    assert np.abs(left_only[:, 1] - cop[:, 1]).min() > 1e-3


def test_single_foot_world_cop_equals_sensor_frame_cop_when_aligned():
    d = 0.05
    wrench = np.array([[5.0, -3.0, 300.0, 4.0, -6.0, 0.2]])
    local = cop_in_sensor_frame(wrench, d)
    pos = np.array([0.3, 0.1, d])
    world = cop_of_wrenches([wrench_to_world(wrench, np.eye(3), pos)], [0.0, 0.0, 0.0], UP)
    np.testing.assert_allclose(world[0], [local[0, 0] + 0.3, local[0, 1] + 0.1, 0.0], atol=1e-15)


def test_torque_usage_relative_to_limits_nan_for_unlimited():
    tau = np.array([[-21.35, 64.0, 10.0, 3.0], [42.7, -32.0, 0.0, -1.0]])
    limit = np.array([42.7, 64.0, 0.0, np.inf])
    usage = torque_usage(tau, limit)
    np.testing.assert_allclose(usage[:, :2], [[0.5, 1.0], [1.0, 0.5]], atol=1e-15)
    assert np.isnan(usage[:, 2:]).all()

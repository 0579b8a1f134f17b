"""ZMP: analytic cases (static pose, particle systems with known accelerations, tilted planes)."""

import numpy as np
import pytest

from pi_algorithms.metrics import zero_tangential_moment_point, zmp_on_plane

G = np.array([0.0, 0.0, -9.81])
UP = np.array([0.0, 0.0, 1.0])


def particles(rng, frames=50, count=6):
    """Random particle systems: masses (count,), positions/accelerations (frames, count, 3)."""
    mass = rng.uniform(0.5, 10.0, count)
    pos = rng.normal(0.0, 0.3, (frames, count, 3)) + [0.0, 0.0, 0.9]
    acc = rng.normal(0.0, 1.5, (frames, count, 3))
    return mass, pos, acc


def centroidal(mass, pos, acc):
    """CoM, CoM acceleration and L̇ about the CoM of a particle system (independent sums)."""
    total = mass.sum()
    com = np.einsum("k,nkj->nj", mass, pos) / total
    com_acc = np.einsum("k,nkj->nj", mass, acc) / total
    ang_rate = np.einsum("k,nkj->nj", mass, np.cross(pos - com[:, None], acc))
    return total, com, com_acc, ang_rate


def test_static_pose_zmp_is_com_ground_projection():
    com = np.array([[0.03, -0.02, 0.85], [0.1, 0.05, 0.6]])
    zmp = zmp_on_plane(com, np.zeros((2, 3)), np.zeros((2, 3)), 77.6, G, [0.0, 0.0, 0.012], UP)
    np.testing.assert_allclose(zmp, [[0.03, -0.02, 0.012], [0.1, 0.05, 0.012]], atol=1e-15)


def test_static_pose_on_tilted_plane_is_where_the_vertical_meets_the_plane():
    normal = np.array([0.2, -0.1, 1.0])
    point = np.array([0.0, 0.0, 0.01])
    com = np.array([[0.05, 0.02, 0.8]])
    zmp = zmp_on_plane(com, np.zeros((1, 3)), np.zeros((1, 3)), 60.0, G, point, normal)
    # vertical line c + s·k meets the plane where (c + s k − P)·n = 0
    s = -np.dot(com[0] - point, normal) / normal[2]
    np.testing.assert_allclose(zmp[0], com[0] + s * UP, atol=1e-14)


def test_contact_moment_about_zmp_has_no_tangential_component():
    rng = np.random.default_rng(1)
    mass, pos, acc = particles(rng)
    total, com, com_acc, ang_rate = centroidal(mass, pos, acc)
    normal = np.array([0.1, 0.05, 1.0])
    point = np.array([0.02, -0.01, 0.005])
    zmp = zmp_on_plane(com, com_acc, ang_rate, total, G, point, normal)
    # contact wrench summed over the particles (Newton for each particle)
    force = np.einsum("k,nkj->nj", mass, acc - G)
    moment_origin = np.einsum("k,nkj->nj", mass, np.cross(pos, acc - G))
    moment_zmp = moment_origin - np.cross(zmp, force)
    unit = normal / np.linalg.norm(normal)
    tangential = moment_zmp - np.outer(moment_zmp @ unit, unit)
    assert np.abs(tangential).max() < 1e-10 * np.abs(moment_origin).max()
    np.testing.assert_allclose((zmp - point) @ unit, 0.0, atol=1e-12)


def test_horizontal_plane_matches_the_closed_form():
    rng = np.random.default_rng(2)
    mass, pos, acc = particles(rng)
    total, com, com_acc, ang_rate = centroidal(mass, pos, acc)
    z_plane = 0.013
    zmp = zmp_on_plane(com, com_acc, ang_rate, total, G, [0.0, 0.0, z_plane], UP)
    f = total * (com_acc - G)
    zx = com[:, 0] - ((com[:, 2] - z_plane) * f[:, 0] + ang_rate[:, 1]) / f[:, 2]
    zy = com[:, 1] - ((com[:, 2] - z_plane) * f[:, 1] - ang_rate[:, 0]) / f[:, 2]
    np.testing.assert_allclose(zmp[:, 0], zx, atol=1e-12)
    np.testing.assert_allclose(zmp[:, 1], zy, atol=1e-12)
    np.testing.assert_allclose(zmp[:, 2], z_plane, atol=1e-15)


def test_rigid_box_accelerating_forward():
    """A non-rotating rigid body accelerating at a: the resultant passes through the CoM, so the
    ZMP lies h·a/g behind the CoM projection.
    """
    h, a = 0.9, 1.2
    zmp = zmp_on_plane([[0.0, 0.0, h]], [[a, 0.0, 0.0]], [[0.0, 0.0, 0.0]], 50.0, G,
                       [0.0, 0.0, 0.0], UP)
    np.testing.assert_allclose(zmp, [[-h * a / 9.81, 0.0, 0.0]], atol=1e-15)


def test_spinning_up_body_shifts_zmp_by_angular_momentum_rate():
    """Pitching torque L̇_y = I α shifts the ZMP by −L̇_y / (m g) along x."""
    l_dot_y = 7.5
    zmp = zmp_on_plane([[0.0, 0.0, 0.8]], [[0.0, 0.0, 0.0]], [[0.0, l_dot_y, 0.0]], 40.0, G,
                       [0.0, 0.0, 0.0], UP)
    np.testing.assert_allclose(zmp[0, :2], [-l_dot_y / (40.0 * 9.81), 0.0], atol=1e-15)


def test_no_support_force_gives_nan_rows_only_there():
    com = np.array([[0.0, 0.0, 0.8], [0.1, 0.0, 0.8], [0.0, 0.0, 0.8]])
    com_acc = np.array([[0.0, 0.0, 0.0], G, G * 1.5])  # standing, free fall, pulled down
    zmp = zmp_on_plane(com, com_acc, np.zeros((3, 3)), 10.0, G, [0.0, 0.0, 0.0], UP)
    np.testing.assert_allclose(zmp[0], [0.0, 0.0, 0.0], atol=1e-15)
    assert np.isnan(zmp[1:]).all()


def test_per_frame_planes_and_zero_tangential_moment_point():
    force = np.array([[1.0, 2.0, 100.0], [0.0, 0.0, 50.0]])
    points = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.02]])
    # moment about the origin of the force applied at (0.1, -0.05, points_z)
    app = np.array([[0.1, -0.05, 0.0], [0.3, 0.2, 0.02]])
    moment = np.cross(app, force)
    p = zero_tangential_moment_point(force, moment, points, np.tile(UP, (2, 1)))
    np.testing.assert_allclose(p, app, atol=1e-15)


@pytest.mark.parametrize("scale", [1.0, 1e-3])
def test_normal_length_does_not_matter(scale):
    force = np.array([[3.0, -2.0, 80.0]])
    moment = np.array([[1.0, 2.0, 0.5]])
    a = zero_tangential_moment_point(force, moment, [0, 0, 0], UP)
    b = zero_tangential_moment_point(force, moment, [0, 0, 0], UP * scale)
    np.testing.assert_allclose(a, b, atol=1e-15)

"""Capture point on the linear inverted pendulum (closed-form trajectories)."""

import numpy as np

from pi_algorithms.metrics import capture_point, step_direction

GRAVITY = 9.81


def lip(x0, v0, z, t, pivot=(0.0, 0.0)):
    """LIP with constant height z above the ground and a fixed pivot: closed-form CoM state."""
    w = np.sqrt(GRAVITY / z)
    pivot = np.asarray(pivot, dtype=float)
    c = pivot + np.outer(np.cosh(w * t), x0 - pivot) + np.outer(np.sinh(w * t), v0 / w)
    v = np.outer(w * np.sinh(w * t), x0 - pivot) + np.outer(np.cosh(w * t), v0)
    return c, v, w


def test_capture_point_diverges_exponentially_from_the_pivot():
    """LIP: ξ̇ = ω (ξ − p), so ξ(t) − p = (ξ(0) − p) e^{ωt}."""
    t = np.linspace(0.0, 1.0, 101)
    pivot = np.array([0.02, -0.01])
    x0, v0, z, ground = np.array([0.05, 0.03]), np.array([0.2, -0.1]), 0.8, 0.015
    c, v, w = lip(x0, v0, z, t, pivot)
    com = np.column_stack([c, np.full(len(t), z + ground)])
    cp = capture_point(com, np.column_stack([v, np.zeros(len(t))]), GRAVITY, ground)
    expected = pivot + np.outer(np.exp(w * t), x0 + v0 / w - pivot)
    np.testing.assert_allclose(cp, expected, rtol=1e-12, atol=1e-12)


def test_state_on_the_capture_point_comes_to_rest_over_the_pivot():
    z = 0.9
    w = np.sqrt(GRAVITY / z)
    x0 = np.array([-0.1, 0.04])
    t = np.linspace(0.0, 3.0, 31)
    c, v, _ = lip(x0, -w * x0, z, t)
    cp = capture_point(np.column_stack([c, np.full(len(t), z)]),
                       np.column_stack([v, np.zeros(len(t))]), GRAVITY, np.zeros(len(t)))
    np.testing.assert_allclose(cp, 0.0, atol=1e-12)
    assert np.linalg.norm(c[-1]) < 0.01 * np.linalg.norm(x0)


def test_static_capture_point_is_com_projection_and_below_ground_is_nan():
    com = np.array([[0.1, 0.2, 0.8], [0.1, 0.2, 0.0], [0.1, 0.2, -0.1]])
    cp = capture_point(com, np.zeros((3, 3)), GRAVITY, 0.0)
    np.testing.assert_allclose(cp[0], [0.1, 0.2], atol=1e-15)
    assert np.isnan(cp[1:]).all()


def test_uses_the_full_horizontal_velocity():
    cp = capture_point([[0.0, 0.0, 1.0]], [[0.3, 0.4, -0.2]], GRAVITY, 0.0)
    np.testing.assert_allclose(cp[0], np.array([0.3, 0.4]) / np.sqrt(GRAVITY), rtol=1e-14)


def test_reference_variant_uses_only_the_velocity_along_the_step_direction():
    """The original tool's capture point (REFERENCE.md §3, defect 9): ċ projected on the FPE
    step direction u, which follows the angular momentum about the CoM ground projection.
    """
    com, vel = np.array([[0.0, 0.0, 0.81]]), np.array([[0.3, 0.4, 0.0]])
    ang = np.array([[-2.0, 0.0, 0.0]])  # about -x: adds a +y component to the step direction
    u = step_direction(vel, ang, 50.0, com[:, 2])
    h_g = ang[0, :2] + 50.0 * 0.81 * np.array([-0.4, 0.3])
    np.testing.assert_allclose(u[0], [h_g[1], -h_g[0]] / np.linalg.norm(h_g), atol=1e-15)
    cp = capture_point(com, vel, GRAVITY, 0.0, direction=u)
    np.testing.assert_allclose(cp[0], (vel[0, :2] @ u[0]) * u[0] / np.sqrt(GRAVITY / 0.81),
                               atol=1e-15)
    assert np.linalg.norm(cp - capture_point(com, vel, GRAVITY, 0.0)) > 1e-3

"""Foot placement estimator: against scipy's brentq frame by frame, the closed form for a point
mass, the capture-point limit, degenerate frames, and speed of the vectorized solver.
"""


import numpy as np
import pytest
from scipy.optimize import brentq

from pi_algorithms.metrics import capture_point, foot_placement_estimator, step_direction

G = 9.81
MASS = 77.6


def fpe_residual(phi, j_n, omega_n, v_u, v_k, h, mass, gravity_norm):
    """Millard's constraint f(φ) (eq. 45), an energy (J); the arguments broadcast."""
    c, s = np.cos(phi), np.sin(phi)
    momentum = c * c * j_n * omega_n + c * h * mass * (s * v_k + c * v_u)
    return (
        momentum**2 / (c * c * j_n + h * h * mass) + 2.0 * (c - 1.0) * c * gravity_norm * h * mass
    )


def random_states(rng, frames):
    com = np.column_stack([rng.normal(0, 0.1, (frames, 2)), rng.uniform(0.6, 0.9, frames)])
    vel = rng.normal(0, 0.4, (frames, 3))
    ang = rng.normal(0, 3.0, (frames, 3))
    a = rng.normal(0, 1.0, (frames, 3, 3))
    inertia = np.einsum("nij,nkj->nik", a, a) + 3.0 * np.eye(3)
    return com, vel, ang, inertia


def brentq_fpe(com, vel, ang, inertia, ground):
    """Independent per-frame evaluation following Millard et al. with scipy's brentq."""
    h = com[2] - ground
    h_g = ang + np.cross([0.0, 0.0, h], MASS * vel)
    n = np.array([h_g[0], h_g[1], 0.0]) / np.hypot(h_g[0], h_g[1])
    u = np.cross(n, [0.0, 0.0, 1.0])
    args = (n @ inertia @ n, n @ np.linalg.solve(inertia, ang), u @ vel, vel[2], h, MASS, G)
    phi = brentq(lambda p: fpe_residual(p, *args), 0.0, np.pi / 2 - 1e-9, xtol=1e-14, rtol=1e-15)
    return com[:2] + h * np.tan(phi) * u[:2]


def test_matches_brentq_frame_by_frame():
    rng = np.random.default_rng(7)
    com, vel, ang, inertia = random_states(rng, 12)
    fpe = foot_placement_estimator(com, vel, ang, inertia, MASS, G, 0.01)
    for i in range(len(com)):
        expected = brentq_fpe(com[i], vel[i], ang[i], inertia[i], 0.01)
        # |Δφ| ≤ 5e-10 rad and h ≤ 0.9 m: |ΔFPE| ≤ h (1 + tan²φ) Δφ
        np.testing.assert_allclose(fpe[i], expected, atol=5e-9)
    # the FPE lies ahead of the CoM projection along the step direction
    u = step_direction(vel, ang, MASS, com[:, 2] - 0.01)
    offset = fpe - com[:, :2]
    np.testing.assert_allclose(offset[:, 0] * u[:, 1] - offset[:, 1] * u[:, 0], 0.0, atol=1e-15)
    assert np.all(np.sum(offset * u, axis=1) >= 0)


def test_point_mass_closed_form():
    """J = 0, H_C = 0, v = (v, 0, 0): cos³φ v² = 2 g h (1 − cos φ), a cubic in cos φ."""
    h, v = 0.8, 1.1
    fpe = foot_placement_estimator([[0.0, 0.0, h]], [[v, 0.0, 0.0]], np.zeros((1, 3)),
                                   np.zeros((1, 3, 3)), MASS, G, 0.0)
    roots = np.roots([v * v, 0.0, 2 * G * h, -2 * G * h])
    c = roots[(np.abs(roots.imag) < 1e-12) & (roots.real > 0) & (roots.real < 1)].real[0]
    np.testing.assert_allclose(fpe[0], [h * np.sqrt(1 - c * c) / c, 0.0], atol=1e-9)


@pytest.mark.parametrize("direction", [0.0, 2.0, -2.5])
def test_zero_inertia_small_speed_equals_capture_point(direction):
    speed = 0.01
    com = np.array([[0.1, -0.05, 0.85]])
    vel = np.array([[speed * np.cos(direction), speed * np.sin(direction), 0.0]])
    fpe = foot_placement_estimator(com, vel, np.zeros((1, 3)), np.zeros((1, 3, 3)), MASS, G, 0.0)
    cp = capture_point(com, vel, G, 0.0)
    offset = np.linalg.norm(cp - com[:, :2])
    # difference O(φ²) relative: φ ≈ v/√(gh) ≈ 3.5e-3
    np.testing.assert_allclose(fpe, cp, atol=offset * 5e-5)
    assert np.linalg.norm(fpe - com[:, :2]) > 0.9 * offset


def test_forward_pitch_rotation_steps_forward_and_mirrors():
    com = np.array([[0.0, 0.0, 0.8], [0.0, 0.0, 0.8]])
    inertia = np.tile(np.diag([10.0, 12.0, 3.0]), (2, 1, 1))
    ang = np.array([[0.0, 6.0, 0.0], [0.0, -6.0, 0.0]])  # +y: top falls towards +x
    fpe = foot_placement_estimator(com, np.zeros((2, 3)), ang, inertia, MASS, G, 0.0)
    assert fpe[0, 0] > 0.005
    np.testing.assert_allclose(fpe[1], -fpe[0], atol=1e-12)
    np.testing.assert_allclose(fpe[:, 1], 0.0, atol=1e-15)


def test_no_horizontal_momentum_is_com_projection_and_invalid_frames_are_nan():
    com = np.array([[0.1, 0.2, 0.8], [0.1, 0.2, 0.8], [0.0, 0.0, -0.1], [np.nan, 0.0, 0.8]])
    vel = np.array([[0.0, 0.0, 0.3], [0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.5, 0.0, 0.0]])
    ang = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    inertia = np.tile(np.eye(3) * 5.0, (4, 1, 1))
    fpe = foot_placement_estimator(com, vel, ang, inertia, MASS, G, 0.0)
    np.testing.assert_allclose(fpe[:2], [[0.1, 0.2], [0.1, 0.2]], atol=1e-15)
    assert np.isnan(fpe[2:]).all()


def test_vectorized_solver_converges_on_100k_random_frames():
    """Speed is measured in benchmarks/pi_throughput.py; here: every frame of a big batch
    converges.
    """
    rng = np.random.default_rng(8)
    com, vel, ang, inertia = random_states(rng, 100_000)
    fpe = foot_placement_estimator(com, vel, ang, inertia, MASS, G, 0.0)
    assert np.isfinite(fpe).all()

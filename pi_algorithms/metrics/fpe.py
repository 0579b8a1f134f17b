"""Foot placement estimator, 3-D form of Millard, McPhee & Kubica (2012), vectorized over frames.

World coordinates, z up, horizontal ground at ``ground_height``. For each frame:

1. G = (c_x, c_y, z_ground), h = c_z − z_ground; the angular momentum about G is
   H_G = H_C + (c − G) × m ċ. The projection plane has the normal n = horizontal part of H_G,
   normalized, and the step direction u = n × k (k = up). Where H_G has no horizontal part the
   FPE is G itself: Millard's reference implementation then has n = 0 (it divides by
   max(tol, |H_G,xy|)), all projected momenta vanish and φ = 0.
2. J = nᵀ J_C n, ω_n = nᵀ J_C⁻¹ H_C (the whole-body average angular velocity along n),
   v_u = u·ċ, v_k = k·ċ.
3. φ ∈ [0, π/2) solves (Millard eq. 45)
   f(φ) = [cos²φ J ω_n + cos φ h m (sin φ v_k + cos φ v_u)]² / (cos²φ J + h² m)
          + 2 (cos φ − 1) cos φ g h m = 0.
   We bisect g(φ) = f(φ)/cos φ, which has the same roots in [0, π/2) and the strict bracket
   g(0) = (J ω_n + h m v_u)² / (J + h² m) ≥ 0, g(π/2) = −2 g h m < 0, on all frames at once.
4. FPE = G + h tan φ u.

With J = 0 and a small speed the FPE tends to the capture point c_xy + ċ_xy √(h/g).
"""

from __future__ import annotations

import math

import numpy as np


def foot_placement_estimator(com: np.ndarray, com_vel: np.ndarray, ang_mom_com: np.ndarray,
                             inertia_com: np.ndarray, mass: float, gravity_norm: float,
                             ground_height: float | np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """3-D foot placement estimator on a horizontal ground (see the module docstring).

    Args:
        com: (N, 3) CoM position c, m.
        com_vel: (N, 3) CoM velocity ċ, m/s.
        ang_mom_com: (N, 3) angular momentum about the CoM H_C, world axes, kg·m²/s.
        inertia_com: (N, 3, 3) composite inertia about the CoM J_C, world axes, kg·m²
            (Pinocchio ``ccrba``: ``data.Ig`` angular block). May be singular (e.g. 0).
        mass: m, kg.
        gravity_norm: g, m/s².
        ground_height: z of the ground, scalar or (N,), m.
        tol: bracket width on φ at which the bisection stops, rad (|φ − φ*| ≤ tol/2).

    Returns:
        (N, 2) FPE (x, y), m; NaN where the CoM is not above the ground or an input is not finite.
    """
    com = np.asarray(com, dtype=float)
    vel = np.asarray(com_vel, dtype=float)
    h_c = np.asarray(ang_mom_com, dtype=float)
    inertia = np.asarray(inertia_com, dtype=float)
    height = com[:, 2] - np.asarray(ground_height, dtype=float)
    valid = (height > 0) & np.all(np.isfinite(np.concatenate([com, vel, h_c], axis=1)), axis=1) \
        & np.all(np.isfinite(inertia), axis=(1, 2))
    h = np.where(valid, height, 1.0)
    inertia = np.where(valid[:, None, None], inertia, np.eye(3))
    h_c = np.where(valid[:, None], h_c, 0.0)
    vel = np.where(valid[:, None], vel, 0.0)

    u_xy = step_direction(vel, h_c, mass, h)
    n = np.column_stack([-u_xy[:, 1], u_xy[:, 0], np.zeros(len(h))])  # n = k × u

    j_n = np.einsum("ni,nij,nj->n", n, inertia, n)
    omega_n = np.einsum("ni,ni->n", n, _solve(inertia, h_c))
    v_u = np.einsum("ni,ni->n", u_xy, vel[:, :2])
    v_k = vel[:, 2]

    phi = _bisect(j_n, omega_n, v_u, v_k, h, mass, gravity_norm, tol)
    fpe = com[:, :2] + (h * np.tan(phi))[:, None] * u_xy
    return np.where(valid[:, None], fpe, np.nan)


def step_direction(com_vel: np.ndarray, ang_mom_com: np.ndarray, mass: float,
                   com_height: np.ndarray) -> np.ndarray:
    """Unit step direction u = n × k of the FPE, n = horizontal part of H_G normalized (world x, y).

    H_G = H_C + (0, 0, h) × m ċ is the angular momentum about the CoM ground projection.

    Args:
        com_vel: (N, 3) CoM velocity, world, m/s.
        ang_mom_com: (N, 3) angular momentum about the CoM H_C, world axes, kg·m²/s.
        mass: total mass m, kg.
        com_height: (N,) CoM height above the ground h, m.

    Returns:
        (N, 2) u; (0, 0) where H_G has no horizontal part.
    """
    vel = np.asarray(com_vel, dtype=float)
    h = np.asarray(com_height, dtype=float)
    h_g_xy = np.asarray(ang_mom_com, dtype=float)[:, :2] \
        + mass * h[:, None] * np.stack([-vel[:, 1], vel[:, 0]], axis=1)
    norm = np.linalg.norm(h_g_xy, axis=1)
    directed = norm > 0
    n_xy = np.where(directed[:, None], h_g_xy / np.where(directed, norm, 1.0)[:, None], 0.0)
    return np.stack([n_xy[:, 1], -n_xy[:, 0]], axis=1)


def _bisect(j_n, omega_n, v_u, v_k, h, mass, gravity_norm, tol):
    """φ ∈ [0, π/2) with g(φ) = 0 (module docstring, step 3), bisected on all frames at once.

    Every bracket [lo, lo + w] has the same width w at each step, so the midpoint is lo + w/2 and
    its cosine and sine follow from those of lo by the angle-addition formulas with the scalars
    cos(w/2), sin(w/2): no trigonometric function of an array in the loop.
    """
    turning_along = j_n * omega_n + h * mass * v_u  # J ω_n + h m v_u
    up = h * mass * v_k
    point = h * h * mass
    weight = 2.0 * gravity_norm * h * mass

    def reduced_residual(cos, sin):
        """g(φ) = f(φ)/cos φ, finite and strictly negative at φ = π/2."""
        momentum = cos * turning_along + sin * up
        return cos * momentum**2 / (cos * cos * j_n + point) + (cos - 1.0) * weight

    at_zero = reduced_residual(1.0, 0.0) <= 0  # root at φ = 0 (no momentum in the plane)
    lo, cos_lo, sin_lo = np.zeros_like(h), np.ones_like(h), np.zeros_like(h)
    width = 0.5 * math.pi
    for _ in range(max(1, math.ceil(math.log2(0.5 * math.pi / tol)))):
        width *= 0.5
        cos_step, sin_step = math.cos(width), math.sin(width)
        cos_mid = cos_lo * cos_step - sin_lo * sin_step
        sin_mid = sin_lo * cos_step + cos_lo * sin_step
        positive = reduced_residual(cos_mid, sin_mid) > 0  # the root is above the midpoint
        lo += positive * width
        cos_lo += positive * (cos_mid - cos_lo)
        sin_lo += positive * (sin_mid - sin_lo)
    return np.where(at_zero, 0.0, lo + 0.5 * width)


def _solve(matrix: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """J⁻¹ H per frame; the pseudo-inverse where J is singular (then J ω_n is still right)."""
    try:
        return np.linalg.solve(matrix, vector[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return np.einsum("nij,nj->ni", np.linalg.pinv(matrix), vector)

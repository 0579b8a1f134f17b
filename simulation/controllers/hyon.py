"""Gravity-compensating, passivity-based full-body force control (Hyon, Hale, Cheng 2007).

Paper: S.-H. Hyon, J. G. Hale, G. Cheng, "Full-body compliant human-humanoid interaction: balancing
in the presence of unknown external forces", IEEE T-RO 23(5), 2007 (``papers/hyon-2007-...``).

Conventions (world frame, z up, SI units):

- ``f_S`` (eq. 19-27) are the forces the robot *applies to* the ground at its contact points (the
  paper's "applied" forces, minus the ground reaction); the gross applied force (GAF) is
  ``f_P = sum f_S`` (eq. 20). Standing still, ``f_P = m g`` points down.
- ``J_S`` (eq. 28) is the Jacobian of the contact points *relative to the CoM* with respect to the
  joint angles, the base attitude held fixed (Pinocchio free-flyer model, world-aligned axes):
  ``J_S = J_point - J_com`` restricted to the joint columns. Gravity enters only through
  ``f_P``: ``J_S^T f_S`` with ``sum f_S = m g`` contains the generalized gravity of the joints.
  ``J_S^T f_S`` is applied per sole (:meth:`simulation.controllers.support.SupportState.
  joint_torques`): the corner forces of a sole summed into its force and its moment about the
  world origin, mapped by the sole's WORLD Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from math import sqrt

import numpy as np
import pinocchio as pin
from scipy.spatial import ConvexHull

from simulation.controllers.qp import INF, InfeasibleQP, solve_qp
from simulation.controllers.support import SupportKinematics, SupportState

#: whole-body control period of the balancing controllers [s] (500 Hz, zero-order hold)
CONTROL_PERIOD = 0.002
#: constraint violation [m] still counted as inside (the QP's feasibility tolerance)
_TOLERANCE = 1e-12


def hull_order(points_xy: np.ndarray) -> np.ndarray:
    """Indices of the convex-hull vertices of ``points_xy`` (k, 2), counter-clockwise."""
    return ConvexHull(np.asarray(points_xy, dtype=float)).vertices


def project_into_polygon(
    point: np.ndarray, vertices: np.ndarray, margin: float = 0.0
) -> np.ndarray:
    """Closest point (2,) to ``point`` inside the convex polygon ``vertices`` (k, 2,
    counter-clockwise) shrunk by ``margin`` [m]; the point itself when it already lies inside.
    When the shrunk polygon is empty (feet lifting or crossed while falling) the vertices' mean
    is returned. See :func:`_project` (exact).
    """
    xs, ys = np.asarray(vertices, dtype=float).T.tolist()
    return np.array(_project(float(point[0]), float(point[1]), xs, ys, margin))


def _project(px: float, py: float, xs: list[float], ys: list[float],
             margin: float) -> tuple[float, float]:
    """:func:`project_into_polygon` on floats: the point (px, py) [m], the vertices' coordinates.

    The problem is the 2-variable QP min |x − p|² subject to the edge half-planes n_i·x ≤ h_i
    (outward unit normals, offsets moved inwards by ``margin``). Its optimum is p itself, or p
    projected onto one edge line, or the intersection of two: the candidates are tried in that
    order (neighbouring edges only for the intersections) and the first that satisfies the
    optimality (KKT) conditions is the answer — feasible, with non-negative multipliers, so
    exactly the QP's. When none does (an edge vanished in the shrunk polygon, or it is empty)
    the QP is solved by DAQP.
    """
    k = len(xs)
    lines = []  # (n_x, n_y, h): n·x <= h inside
    for i in range(k):
        j = (i + 1) % k
        ex, ey = xs[j] - xs[i], ys[j] - ys[i]
        norm = sqrt(ex * ex + ey * ey)
        nx, ny = ey / norm, -ex / norm  # outward for counter-clockwise vertices
        lines.append((nx, ny, nx * xs[i] + ny * ys[i] - margin))
    excess = [nx * px + ny * py - h for nx, ny, h in lines]
    if max(excess) <= 0.0:
        return px, py

    def inside(x: float, y: float) -> bool:
        return all(nx * x + ny * y - h <= _TOLERANCE for nx, ny, h in lines)

    for (nx, ny, _), e in zip(lines, excess, strict=True):  # onto one edge line (multiplier e)
        if e > 0.0 and inside(px - e * nx, py - e * ny):
            return px - e * nx, py - e * ny
    for i in range(k):  # the corner of edges i - 1 and i
        (ax, ay, ha), (bx, by, hb) = lines[i - 1], lines[i]
        det = ax * by - ay * bx
        if det <= 0.0:
            continue
        x, y = (ha * by - hb * ay) / det, (ax * hb - bx * ha) / det
        dx, dy = px - x, py - y  # = la * n_a + lb * n_b, both multipliers >= 0 at the optimum
        if dx * by - dy * bx >= 0.0 and ax * dy - ay * dx >= 0.0 and inside(x, y):
            return x, y
    normals = np.array([line[:2] for line in lines])
    offsets = np.array([line[2] for line in lines])
    try:
        x = solve_qp(np.eye(2), -np.array([px, py]), normals, offsets, np.full(k, -INF))
        return float(x[0]), float(x[1])
    except InfeasibleQP:
        return sum(xs) / k, sum(ys) / k


def gaf_multipliers(gram: list[list[float]], cop: tuple[float, float],
                    f_P: tuple[float, float, float]) -> list[list[float]]:
    """Λ (3, 3) of the GAF distribution ``f_S = A_zᵀ Λ`` (eqs. 21-27), as nested lists.

    ``gram`` (3, 3): A_z A_zᵀ of the contact points, A_z = [x; y; 1] (eq. 21); ``cop`` (2,) the
    desired CoP [m]; ``f_P`` (3,) the GAF [N]. Each force component is a right pseudo-inverse
    ``A^# b = Aᵀ (A Aᵀ)⁻¹ b`` (eqs. 22, 25, 26) with A_x = [x; 1] (eq. 23), A_y = [y; 1]
    (eq. 24), whose Gram matrices are sub-matrices of A_z's: the three small systems are solved
    in closed form (inverse = adjugate / determinant); Λ holds their multipliers column by column
    (f_x, f_y, f_z).
    """
    (sxx, sxy, sx), (_, syy, sy), (_, _, n) = gram
    cx, cy = cop
    fx, fy, fz = f_P
    # eqs. 25, 26: [[s_uu, s_u], [s_u, n]] λ = f_u (c_u, 1)
    kx, ky = fx / (sxx * n - sx * sx), fy / (syy * n - sy * sy)
    # eq. 22: the cofactors of the symmetric Gram matrix, λ = f_z adj(gram) (c_x, c_y, 1) / det
    a11, a12, a13 = syy * n - sy * sy, sx * sy - sxy * n, sxy * sy - sx * syy
    a22, a23, a33 = sxx * n - sx * sx, sxy * sx - sxx * sy, sxx * syy - sxy * sxy
    kz = fz / (sxx * a11 + sxy * a12 + sx * a13)
    return [[kx * (n * cx - sx), 0.0, kz * (a11 * cx + a12 * cy + a13)],
            [0.0, ky * (n * cy - sy), kz * (a12 * cx + a22 * cy + a23)],
            [kx * (sxx - sx * cx), ky * (syy - sy * cy), kz * (a13 * cx + a23 * cy + a33)]]


def distribute_gaf(points_xy: np.ndarray, cop: np.ndarray, f_P: np.ndarray) -> np.ndarray:
    """Optimal distribution of the gross applied force over contact points (eqs. 21-27).

    ``points_xy`` (α, 2) contact point coordinates [m], ``cop`` (2,) the desired CoP [m] (inside
    their convex hull), ``f_P`` (3,) the desired GAF [N]. Returns ``f_S`` (α, 3) [N]: the
    minimum-L2-norm forces with ``sum f_S = f_P`` (eq. 20) and ``sum r_xy f_zS = cop f_zP`` (eq.
    19), the tangential forces distributed with the same CoP weighting (eqs. 23-26); see
    :func:`gaf_multipliers`.
    """
    A_z = np.ones((3, len(points_xy)))
    A_z[:2] = np.asarray(points_xy, dtype=float).T  # eq. 21
    multipliers = gaf_multipliers((A_z @ A_z.T).tolist(), (float(cop[0]), float(cop[1])),
                                  tuple(float(f) for f in f_P))
    return A_z.T @ np.array(multipliers)


def _sole_sums(xs: list[float], ys: list[float], zs: list[float]) -> tuple[list, list]:
    """Sums over the corners (coordinates ``xs``, ``ys``, ``zs`` [m]) of one sole: P (3, 3) =
    Σ_i p_i a_iᵀ and S (3,) = Σ_i a_i with p_i = (x, y, z)_i and a_i = (x, y, 1)_i (eq. 21).
    """
    sxx = sxy = syy = szx = szy = 0.0
    for x, y, z in zip(xs, ys, zs, strict=True):
        sxx += x * x
        sxy += x * y
        syy += y * y
        szx += z * x
        szy += z * y
    sx, sy, sz = sum(xs), sum(ys), sum(zs)
    return [[sxx, sxy, sx], [sxy, syy, sy], [szx, szy, sz]], [sx, sy, float(len(xs))]


def _sole_wrench(P: list, S: list, lam: list) -> list[float]:
    """[Σ f_i; Σ p_i × f_i] (6,) [N, N m, moment about the world origin] of a sole's corner forces
    f_i = Λᵀ a_i, from its sums ``P``, ``S`` (:func:`_sole_sums`) and Λ (:func:`gaf_multipliers`):
    Σ f_i = Λᵀ S, and with Z = P Λ = Σ_i p_i f_iᵀ the moment is ε_ljm Z_jm.
    """
    (l00, l01, l02), (l10, l11, l12), (l20, l21, l22) = lam  # columns: f_x, f_y, f_z
    (p00, p01, p02), (p10, p11, p12), (p20, p21, p22) = P
    s0, s1, s2 = S
    # straight-line scalar code (the six entries of Z the moment needs): a loop over the
    # rows and columns costs 3x more in the interpreter
    z01, z02 = p00 * l01 + p01 * l11 + p02 * l21, p00 * l02 + p01 * l12 + p02 * l22
    z10, z12 = p10 * l00 + p11 * l10 + p12 * l20, p10 * l02 + p11 * l12 + p12 * l22
    z20, z21 = p20 * l00 + p21 * l10 + p22 * l20, p20 * l01 + p21 * l11 + p22 * l21
    return [s0 * l00 + s1 * l10 + s2 * l20, s0 * l01 + s1 * l11 + s2 * l21,
            s0 * l02 + s1 * l12 + s2 * l22, z12 - z21, z20 - z02, z01 - z10]


@dataclass
class HyonGains:
    """Gains of the CoP-constrained balancer (eq. 29) and the damping injection (eq. 15).

    ``kp``/``kd`` (3,): CoM stiffness [N/m] and damping [N s/m] along x, y, z (the paper uses
    (100, 50) horizontally and (5000, 500) vertically on the 94 kg CB robot).
    ``damping`` [N m s/rad]: joint-wise damping D of eq. 15, the same for every joint (the paper
    uses 2 on the legs and 8 on the torso; a joint-space posture spring added to ζ was tried and
    makes standing worse, so the null-space posture is left free, as in the paper).
    ``cop_margin`` [m]: the desired CoP is kept this far inside the support hull (eq. 31-32).
    ``min_normal`` [N]: lower bound of the desired normal force (text after eq. 29).
    """

    kp: tuple[float, float, float] = (1500.0, 1500.0, 5000.0)
    kd: tuple[float, float, float] = (300.0, 300.0, 500.0)
    damping: float = 2.0
    cop_margin: float = 0.015
    min_normal: float = 50.0


@dataclass
class HyonStep:
    """Diagnostics of the last control step: desired GRF sum (3,) [N], desired CoP (2,) [m],
    the multipliers Λ (3, 3) of the distribution (:func:`gaf_multipliers`), the kinematic state
    and the torques (n,) [N m]. :attr:`f_S` (α, 3) [N]: the distributed contact forces (applied
    by the robot) at :meth:`SupportState.corners`.
    """

    grf: tuple[float, float, float]
    cop: tuple[float, float]
    multipliers: list[list[float]]
    state: SupportState
    tau: np.ndarray

    @cached_property
    def f_S(self) -> np.ndarray:
        """(α, 3) [N] the corner forces f_S = A_zᵀ Λ (eq. 22-26)."""
        A_z = np.ones((len(self.state.corners), 3))
        A_z[:, :2] = self.state.corners[:, :2]
        return A_z @ np.array(self.multipliers)


class HyonController:
    """τ = J_S^T f_S + ζ (eq. 28) with f_S from the CoP-constrained balancer (eqs. 29-32, 22-27).

    ``control_period`` [s]: torques are computed every 2 ms (500 Hz) and held in between (the
    paper gives CB's local joint torque servos, 5 kHz, and says that all the control processes
    complete within 1 ms; it does not state the whole-body loop's rate).

    ``kinematics``: the support geometry, Jacobians about the world origin (``pin.WORLD``);
    ``q_ref`` (nq,): the reference configuration whose CoM (ground projection and height) is the
    balance target r̄_C; ``ground_z`` [m]: floor height. The support hull's vertex order is taken
    at ``q_ref`` (feet flat, both in contact).
    """

    def __init__(
        self,
        kinematics: SupportKinematics,
        q_ref: np.ndarray,
        gains: HyonGains | None = None,
        ground_z: float = 0.0,
    ):
        if kinematics.reference != pin.WORLD:
            raise ValueError("HyonController needs SupportKinematics(reference=pin.WORLD)")
        self.kin = kinematics
        self.gains = gains or HyonGains()
        self.q_ref = np.asarray(q_ref, dtype=float).copy()
        self.com_ref = pin.centerOfMass(kinematics.model, kinematics.data, self.q_ref).copy()
        self.ground_z = float(ground_z)
        start = kinematics.update(self.q_ref, np.zeros(kinematics.model.nv))
        #: (foot, corner) of the hull vertices, counter-clockwise
        self._hull = np.divmod(hull_order(start.corners[:, :2]), start.corners_local.shape[2])
        self._hull = list(zip(*(index.tolist() for index in self._hull), strict=True))
        self._weight = (-kinematics.mass * kinematics.gravity).tolist()
        self._com_ref = self.com_ref.tolist()
        self.last: HyonStep | None = None
        self.control_period = CONTROL_PERIOD

    def desired_grf(self, com: list[float], vcom: list[float]) -> list[float]:
        """Desired total ground reaction [N]: G-comp plus the CoM PD law (eq. 29, f_P = -GRF);
        CoM position [m] and velocity [m/s] as (3,) sequences.
        """
        g = self.gains
        grf = [w + kp * (ref - c) - kd * dc for w, kp, ref, c, kd, dc
               in zip(self._weight, g.kp, self._com_ref, com, g.kd, vcom, strict=True)]
        grf[2] = max(grf[2], g.min_normal)
        return grf

    def torques(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Joint torques (n,) [N m] at Pinocchio state ``q``, ``v``.

        The planar problem (eqs. 29-32, 19-27) is scalar arithmetic on the 8 corners: on
        3-vectors one numpy call costs more than the arithmetic it does.
        """
        s = self.kin.update(q, v)
        com = s.com.tolist()
        grf_x, grf_y, grf_z = self.desired_grf(com, s.vcom.tolist())
        height = com[2] - self.ground_z
        corners = s.corner_points().tolist()  # [sole][x, y, z, 1][corner]
        # eq. 31 (ZMP with dL = 0), restricted to the support hull (eq. 32): the modified GAF keeps
        # its moment about the CoM zero, so its horizontal part follows the clamped CoP.
        cop = _project(com[0] - height * grf_x / grf_z, com[1] - height * grf_y / grf_z,
                       [corners[f][0][c] for f, c in self._hull],
                       [corners[f][1][c] for f, c in self._hull], self.gains.cop_margin)
        grf = ((com[0] - cop[0]) * grf_z / height, (com[1] - cop[1]) * grf_z / height, grf_z)
        (P_l, S_l), (P_r, S_r) = (_sole_sums(*sole[:3]) for sole in corners)
        gram = [[a + b for a, b in zip(rl, rr, strict=True)]
                for rl, rr in zip(P_l[:2] + [S_l], P_r[:2] + [S_r], strict=True)]
        multipliers = gaf_multipliers(gram, cop, (-grf[0], -grf[1], -grf_z))
        wrenches = _sole_wrench(P_l, S_l, multipliers) + _sole_wrench(P_r, S_r, multipliers)
        # eqs. 28, 15; the CoM rows take -Σ f_S = -f_P = GRF
        tau = s.joint_torques(wrenches + list(grf)) - self.gains.damping * v[6:]
        self.last = HyonStep(grf=grf, cop=cop, multipliers=multipliers, state=s, tau=tau)
        return tau

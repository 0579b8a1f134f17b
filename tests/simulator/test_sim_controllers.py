"""The papers' balancing controllers in MuJoCo on REEM-C: standing, distribution, energy, pushes."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from simulation.controllers.hyon import distribute_gaf, hull_order, project_into_polygon
from simulation.controllers.qp import INF, InfeasibleQP, solve_qp
from simulation.dataset_writer import RunRecorder
from simulation.scenarios.push_recovery import CONTROLLERS, DEFAULT_ROBOT, Push, simulate
from simulation.scene import SceneOptions

CONTROLLER_NAMES = sorted(CONTROLLERS)


def _setup(name):
    return CONTROLLERS[name](DEFAULT_ROBOT, SceneOptions(timestep=0.002))


def _support_hull(scene):
    """World (x, y) corners (k, 2) of both feet's usable base of support (robot.yaml
    ``bos_polygon_*``, smaller than the soles) at the scene's current state.
    """
    d = scene.data
    corners = []
    for side, body in zip("lr", scene.foot_body, strict=True):
        R, p = d.xmat[body].reshape(3, 3), d.xpos[body]
        corners.append(p + scene.robot.bos_polygons[side] @ R.T)
    return np.vstack(corners)[:, :2]


def _inside_hull(points, vertices):
    from scipy.spatial import ConvexHull

    eq = ConvexHull(vertices).equations
    return np.all(points @ eq[:, :2].T + eq[:, 2] <= 1e-9, axis=1)


def test_hyon_distribution_reproduces_desired_wrench():
    """Eqs. 19-27: Σ f_S = f_P, the normal forces' CoP is the desired one, and with the CoP at the
    ZMP of the desired force line through the CoM the moment about the CoM has no horizontal part.

    The paper's claim that every normal force presses down whenever the CoP is in the hull does
    not hold for the minimum-norm solution: this CoP, well inside the hull, pulls on one corner.
    """
    pts = np.array([[-0.09, 0.155], [0.12, 0.155], [0.12, 0.015], [-0.09, 0.015],
                    [-0.09, -0.155], [0.12, -0.155], [0.12, -0.015], [-0.09, -0.015]])
    com = np.array([0.02, 0.01, 0.8])
    grf = np.array([60.0, -25.0, 760.0])  # ground reaction the controller wants
    cop = com[:2] - com[2] * grf[:2] / grf[2]  # eq. 31 on the floor z = 0
    f_S = distribute_gaf(pts, cop, -grf)
    np.testing.assert_allclose(f_S.sum(axis=0), -grf, atol=1e-9)
    np.testing.assert_allclose(pts.T @ f_S[:, 2] / f_S[:, 2].sum(), cop, atol=1e-12)
    assert np.sum(f_S[:, 2] > 0) == 1 and f_S[:, 2].max() < 5.0  # a 1.7 N pull on one corner
    assert np.all(distribute_gaf(pts, [0.0, 0.0], -grf)[:, 2] < 0)  # at the centre all press
    arms = np.column_stack([pts, np.zeros(len(pts))]) - com
    moment = np.cross(arms, -f_S).sum(axis=0)  # of the reactions, about the CoM
    np.testing.assert_allclose(moment[:2], 0.0, atol=1e-9)


def test_com_relative_jacobians_match_finite_differences():
    """J_S of eq. 28 (corners and sole centres relative to the CoM, base held fixed)."""
    scene, ctrl = _setup("hyon")
    kin = ctrl.kin
    q0, _ = scene.robot_state()
    rng = np.random.default_rng(3)
    q0[7:] += rng.normal(0, 0.1, len(q0) - 7)
    dq = rng.normal(0, 1.0, kin.n_joints)
    h = 1e-6
    s0 = kin.update(q0, np.zeros(kin.model.nv))

    def relative(q):
        s = kin.update(q, np.zeros(kin.model.nv))
        return s.corners - s.com, s.centres - s.com, s.rotations

    plus, minus = q0.copy(), q0.copy()
    plus[7:] += h * dq
    minus[7:] -= h * dq
    (cp, ep, Rp), (cm, em, Rm) = relative(plus), relative(minus)
    np.testing.assert_allclose(s0.J_corners @ dq, (cp - cm) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(s0.J_centres[:, :3] @ dq, (ep - em) / (2 * h), atol=1e-6)
    omega = [pin.log3(a @ b.T) / (2 * h) for a, b in zip(Rp, Rm, strict=True)]
    np.testing.assert_allclose(s0.J_centres[:, 3:] @ dq, omega, atol=1e-6)


def test_per_sole_wrench_mapping_is_eq_28_and_eq_7():
    """The controllers map each sole's summed wrench with one Jacobian product; the result is the
    papers' per-point form: Hyon τ = J_Sᵀ f_S − D q̇ over the 8 corners (eq. 28), Abi-Farraj
    τ = −J̄_balᵀ F_bal + joint terms (eq. 7), at a disturbed, moving state with the ZMP clamped.
    """
    rng = np.random.default_rng(5)
    for name in ("hyon", "abi-farraj"):
        scene, ctrl = _setup(name)
        q, v = scene.robot_state()
        q[7:] += rng.normal(0, 0.05, len(q) - 7)
        v[:] = rng.normal(0, 0.4, len(v))
        tau = ctrl.torques(q, v)
        s, n = ctrl.kin.update(q, v), ctrl.kin.n_joints
        if name == "hyon":
            step = ctrl.last
            grf = ctrl.desired_grf(s.com.tolist(), s.vcom.tolist())
            zmp = s.com[:2] - s.com[2] * np.array(grf[:2]) / grf[2]
            assert np.linalg.norm(zmp - step.cop) > 0.01  # the ZMP was clamped into the hull
            expected = step.f_S.ravel() @ s.J_corners.reshape(-1, n) - ctrl.gains.damping * v[6:]
        else:
            joint_terms = (ctrl._joint_stiffness * (ctrl.q_ref[7:] - q[7:])
                           - ctrl._joint_damping * v[6:])
            expected = -ctrl.last.F_bal.ravel() @ s.J_centres.reshape(12, n) + joint_terms
        np.testing.assert_allclose(tau, expected, rtol=1e-10, atol=1e-9)


def test_cop_projection_into_shrunk_hull():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    np.testing.assert_allclose(project_into_polygon([0.4, 0.5], square, 0.1), [0.4, 0.5])
    np.testing.assert_allclose(
        project_into_polygon([2.0, 0.5], square, 0.1), [0.9, 0.5], atol=1e-12
    )
    np.testing.assert_allclose(
        project_into_polygon([-1.0, -1.0], square, 0.1), [0.1, 0.1], atol=1e-12
    )


def test_cop_projection_is_the_qp_optimum():
    """The closed-form clamp (edge line or corner candidates with their KKT check) against the
    QP min |x − p|² over the shrunk hull's half-planes, on random hulls and points; with a margin
    that makes short edges vanish, so that corners of non-neighbouring edges occur too.
    """
    rng = np.random.default_rng(11)
    for _ in range(200):
        points = rng.uniform(-0.2, 0.2, (8, 2))
        hull = points[hull_order(points)]
        margin = rng.choice([0.0, 0.015, 0.05])
        p = rng.uniform(-0.4, 0.4, 2)
        edges = np.roll(hull, -1, axis=0) - hull
        normals = np.column_stack([edges[:, 1], -edges[:, 0]])
        normals /= np.linalg.norm(normals, axis=1)[:, None]
        offsets = (normals * hull).sum(axis=1) - margin
        try:
            expected = solve_qp(np.eye(2), -p, normals, offsets, np.full(len(hull), -INF))
        except InfeasibleQP:
            expected = hull.mean(axis=0)
        np.testing.assert_allclose(project_into_polygon(p, hull, margin), expected, atol=1e-9)


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_controller_keeps_reemc_standing_with_cop_inside(name):
    scene, controller = _setup(name)
    com0 = scene.mujoco_com()
    hull = _support_hull(scene)
    rec = RunRecorder(scene)
    outcome = simulate(scene, controller, 3.0, rec, record_every=10)
    assert outcome.success
    data = rec.arrays()
    assert np.all(_inside_hull(data["cop"], hull))
    # Hyon/SEA hold the start CoM; Abi-Farraj moves it to the minimum of H (the support centre)
    assert np.linalg.norm(data["com"][-1] - com0) < 0.02
    assert np.linalg.norm(data["com"][-1] - data["com"][-10]) < 1e-3  # settled
    assert np.all(data["floor_force"][-20:, 2] > 0.95 * scene.robot_mass * 9.81)


def test_abi_farraj_gradient_matches_finite_difference():
    """Eq. 14 against central differences of H (eq. 13) around the standing CoM."""
    _, ctrl = _setup("abi-farraj")
    com = ctrl.kin.update(ctrl.q_ref, np.zeros(ctrl.kin.model.nv)).com + [0.01, -0.005, 0.0]
    hands = np.zeros((0, 3))
    _, grad, d = ctrl.potential(ctrl.balancing_wrench(com, hands, hands))
    assert np.all(d > 0)
    h = 1e-6
    fd = [(ctrl.potential(ctrl.balancing_wrench(com + e, hands, hands))[0]
           - ctrl.potential(ctrl.balancing_wrench(com - e, hands, hands))[0]) / (2 * h)
          for e in (np.array([h, 0, 0]), np.array([0, h, 0]))]
    np.testing.assert_allclose(grad, fd, rtol=1e-5)


def test_abi_farraj_qp_meets_wrench_balance_and_contact_model():
    scene, ctrl = _setup("abi-farraj")
    q, v = scene.robot_state()
    v[0] = 0.1  # a moving CoM: non-zero compliance wrench (0.2 m/s would exceed the CoP limits)
    ctrl.torques(q, v)
    step = ctrl.last
    assert step.exact
    s = ctrl.kin.update(q, v)
    total = np.zeros(6)
    for c, F in zip(s.centres, step.F_bal, strict=True):
        total += np.concatenate([F[:3], F[3:] + np.cross(c - s.com, F[:3])])
    expected = step.F_c - np.concatenate([ctrl.kin.mass * ctrl.kin.gravity, np.zeros(3)])
    np.testing.assert_allclose(total, expected, atol=1e-6)
    for F, R in zip(step.F_bal, s.rotations, strict=True):
        f_local, t_local = R.T @ F[:3], R.T @ F[3:]
        assert f_local[2] >= ctrl.gains.min_normal - 1e-9
        assert np.all(np.abs(f_local[:2]) <= ctrl.gains.friction * f_local[2] + 1e-9)
        assert abs(t_local[1] / f_local[2]) <= 0.105 + 1e-9  # CoP along the sole
        assert abs(t_local[0] / f_local[2]) <= 0.07 + 1e-9  # across


def test_series_elastic_energy_non_increasing_without_disturbance():
    scene, ctrl = _setup("series-elastic")
    rec = RunRecorder(scene)
    outcome = simulate(scene, ctrl, 1.5, rec, record_every=1)
    assert outcome.success
    energy = np.asarray(rec.extras["lyapunov_energy"])
    assert np.max(np.diff(energy)) < 5e-3  # J per 2 ms step (contact numerics)
    assert energy[-1] <= energy[0]
    # motors really are separate DoFs: the link-side torque differs from the motor command
    assert np.abs(scene.motor_state()[0] - scene.robot_state()[0][7 + ctrl.E]).max() > 1e-4


def test_series_elastic_trigger_energies_eq36():
    _, ctrl = _setup("series-elastic")
    out = ctrl.support_trigger_energies()
    assert out["delta"] > 0 and out["gamma"] > 0
    assert out["alpha"] > 500  # ~ m g h of a 77.6 kg robot standing 0.8 m tall
    assert 0 < out["trigger_energy_front"] < 10 and 0 < out["trigger_energy_back"] < 10
    # E ∝ (edge distance)²: the ratio of the two equals the ratio of squared CoP distances
    s = ctrl.trigger_energies(0.2, -0.1, 0.0)
    assert s["trigger_energy_front"] == pytest.approx(4 * s["trigger_energy_back"])


def test_series_elastic_cop_bound_eq36_holds_in_simulation():
    """|X_CoP − X_CoP,d| ≤ k √V_T (eq. 36) for the simulator's true CoP at every frame after a push.

    Energies are taken relative to the settled pre-push value (contact compliance lets the robot
    sink by a fraction of a mm below q_d, V_0 ≈ −0.4 J). During the push itself the bound does not
    apply (an external force moves the CoP directly).
    """
    scene, ctrl = _setup("series-elastic")
    push = Push(18.0, "backward", start=0.6, duration=0.1)
    rec = RunRecorder(scene)
    assert simulate(scene, ctrl, 1.8, rec, record_every=5, force=push.force).success
    data = rec.arrays()
    t, cop = data["time"], data["cop"][:, 0]
    energy = np.asarray(rec.extras["lyapunov_energy"])
    before = (t > 0.3) & (t < 0.6)
    after = t >= 0.7
    x_d, V_0 = cop[before].mean(), energy[before].mean()
    bound = ctrl.cop_bound()["k"] * np.sqrt(np.clip(energy[after] - V_0, 0.0, None))
    deviation = np.abs(cop[after] - x_d)
    assert deviation.max() > 0.03  # the push really moved the CoP
    assert np.all(deviation <= bound)


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_small_push_survived_huge_push_not(name):
    results = {}
    for impulse in (8.0, 80.0):
        scene, controller = _setup(name)
        push = Push(impulse, start=0.3)
        results[impulse] = simulate(scene, controller, 1.5, force=push.force).success
    assert results == {8.0: True, 80.0: False}

"""Lyapunov margin (eqs. 10, 36): analytic energies and bounds; missing data reported, not fatal."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
import yaml
from helpers.data import STS_EXPERIMENT

from pi_algorithms.errors import InputError
from pi_algorithms.ingest.compliance import Compliance, parse_compliance
from pi_algorithms.pipeline import compute_run
from pi_algorithms.stability import lyapunov
from pi_algorithms.stability.cop_bound import trigger_energy
from pi_algorithms.stability.programs import lyapunov_pis

JOINTS = ["ank", "knee", "hip"]
RAW = {"joints": JOINTS, "stiffness": [400.0, 300.0, 200.0], "motor_inertia": [0.5, 0.4, 0.3],
       "kp_motor": [100.0, 80.0, 60.0], "ankle_joints": ["ank"], "alpha": 5.0}


def compliance(**changes) -> Compliance:
    return parse_compliance({**RAW, **changes})


def test_energy_is_zero_at_the_equilibrium_and_quadratic_around_it():
    c = compliance()
    q_d = np.array([0.1, -0.2, 0.3])
    g_d = np.array([20.0, -10.0, 5.0])  # joint torques holding q_d, N m
    theta_d = q_d + g_d / c.stiffness
    zero = lyapunov.closed_loop_energy(
        np.zeros(1),
        np.zeros((1, 3)),
        q_d[None],
        theta_d[None],
        c,
        q_d,
        g_d,
        np.array([100.0]),
        100.0,
    )
    assert zero[0] == pytest.approx(0.0, abs=1e-12)
    # deflect the ankle link by e (motor at rest at theta_d), moving at speed s, potential unchanged
    e, s = 0.01, 0.2
    q = q_d + [e, 0, 0]
    theta_dot = np.array([[s, 0.0, 0.0]])
    v = lyapunov.closed_loop_energy(np.array([3.0]), theta_dot, q[None], theta_d[None], c, q_d, g_d,
                                    np.array([100.0]), 100.0)
    expected = 3.0 + 0.5 * 0.5 * s**2 + 0.5 * 400.0 * e**2 - e * g_d[0]
    assert v[0] == pytest.approx(expected)


def test_trigger_energies_put_the_cop_bound_on_the_bos_edges():
    c = compliance()
    mass, g, alpha = 30.0, 9.81, 5.0
    drives = lyapunov.sagittal_model(c)
    k = drives.cop_gain(alpha, mass, g)
    P, K = np.diag(c.stiffness), np.diag(c.kp_motor)
    delta = np.linalg.eigvalsh(np.block([[P, -P], [-P, K + P]])).min() - alpha  # eq. 7 with S_m = I
    # sqrt(2 (1 + 1)) |G P| / ...
    assert k == pytest.approx(2.0 * 400.0 / (np.sqrt(delta) * mass * g))
    front, rear = 0.12, 0.05
    e_f, e_b = trigger_energy(front, k), trigger_energy(rear, k)
    assert k * np.sqrt(e_f) == pytest.approx(front) and k * np.sqrt(e_b) == pytest.approx(rear)
    assert np.isnan(drives.cop_gain(1e6, mass, g))  # delta <= 0: no guarantee


def test_the_papers_double_support_model():
    """Paper's model (Fig. 1): 3 DoFs (ankle, knee, hip), each driven by both legs' drives (n_max =
    2), S_m^T P S_m = 2P on each DoF; G selects the ankle DoF: |G S_m^T P| = sqrt(2) P. With equal P
    and K the eigenvalues of T_D are those of [[2P, -sqrt(2)P], [-sqrt(2)P, K + P]] and K + P (the
    drives' difference modes): lambda_min = (3P + K)/2 - sqrt(((P - K)/2)^2 + 2P^2) = (2 - sqrt(2))
    P for P = K.
    """
    P = K = 8000.0
    c = compliance(
        joints=["l5", "r5", "l4", "r4", "l3", "r3"],
        stiffness=P,
        motor_inertia=0.3,
        kp_motor=K,
        ankle_joints=["l5", "r5"],
        dofs=[["l5", "r5"], ["l4", "r4"], ["l3", "r3"]],
        alpha=876.0,
    )
    drives = lyapunov.sagittal_model(c)
    assert drives.n_max == 2 and drives.ankle.tolist() == [True, False, False]
    assert drives.ankle_gain() == pytest.approx(np.sqrt(2) * P)
    # (3P + K)/2 - sqrt(0 + 2P^2), P = K
    assert drives.lambda_min == pytest.approx(2 * P - np.sqrt(2) * P)
    mass, g = 77.6, 9.81
    expected = np.sqrt(6.0) * np.sqrt(2) * P / (np.sqrt(drives.lambda_min - 876.0) * mass * g)
    assert drives.cop_gain(876.0, mass, g) == pytest.approx(expected)


def test_the_generator_uses_the_same_model():
    """The series-elastic controller's eq. 36 (written into condition.yaml as trigger energies) is
    the PI's: the same k from the compliance section it writes into robot.yaml.
    """
    from simulation.scenarios.push_recovery import DEFAULT_ROBOT, make_series_elastic
    from simulation.scene import SceneOptions

    scene, ctrl = make_series_elastic(DEFAULT_ROBOT, SceneOptions())
    section = yaml.safe_load(scene.robot_yaml_extra)["compliance"]
    c = parse_compliance(section)
    assert c.alpha == pytest.approx(ctrl.sagittal_alpha(), abs=0.05)
    bound = ctrl.cop_bound()
    assert lyapunov.sagittal_model(c).cop_gain(bound["alpha"], ctrl.mass, 9.81) == pytest.approx(
        bound["k"], rel=1e-12
    )
    assert bound["lambda_min_TD"] == pytest.approx(lyapunov.sagittal_model(c).lambda_min)


def test_trigger_side_needs_position_and_velocity_of_the_same_sign():
    """E_F ahead of X_cop_d unless moving back, E_B behind unless moving forward, none when
    returning.
    """
    x = np.array([0.01, 0.01, 0.01, -0.01, -0.01, -0.01])
    rate = np.array([0.1, 0.0, -0.1, -0.1, 0.0, 0.1])
    np.testing.assert_array_equal(
        lyapunov.selected_trigger(x, rate, 1.0, 2.0), [1.0, 1.0, np.nan, 2.0, 2.0, np.nan]
    )


def sole(x0: float = 0.0, pitch: float = 0.0, n: int = 5) -> np.ndarray:
    """(n, 4, 3) corners of a 0.2 x 0.1 m sole, its heel at x0, pitched by ``pitch`` rad about its
    toe edge (heel up), the same in every frame.
    """
    corners = np.array([[0.0, -0.05, 0.0], [0.2, -0.05, 0.0], [0.2, 0.05, 0.0], [0.0, 0.05, 0.0]])
    x, z = corners[:, 0] - 0.2, corners[:, 2]
    corners[:, 0] = 0.2 + x0 + x * np.cos(pitch) - z * np.sin(pitch)
    corners[:, 2] = -x * np.sin(pitch) + z * np.cos(pitch)
    return np.tile(corners, (n, 1, 1))


def test_flat_contact_flags_tipping_sliding_and_unloaded_feet():
    """Frame 0 is the reference. A foot whose CoP is 1 mm from the toe edge (< 2 mm) or whose sole
    pitches by 0.02 rad (> 0.01) tips; a sole moved 6 mm (> 5) forward slid, one moved 4 mm did not;
    a foot without a CoP (unloaded) leaves double support; the other frames keep the premise.
    """
    centre = np.tile([0.1, 0.0], (5, 1))
    left, right = sole(), sole()
    right[3] = sole(pitch=0.02)[3]
    left[2], left[4] = sole(x0=0.006)[2], sole(x0=0.004)[4]
    cops = {"l": centre.copy(), "r": centre.copy()}
    cops["l"][1] = [0.199, 0.0]
    cops["r"][1] = [0.1, 0.0]
    cops["l"][4] = [0.104, 0.0]  # the moved sole's centre
    cops["r"][4] = np.nan
    feet = lyapunov.flat_contact({"l": left, "r": right}, cops, reference=0)
    assert feet.tipping.tolist() == [False, True, False, True, False]
    assert feet.sliding.tolist() == [False, False, True, False, False]
    assert feet.unloaded.tolist() == [False, False, False, False, True]
    assert feet.violated.tolist() == [False, True, True, True, True]


def test_settled_state_is_the_last_quiet_window_before_the_disturbance():
    t = np.round(np.arange(0.0, 2.0, 0.01), 6)
    com_speed = np.where(t < 0.3, 0.1, 0.002)  # settling until 0.3 s
    joint_speed = np.full(len(t), 0.01)
    # least kinetic energy at 0.9 s (and 0.42 s before)
    kinetic = (t - 0.9) ** 2 + (t - 0.42) ** 2 * (t < 0.6)
    ref, end = lyapunov.settled_window(t, com_speed, joint_speed, kinetic, before=1.0)
    assert (t[ref], t[end]) == (0.9, 1.0)  # the window [0.8, 1.0] just before the push at 1.0 s
    ref, end = lyapunov.settled_window(t, com_speed, joint_speed, (t - 0.42) ** 2)  # no disturbance
    assert (t[ref], t[end]) == (0.42, 0.5)  # the first quiet window [0.3, 0.5]
    joint_speed[::15] = 0.06  # never 0.2 s quiet
    assert lyapunov.settled_window(t, com_speed, joint_speed, kinetic, before=1.0) is None
def test_motor_state_from_spring_torque():
    t = np.linspace(0, 1, 11)
    q = np.tile([0.1, 0.2, 0.3], (11, 1))
    tau = np.outer(t, [40.0, 30.0, 20.0])
    theta, theta_dot = lyapunov.motor_state(q, np.zeros_like(q), tau, t, compliance().stiffness)
    np.testing.assert_allclose(theta[-1], [0.2, 0.3, 0.4])
    np.testing.assert_allclose(theta_dot, np.tile([0.1, 0.1, 0.1], (11, 1)))


@pytest.mark.parametrize("changes,key", [
    ({"joints": ["ank", "ank"]}, "compliance.joints[1]"),
    ({"stiffness": [1.0, 2.0]}, "compliance.stiffness"),
    ({"kp_motor": [1.0, -2.0, 3.0]}, "compliance.kp_motor[1]"),
    ({"ankle_joints": ["other"]}, "compliance.ankle_joints"),
    ({"alpha": -1}, "compliance.alpha"),
    ({"alpha": "hessian"}, "compliance.alpha"),
    ({"alpha": None}, "compliance.alpha"),
    ({"equilibrium_time": 0.0}, "compliance.equilibrium_time"),
    ({"dofs": [["ank", "knee"]]}, "compliance.dofs"),
    ({"dofs": [["ank", "knee"], ["hip", "toe"]]}, "compliance.dofs[1]"),
    ({"rigid_kp": -1.0}, "compliance.rigid_kp"),
    ({"joint_armature": "0.05"}, "compliance.joint_armature"),
])
def test_bad_compliance_sections_name_the_key(changes, key):
    with pytest.raises(InputError) as err:
        compliance(**changes)
    assert err.value.key == key


def test_reemc_without_compliance_says_so():
    result = compute_run(STS_EXPERIMENT / "robot.yaml", STS_EXPERIMENT / "477_104")
    pis = lyapunov_pis(result)
    assert pis == {
        "lyapunov_status": {
            "type": "string",
            "value": "not available: robot.yaml has no 'compliance' section",
        }
    }


@pytest.fixture(scope="module")
def pushes(tmp_path_factory):
    """MuJoCo pushes of REEM-C with series-elastic legs (simulation.controllers.series_elastic,
    which logs its own V_T and writes its compliance section into robot.yaml), 2.5 s, the push at
    0.6 s for 0.1 s; condition.yaml declares the push as a disturbance window. ``pushes(impulse,
    friction)`` -> run folder (``friction``: the soles' on the floor).
    """
    from simulation.scenarios.push_recovery import Push, run_push

    root, made = tmp_path_factory.mktemp("series_elastic"), {}

    def make(impulse: float, friction: float = 1.0):
        if (impulse, friction) not in made:
            push, run_dir = (
                Push(impulse, "forward", start=0.6),
                root / f"forward_{impulse:g}Ns_mu{friction:g}",
            )
            # at rest >= 1.5 s after 10 N s
            run_push("series-elastic", push, run_dir, duration=2.5, foot_friction=friction)
            made[impulse, friction] = run_dir
        return made[impulse, friction]
    return make


@pytest.fixture(scope="module")
def series_elastic_push(pushes):
    from simulation.controllers.series_elastic import SeriesElasticGains
    from simulation.scene import SceneOptions

    return pushes(10.0), {"kp": SeriesElasticGains().kp, "armature": SceneOptions().armature}


def test_energy_matches_the_simulated_controller(series_elastic_push):
    """V_T from the recorded files alone equals the controller's eq. 10 over the elastic joints (its
    ``lyapunov_energy_elastic`` log, what the compliance section describes) within 1 mJ at every
    frame, settling and push alike (measured 0.44 mJ: the CSV files' 6 significant digits); with
    the rigid joints' terms (PD springs 1/2 K_p q~_R^2, joint armature, gravity -g_d,R^T q~_R with
    g_d,R their measured torques at the equilibrium; ``lyapunov.rigid_energy`` with the section's
    ``rigid_kp`` and ``joint_armature``, the controller's values) it equals the full
    ``lyapunov_energy`` log within 1 mJ too.
    """
    run_dir, rigid = series_elastic_push
    result = compute_run(run_dir / "robot.yaml", run_dir)
    assert lyapunov_pis(result)["lyapunov_status"]["value"].startswith("ok")
    run, robot = result.run, result.robot
    c = robot.config.compliance
    idx = np.array([robot.joint_names.index(j) for j in c.joints])
    q, tau = run.q[:, robot.joint_q_indices[idx]], run.tau[:, idx]
    theta, theta_dot = lyapunov.motor_state(
        q, run.v[:, robot.joint_v_indices[idx]], tau, run.time, c.stiffness
    )
    data = robot.model.createData()
    kinetic = np.array(
        [
            pin.computeKineticEnergy(robot.model, data, qk, vk)
            for qk, vk in zip(run.q, run.v, strict=True)
        ]
    )
    potential = result.quantities.mass * 9.81 * result.quantities.com[:, 2]
    v_t = lyapunov.closed_loop_energy(
        kinetic, theta_dot, q, theta, c, q[0], tau[0], potential, potential[0]
    )
    truth = pd.read_csv(run_dir / "ground_truth.csv", sep=";")
    elastic, full = truth["lyapunov_energy_elastic"].to_numpy(), truth["lyapunov_energy"].to_numpy()
    # the push injects energy, settling removes it
    assert np.ptp(elastic) > 0.15 and np.ptp(full) > 0.4
    np.testing.assert_allclose(v_t, elastic, atol=1e-3)
    others = np.setdiff1d(np.arange(len(robot.joint_names)), idx)
    q_rigid = run.q[:, robot.joint_q_indices[others]] - run.q[0, robot.joint_q_indices[others]]
    rigid_terms = (
        0.5 * rigid["kp"] * np.sum(q_rigid**2, axis=1)
        + 0.5 * rigid["armature"] * np.sum(run.v[:, 6:] ** 2, axis=1)
        - q_rigid @ run.tau[0, others]
    )
    assert np.ptp(rigid_terms) > 0.1
    np.testing.assert_allclose(v_t + rigid_terms, full, atol=1e-3)
    assert (c.rigid_kp, c.joint_armature) == (rigid["kp"], rigid["armature"])
    q_r = run.q[:, robot.joint_q_indices[others]]
    np.testing.assert_allclose(
        lyapunov.rigid_energy(
            q_r, run.v[:, 6:], q_r[0], run.tau[0, others], c.rigid_kp, c.joint_armature
        ),
        rigid_terms,
        atol=1e-9,
    )


def test_alpha_is_required():
    with pytest.raises(InputError, match="required key missing") as err:
        parse_compliance({k: v for k, v in RAW.items() if k != "alpha"})
    assert err.value.key == "compliance.alpha"


def physics_of_the_push(run_dir, evaluated: np.ndarray) -> tuple[str, int]:
    """MuJoCo's truth (ground_truth.csv, condition.yaml) over the ``evaluated`` frames: ``fell``
    (the generator's fall criterion), ``feet tipped`` (a sole on an edge or a corner: at most 2
    contact points with the floor), ``feet slid`` (a sole's contact points travelled more than 10
    mm), else ``stood`` (flat and fixed throughout); and the number of evaluated frames with a sole
    on an edge.
    """
    truth = pd.read_csv(run_dir / "ground_truth.csv", sep=";")
    on_edge = (
        np.minimum(truth["lfoot_contacts"], truth["rfoot_contacts"]).to_numpy() <= 2
    ) & evaluated
    slid = max(truth[f"{s}foot_slip"].sum() for s in "lr") * 0.01  # m: 100 Hz frames
    if yaml.safe_load((run_dir / "condition.yaml").read_text())["outcome"] == "fell":
        return "fell", int(on_edge.sum())
    return ("feet slid" if slid > 0.01 else "feet tipped" if on_edge.any() else "stood"), int(
        on_edge.sum()
    )


def test_the_cop_bound_holds_while_the_feet_stay_flat_and_not_when_they_tip_slide_or_fall(pushes):
    """Eq. 36 from the settled state before the push (detected), outside the push pulse, with V_T of
    the whole controlled robot (rigid joints' PD energy and rotor inertia from robot.yaml: the
    controller's logged ``lyapunov_energy`` within 5 mJ, measured <= 3.1 mJ) and frames off the
    model's premise (feet flat and fixed in double support) counted outside. MuJoCo's truth of the
    series: 10 N s stands on flat feet and recovers; 20 N s tips the feet onto their toes (84 frames
    with <= 2 contact points each, 'moving' at the end); 40 N s falls; 10 N s on a floor of friction
    0.05 slides the feet (~20 mm) and comes to rest there (V_T, the controller's too, then drops to
    -0.27 J: eq. 10 is a Lyapunov function of the fixed-feet model only). The recovered push keeps
    its CoP within the bound in every frame (measured 100 %); each failure scores far below
    (measured 51.7 %, 0.8 %, 2.2 %), and the PI counts the frames the feet tip (every MuJoCo frame
    with a sole on an edge, and <= 6 frames more: the CoP reaching the edge just before the heel
    lifts) or slide.
    """
    scores, physics = {}, {}
    for impulse, friction in ((10.0, 1.0), (20.0, 1.0), (40.0, 1.0), (10.0, 0.05)):
        run_dir = pushes(impulse, friction)
        result = compute_run(run_dir / "robot.yaml", run_dir)
        pis = lyapunov_pis(result)
        status = pis["lyapunov_status"]["value"]
        # the frame of least kinetic energy in the last settled 0.2 s before the push at 0.6 s
        reference = float(status.removeprefix("ok: reference at ").split(" s ")[0])
        assert 0.4 <= reference < 0.6 and "(settled: the last 0.2 s before" in status, status
        assert (
            "11 in condition.yaml disturbance_windows left out" in status
            and "rigid joints' PD energy" in status
        )
        time = result.run.time
        evaluated = (time >= reference - 1e-9) & ~lyapunov.in_windows(time, np.array([[0.6, 0.7]]))
        outcome, on_edge = physics_of_the_push(run_dir, evaluated)
        physics[impulse, friction] = outcome
        scores[outcome] = pis["lyapunov_cop_within_bound_pct"]["value"]
        tipping, sliding = (
            pis["lyapunov_feet_tipping_frames"]["value"],
            pis["lyapunov_feet_sliding_frames"]["value"],
        )
        unloaded = pis["lyapunov_feet_unloaded_frames"]["value"]
        assert on_edge <= tipping + unloaded <= on_edge + 10, (outcome, on_edge, tipping)
        assert (sliding > 100) == (outcome == "feet slid"), (outcome, sliding)
        # J: V_T >= 0 (eq. 10) to the settled state's E_0 while the feet are fixed; sliding feet
        # break it (the controller's own log too: -0.25 J), the model's configuration space has no
        # such motion
        assert (pis["lyapunov_energy_min"]["value"] > -0.005) == (outcome != "feet slid")
        if outcome != "fell":  # after a fall the controller is off: no logged V_T
            logged = pd.read_csv(run_dir / "ground_truth.csv", sep=";")[
                "lyapunov_energy"
            ].to_numpy()
            about_reference = logged - logged[np.argmin(np.abs(time - reference))]
            assert pis["lyapunov_energy_max"]["value"] == pytest.approx(
                about_reference[evaluated].max(), abs=0.005
            )
    assert physics == {
        (10.0, 1.0): "stood",
        (20.0, 1.0): "feet tipped",
        (40.0, 1.0): "fell",
        (10.0, 0.05): "feet slid",
    }
    assert yaml.safe_load((pushes(10.0) / "condition.yaml").read_text())["outcome"] == "recovered"
    recovered = scores.pop("stood")
    assert recovered >= 90.0 and recovered > max(scores.values()), (recovered, scores)


def test_alpha_from_the_model_is_the_generators_at_the_settled_state(pushes, tmp_path):
    """``alpha: model``: the sagittal gravity Hessian at the PI's reference (the settled state, a
    fraction of a mm below the generator's q_d) is the generator's 876.0 N m/rad within 1 %.
    """
    run_dir = pushes(10.0)
    doc = yaml.safe_load((run_dir / "robot.yaml").read_text())
    doc["compliance"]["alpha"] = "model"
    shutil.copy(run_dir / doc["robotmodel"], tmp_path)
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(doc))
    status = lyapunov_pis(compute_run(tmp_path / "robot.yaml", run_dir))["lyapunov_status"]["value"]
    alpha = float(re.search(r"alpha from the model \(.*\): ([0-9.]+) N m/rad", status).group(1))
    assert alpha == pytest.approx(876.0, rel=0.01)

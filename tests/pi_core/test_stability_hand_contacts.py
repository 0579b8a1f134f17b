"""Hand contacts in the wrench-cone margin: an analytic wall push, activation from condition.yaml,
and the generated table push (MuJoCo), whose robot.yaml and condition.yaml declare the contacts
the simulator has and whose hands hold what the feet alone cannot.
"""

from __future__ import annotations

import dataclasses
import shutil
import sys

import numpy as np
import pandas as pd
import pytest
import yaml
from helpers.data import (
    REEMC_ROBOT_YAML,
    SAMPLE_DATA,
    STS_EXPERIMENT,
    module_experiment_without_ext_wrench,
)

from pi_algorithms.cli import main
from pi_algorithms.errors import InputError
from pi_algorithms.ingest import load_robot_config, read_run
from pi_algorithms.model import RobotModel
from pi_algorithms.outputs import read_pi
from pi_algorithms.pipeline import compute_run
from pi_algorithms.stability.contacts import (
    active_contacts,
    frame_placements,
    hand_contact_frames,
    hand_track,
)
from pi_algorithms.stability.programs import contact_margin, wrench_cone_pis
from pi_algorithms.stability.wrench_cone import (
    Contact,
    cone_margin,
    contact_wrench_cone,
    face_distances,
    gravito_inertial_wrench,
    margin_over_frames,
)

G = np.array([0.0, 0.0, -9.81])
M = 60.0  # kg
X, Y, MU = 0.0775, 0.053, 0.7  # sole half length / width (m), feet friction
WALL_X, HAND_Z, MU_HAND = 0.5, 1.2, 0.01  # wall in front (m), hand height (m), hand friction
FEET = [Contact.rectangle([0.0, dy, 0.0], np.eye(3), X, Y, MU) for dy in (0.1, -0.1)]
HANDS = [Contact.point([WALL_X, dy, HAND_Z], (-1.0, 0.0, 0.0), MU_HAND) for dy in (0.25, -0.25)]


def static_margins(com_x: np.ndarray, contacts: list[Contact]) -> np.ndarray:
    """Cone margins (N) of a robot standing still with its CoM at (com_x, 0, 0.9)."""
    com = np.column_stack([com_x, np.zeros_like(com_x), np.full_like(com_x, 0.9)])
    zeros = np.zeros_like(com)
    return margin_over_frames(M, com, zeros, zeros, [contacts] * len(com), G).margin


def test_wall_push_extends_the_balanced_com_range_to_the_analytic_bounds():
    """Static equilibrium with feet (friction mu) and a wall the hands push on (friction mu_h, it
    cannot pull): the CoM may lie from the heel -X (no wall force) to the lean where the feet's
    friction and the toe bind, x = (X + mu H - x_w mu_h mu) / (1 - mu_h mu) (moments about the
    y axis, the hands' friction pulling them down). The feet alone: [-X, X]. The cone comes from the
    canonical geometry (corners to 1 mm, rotation vectors to 3 mrad: ``wrench_cone``), which moves
    these bounds by up to 0.5 mm: probed at 1.5 mm.
    """
    upper = (X + MU * HAND_Z - WALL_X * MU_HAND * MU) / (1.0 - MU_HAND * MU)
    eps = 1.5e-3
    probes = np.array([-X - eps, -X + eps, X - eps, X + eps, upper - eps, upper + eps])
    np.testing.assert_array_equal(
        static_margins(probes, FEET) > 0, [False, True, True, False, False, False]
    )
    np.testing.assert_array_equal(
        static_margins(probes, FEET + HANDS) > 0, [False, True, True, True, True, False]
    )


def test_wall_push_with_known_hand_force_leaves_the_feet_a_pure_vertical_load():
    """Leaning forward by H 2F / (m g) with the wall pushing each hand back with F: the feet alone
    cannot balance the gravito-inertial wrench, feet + hands can, and what remains once the known
    hand wrench is taken away is a force through the feet's centre, inside their cone.
    """
    force = 50.0  # N per hand
    com_x = HAND_Z * 2 * force / (M * 9.81)
    point = np.zeros(3)
    w_c = -gravito_inertial_wrench(
        M, [[com_x, 0.0, 0.9]], [[0.0, 0.0, 0.0]], [[0.0, 0.0, 0.0]], point, G
    )[0]
    hand_wrench = sum(np.concatenate([f, np.cross(c.corners[0] - point, f)])
                      for c, f in zip(HANDS, [np.array([-force, 0.0, 0.0])] * 2, strict=True))
    np.testing.assert_allclose(w_c - hand_wrench, [2 * force, 0, M * 9.81, 0, 0, 0], atol=1e-9)

    def margin(contacts, wrench):
        return cone_margin(face_distances(contact_wrench_cone(contacts, point), wrench)).margin[0]

    assert margin(FEET, w_c) < 0 < margin(FEET + HANDS, w_c)
    assert margin(FEET, w_c - hand_wrench) > 0


def test_adding_contacts_never_lowers_the_margin_at_the_same_point():
    """The feet's cone lies in the cone of feet + hands: at one reference point every wrench keeps
    at least its distance to the boundary.
    """
    rng = np.random.default_rng(3)
    point = np.array([0.0, 0.0, 0.0])
    wrenches = np.column_stack([rng.normal(0, 100, (200, 2)), np.full(200, M * 9.81),
                                rng.normal(0, 60, (200, 2)), rng.normal(0, 10, 200)])
    feet = cone_margin(face_distances(contact_wrench_cone(FEET, point), wrenches)).margin
    both = cone_margin(face_distances(contact_wrench_cone(FEET + HANDS, point), wrenches)).margin
    inside = feet > 0
    assert 20 < inside.sum() < 180 and np.sum(~inside & (both > 0)) > 10
    assert np.all(both[inside] >= feet[inside] - 1e-9)


def test_contacts_that_hold_any_wrench_have_an_unbounded_margin():
    """Hands pressing on two opposite walls plus the feet span the whole wrench space: no face."""
    wedged = FEET + [Contact.point([0.5, 0.0, 1.0], (-1.0, 0.0, 0.0), 0.5),
                     Contact.point([-0.5, 0.0, 1.0], (1.0, 0.0, 0.0), 0.5)]
    assert contact_wrench_cone(wedged, np.zeros(3)).shape == (0, 6)
    m = static_margins(np.array([2.0, -2.0]), wedged)
    assert np.all(m == np.inf)


def test_declared_palm_rectangle_turns_with_its_frame(tmp_path):
    """robot.yaml palm: normal +x of the hand frame, so the contact x axis is the frame's y; with
    the frame yawed by 90 deg the normal points along world y and the corners lie +-half sizes
    around.
    """
    doc = yaml.safe_load(REEMC_ROBOT_YAML.read_text())
    doc["hand_contacts"] = [
        {
            "frame": "hand_left_mrl_link",
            "type": "rectangle",
            "point": [0.0, 0.0, 0.1],
            "normal": [1.0, 0.0, 0.0],
            "half_size": [0.05, 0.02],
            "friction": 0.3,
        }
    ]
    shutil.copy(STS_EXPERIMENT / "reemc_identified.urdf", tmp_path)
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(doc))
    spec = load_robot_config(tmp_path / "robot.yaml").hand_contacts[0]
    yaw = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # world_R_frame
    frame_origin = np.array([0.3, 0.2, 0.9])
    one = np.array([True])
    palm = hand_track(spec, 1, np.flatnonzero(one), (frame_origin + yaw @ spec.point)[None], yaw[None],
                      0.7, one).contact(0)
    # frame x turned to world y
    np.testing.assert_allclose(palm.rotation[:, 2], [0, 1, 0], atol=1e-12)
    # frame y turned to world -x
    np.testing.assert_allclose(palm.rotation[:, 0], [-1, 0, 0], atol=1e-12)
    centre = frame_origin + [0.0, 0.0, 0.1]
    offsets = palm.corners - centre
    np.testing.assert_allclose(np.sort(np.abs(offsets), axis=0), [[0.05, 0, 0.02]] * 4, atol=1e-12)
    assert palm.friction == 0.3 and len(palm.corners) == 4


# -- robot.yaml hand_contacts + condition.yaml of the generated table push ----------------------

PUSH = SAMPLE_DATA / "generated" / "heavy_interaction" / "push"


@pytest.fixture(scope="module", autouse=True)
def _without_ext_wrench(tmp_path_factory):
    """The hand-contact and payload models apply without ext_wrench.csv: the runs without it."""
    with module_experiment_without_ext_wrench(sys.modules[__name__], "PUSH", tmp_path_factory):
        yield


HAND_FRAMES = ["hand_left_mrl_link", "hand_right_mrl_link"]
#: the scene's hand spheres (simulation.scene.SceneOptions.hand_radius, m) touch the table at +x
HAND_RADIUS = 0.04
#: MuJoCo's friction of the hand-table pair: the larger of the geoms' (hand sphere 1.0, table 0.8)
MU_TABLE = 1.0


@pytest.fixture(scope="module")
def feet_only_robot_yaml(tmp_path_factory):
    """The generated experiment's robot.yaml without its hand_contacts."""
    folder = tmp_path_factory.mktemp("feet_only")
    shutil.copy(PUSH / "reemc_identified.urdf", folder)
    doc = yaml.safe_load((PUSH / "robot.yaml").read_text())
    del doc["hand_contacts"]
    (folder / "robot.yaml").write_text(yaml.safe_dump(doc))
    return folder / "robot.yaml"


def measured_hand_force(run_dir) -> np.ndarray:
    """|force| (N,) N the table applies to both hands (the simulator's ground truth)."""
    truth = pd.read_csv(run_dir / "ground_truth.csv", sep=";")
    return sum(
        np.linalg.norm(truth[[f"{s}hand_f{a}" for a in "xyz"]].to_numpy(), axis=1) for s in "lr"
    )


def test_generated_push_declares_the_contacts_the_simulator_has():
    """robot.yaml: a point at the front of each hand sphere, normal -x (the table pushes back), the
    pair's MuJoCo friction; condition.yaml: the hand contacts are active exactly from the first to
    the last frame where the table's measured force on the hands exceeds 5 N (at 80 N per hand the
    hands bounce off the table for 30 ms in between).
    """
    robot = RobotModel.from_config(PUSH / "robot.yaml")
    assert [h.frame for h in robot.config.hand_contacts] == HAND_FRAMES
    assert all(h.half_size is None and h.friction == MU_TABLE for h in robot.config.hand_contacts)
    for name in ("push_20N", "push_80N"):
        result = compute_run(robot, PUSH / name)
        active = active_contacts(result)
        touching = np.flatnonzero(measured_hand_force(PUSH / name) > 5.0)
        window = np.zeros_like(active.hands)
        window[touching[0]:touching[-1] + 1] = True
        np.testing.assert_array_equal(active.hands, window)
        k = int(np.argmax(active.hands))
        positions, _ = frame_placements(result.robot, result.run.q[k:k + 1], HAND_FRAMES)
        for hand, p in zip(active.per_frame[k][-2:], positions[0], strict=True):
            # the hand barely turns
            np.testing.assert_allclose(hand.corners[0], p + [HAND_RADIUS, 0, 0], atol=2e-3)
            np.testing.assert_allclose(hand.rotation[:, 2], [-1, 0, 0], atol=0.05)


def test_run_pi_keeps_the_survived_push_inside_the_cone_while_the_hands_push(tmp_path):
    """``run_pi wrench_cone_margin`` on every run the generator says survived: 100 % inside, with
    the hand contacts in the frames the MuJoCo table holds the hands (> 5 N), each of them inside.
    """
    summary = yaml.safe_load((PUSH / "summary.yaml").read_text())
    survived = [r["run"] for r in summary["runs"] if r["success"]]
    assert survived == ["push_20N"]
    for name in survived:
        run_dir, out = PUSH / name, tmp_path / name
        inputs = [*(run_dir / f"{n}.csv" for n in ("pos", "vel", "acc", "trq", "ftl", "ftr")),
                  run_dir / "condition.yaml", PUSH / "robot.yaml", PUSH / "reemc_identified.urdf"]
        assert main(["run_pi", "wrench_cone_margin", *map(str, inputs), str(out)]) == 0
        held = measured_hand_force(run_dir) > 5.0
        assert read_pi(out / "cwc_inside_pct.yaml")["value"] == 100.0
        assert read_pi(out / "cwc_margin_min.yaml")["value"] > 15.0
        assert (f"hand contacts (condition.yaml hand_contact_start) in {held.sum()} frames"
                in read_pi(out / "cwc_notes.yaml")["value"])
        margin, _ = contact_margin(compute_run(PUSH / "robot.yaml", run_dir))
        assert held.sum() == 191 and margin.margin[held].min() > 60.0  # measured 77 N


def test_table_push_hands_hold_what_the_feet_cannot(feet_only_robot_yaml):
    """push_80N (the robot falls): while the table pushes the hands (> 5 N measured) and the robot
    is still up (CoM above 0.9 of its start height), the feet alone are outside the cone in many
    frames (measured 13 of 69); with the declared hand contacts all but one such frame are inside
    (one at -40 N while the hands bounce off the table at up to 350 N).
    """
    result = compute_run(PUSH / "robot.yaml", PUSH / "push_80N")
    margin, active = contact_margin(result)
    feet_only = contact_margin(compute_run(feet_only_robot_yaml, PUSH / "push_80N"))[0].margin
    com_z = result.quantities.com[:, 2]
    held = active.hands & (measured_hand_force(PUSH / "push_80N") > 5.0) & (com_z > 0.9 * com_z[0])
    assert held.sum() > 50 and (feet_only[held] < 0).sum() >= 10
    # one frame of -40 N as the hands bounce (350 N)
    assert (margin.margin[held] > 1.0).sum() >= held.sum() - 1
    # before the hands touch: the same contacts, the same cones
    before = slice(0, int(np.argmax(active.hands)))
    np.testing.assert_array_equal(margin.margin[before], feet_only[before])


def test_declared_contacts_kept_after_the_fall_hold_any_wrench():
    """Without hand_contact_end the contacts stay declared after the hands leave the table: falling
    (CoM below 96 % of its start height; the run ends 0.3 s after the fall is detected), their
    frame-fixed normals point down and sideways and with the feet span every wrench (no face,
    margin +inf), which the PIs leave out of min and mean.
    """
    result = compute_run(PUSH / "robot.yaml", PUSH / "push_80N")
    condition = {k: v for k, v in result.run.condition.items() if k != "hand_contact_end"}
    result = dataclasses.replace(result, run=dataclasses.replace(result.run, condition=condition))
    margin, _ = contact_margin(result)
    com_z = result.quantities.com[:, 2]
    unbounded = np.isposinf(margin.margin)
    assert unbounded.sum() > 5 and com_z[unbounded].max() < 0.96 * com_z[0]  # measured 95.6 %
    pis = wrench_cone_pis(result)
    assert f"{unbounded.sum()} frames whose contacts hold any wrench" in pis["cwc_notes"]["value"]
    assert pis["cwc_margin_min"]["value"] == pytest.approx(np.min(margin.margin[~unbounded]))
    assert np.isfinite(pis["cwc_margin_mean"]["value"])


def test_hand_contact_window_from_condition_keys():
    run = read_run(PUSH / "push_20N", RobotModel.from_config(PUSH / "robot.yaml"))

    def window(**condition):
        return hand_contact_frames(dataclasses.replace(run, condition=condition))

    active, note = window(
        task="table_push", load_time=1.0, hand_contact_start=2.0, hand_contact_end=2.5
    )
    np.testing.assert_array_equal(active, (run.time >= 2.0) & (run.time <= 2.5))
    assert "hand_contact_start" in note
    active, note = window(task="table_push", load_time=1.5)  # without the keys: from load_time
    np.testing.assert_array_equal(active, run.time >= 1.5)
    assert "task table_push: from condition.yaml load_time" in note
    for condition in ({"task": "payload_lift", "load_time": 1.0}, {"task": "table_push"}, {}):
        active, note = window(**condition)
        assert not active.any() and "inactive" in note
    with pytest.raises(InputError) as err:
        window(hand_contact_start="soon")
    assert err.value.key == "hand_contact_start"

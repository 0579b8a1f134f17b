"""Contact wrench cone: closed form vs double description, analytic margins, ZMP-BoS sign
agreement.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml
from helpers.data import REEMC_ROBOT_YAML, SAMPLE_DATA, STS_EXPERIMENT, STS_TRIALS
from scipy.optimize import nnls
from scipy.spatial.transform import Rotation

from pi_algorithms.ingest import find_run_files
from pi_algorithms.metrics import signed_distance_to_hull, zmp_on_plane
from pi_algorithms.pipeline import compute_run
from pi_algorithms.programs import load_result
from pi_algorithms.stability import wrench_cone
from pi_algorithms.stability.contacts import frame_placements
from pi_algorithms.stability.programs import contact_margin, wrench_cone_pis
from pi_algorithms.stability.wrench_cone import (
    Contact,
    cone_margin,
    contact_wrench_cone,
    face_distances,
    gravito_inertial_wrench,
    margin_over_frames,
    normalize_rows,
    rectangle_face_matrix,
    wrench_transform,
)

G = np.array([0.0, 0.0, -9.81])
X, Y, MU = 0.0775, 0.053, 0.7  # REEM-C usable sole half sizes (15.5 x 10.6 cm)


def rectangle_cone_at(
    contact_centre, rotation, half_length, half_width, friction, point
) -> np.ndarray:
    """Unit-row face matrix (16, 6) of one rectangle for world wrenches taken at ``point``."""
    local = rectangle_face_matrix(half_length, half_width, friction)
    return normalize_rows(local @ wrench_transform(rotation, contact_centre, point))


def same_faces(a: np.ndarray, b: np.ndarray) -> bool:
    """Both unit-row matrices hold the same set of rows."""
    return (
        a.shape == b.shape
        and np.allclose((a @ b.T).max(axis=1), 1.0)
        and np.allclose((b @ a.T).max(axis=1), 1.0)
    )


def feet(dy: float = 0.1, yaw_deg: float = 0.0, dz: float = 0.0) -> list[Contact]:
    right = Rotation.from_euler("z", yaw_deg, degrees=True).as_matrix()
    return [Contact.rectangle([0, dy, 0], np.eye(3), X, Y, MU),
            Contact.rectangle([0, -dy, dz], right, X, Y, MU)]


def test_closed_form_equals_double_description_for_a_placed_rectangle():
    rot = Rotation.from_euler("xyz", [0.1, -0.2, 0.7]).as_matrix()
    centre, point = np.array([0.3, -0.1, 0.05]), np.array([0.1, 0.2, 0.9])
    closed = rectangle_cone_at(centre, rot, X, Y, MU, point)
    hull = contact_wrench_cone([Contact.rectangle(centre, rot, X, Y, MU)], point)
    assert closed.shape == (16, 6)
    assert same_faces(closed, hull)


def test_face_counts_of_two_feet():
    assert contact_wrench_cone(feet(), np.zeros(3)).shape[0] == 16  # REFERENCE.md §4
    assert contact_wrench_cone(feet(yaw_deg=20.0), np.zeros(3)).shape[0] > 100


@pytest.mark.parametrize("contacts", [
    feet(), feet(yaw_deg=20.0, dz=0.004),
    feet() + [Contact.point(np.array([-0.1, y, 0.48]), (0.0, 0.0, 1.0), MU) for y in (0.08, -0.07)],
], ids=["feet", "yawed", "feet_and_seat"])
def test_section_hull_and_hull_through_the_origin_give_the_same_faces(contacts):
    rays = wrench_cone.normalize_rows(
        np.vstack([c.generators(np.array([0.02, 0.0, 0.8])) for c in contacts])
    )
    section = wrench_cone._faces_of_section(rays)
    assert section is not None  # every ray carries weight: the fast path is taken
    unique = [wrench_cone._unique_rows(wrench_cone.normalize_rows(f))
              for f in (section, wrench_cone._faces_through_origin(rays))]
    assert same_faces(*unique)


def test_degenerate_cone_is_an_error():
    point_contact = Contact.point(np.zeros(3), (0.0, 0.0, 1.0), MU)  # a 3-D cone in wrench space
    with pytest.raises(ValueError, match="degenerate"):
        contact_wrench_cone([point_contact], np.array([0.0, 0.0, 0.8]))


def test_generators_are_inside_and_random_wrenches_agree_with_conic_combinations():
    contacts = feet(yaw_deg=15.0, dz=0.01)
    point = np.array([0.02, 0.0, 0.8])
    faces = contact_wrench_cone(contacts, point)
    gens = np.vstack([c.generators(point) for c in contacts])
    assert np.all(faces @ gens.T <= 1e-9)
    rng = np.random.default_rng(0)
    for w in rng.normal(size=(40, 6)) * [30, 30, 0, 10, 10, 5] + [0, 0, 700, 0, 0, 0]:
        _, residual = nnls(gens.T, w)  # w = sum of generators with >= 0 weights?
        inside = bool(np.all(faces @ w <= 1e-9))
        assert inside == (residual < 1e-6 * np.linalg.norm(w))


def test_static_margin_of_one_rectangle_is_the_nearest_face():
    m, centre = 60.0, np.zeros(3)
    w_c = -gravito_inertial_wrench(
        m, [[0.0, 0.0, 0.8]], [[0.0, 0.0, 0.0]], [[0.0, 0.0, 0.0]], centre, G
    )
    assert np.allclose(w_c, [[0, 0, m * 9.81, 0, 0, 0]])
    faces = rectangle_cone_at(centre, np.eye(3), X, Y, MU, centre)
    d = face_distances(faces, w_c)[0]
    fz = m * 9.81
    expected = {  # |A_i w| / |A_i| for each row family of Caron et al.
        "friction": MU * fz / np.sqrt(1 + MU**2),
        "cop_y": Y * fz / np.sqrt(1 + Y**2),
        "cop_x": X * fz / np.sqrt(1 + X**2),
        "yaw": (X + Y) * MU * fz / np.sqrt(X**2 + Y**2 + ((X + Y) * MU) ** 2 + 2 * MU**2 + 1),
    }
    assert np.allclose(np.sort(d), np.sort([expected["friction"]] * 4 + [expected["cop_y"]] * 2
                                           + [expected["cop_x"]] * 2 + [expected["yaw"]] * 8))
    margin = cone_margin(d[None])
    assert margin.margin[0] == pytest.approx(min(expected.values()))
    assert margin.potential[0] == pytest.approx(np.sum(1.0 / d))
    assert margin.percent_inside == 100.0


def test_cone_margin_sign_agrees_with_zmp_bos_distance_frame_by_frame():
    """Coplanar feet, CoM sweeping across and out of the BoS, no friction limit reached."""
    m, n = 70.0, 400
    t = np.linspace(0.0, 2.0, n)
    com = np.column_stack(
        [0.08 * np.sin(2.0 * t), 0.1 * np.sin(3.1 * t + 0.5), 0.8 + 0.02 * np.sin(5 * t)]
    )
    com_acc = np.column_stack(
        [-0.32 * np.sin(2.0 * t), -0.961 * np.sin(3.1 * t + 0.5), -0.5 * np.sin(5 * t)]
    )
    d_l = np.zeros((n, 3))
    contacts = feet(dy=0.1)
    margin = margin_over_frames(m, com, com_acc, d_l, [contacts] * n, G).margin

    zmp = zmp_on_plane(com, com_acc, d_l, m, G, np.zeros(3), np.array([0.0, 0.0, 1.0]))
    corners = np.vstack([c.corners for c in contacts])[:, :2]
    d_bos = signed_distance_to_hull(zmp[:, :2], corners)
    clear = np.abs(d_bos) > 1e-3
    assert clear.sum() > 0.9 * n and (d_bos < -1e-3).sum() > 50 and (d_bos > 1e-3).sum() > 50
    np.testing.assert_array_equal(np.sign(margin[clear]), np.sign(d_bos[clear]))


def test_frames_without_contact_and_moving_feet():
    m, n = 50.0, 6
    com = np.tile([0.0, 0.0, 0.7], (n, 1))
    zeros = np.zeros((n, 3))
    walking = (
        [feet(dy=0.1)] * 2
        + [[]]
        + [
            [
                Contact.rectangle(c.corners.mean(axis=0) + [0.3, 0.0, 0.0], c.rotation, X, Y, MU)
                for c in feet(dy=0.1)
            ]
        ]
        * 3
    )
    com[3:, 0] = 0.3  # the robot moved with its feet: same margin as before
    result = margin_over_frames(m, com, zeros, zeros, walking, G)
    assert np.isnan(result.margin[2]) and not result.inside[2]
    assert np.allclose(result.margin[[0, 1, 3, 4, 5]], result.margin[0])
    assert result.margin[0] > 0


GENERATED_P1 = SAMPLE_DATA / "generated" / "sit_to_stand_P1"


def generated_robot_yaml(folder, **changes):
    """The generated experiment's robot.yaml with ``changes`` (None removes a key), in
    ``folder``.
    """
    if not GENERATED_P1.is_dir():
        pytest.skip("sample_data/generated/sit_to_stand_P1 not generated")
    shutil.copy(GENERATED_P1 / "reemc_identified.urdf", folder)
    doc = yaml.safe_load((GENERATED_P1 / "robot.yaml").read_text())
    doc.update(changes)
    (folder / "robot.yaml").write_text(
        yaml.safe_dump({k: v for k, v in doc.items() if v is not None})
    )
    return folder / "robot.yaml"


@pytest.fixture(scope="module")
def seated_robot_yaml(tmp_path_factory):
    """The generated experiment's robot.yaml with the simulator's seat contacts and friction."""
    seat = {"frames": ["leg_left_3_link", "leg_right_3_link"], "point": [0.11, 0.09, 0.0]}
    return generated_robot_yaml(tmp_path_factory.mktemp("seated"), chair_contact=seat,
                                friction=0.8)  # simulation.scene default


def test_simulated_sit_to_stand_stays_in_the_cone_with_the_chair(seated_robot_yaml, tmp_path):
    """MuJoCo held the robot on chair + feet, so its contact wrench is inside the cone while
    seated.
    """
    stood = wrench_cone_pis(compute_run(seated_robot_yaml, GENERATED_P1 / "P1_120_rep1"))
    assert "37 seated frames with the chair contacts" in stood["cwc_notes"]["value"]
    assert stood["cwc_inside_pct"]["value"] >= 99.0
    no_seat = generated_robot_yaml(tmp_path, chair_contact=None)
    without = wrench_cone_pis(compute_run(no_seat, GENERATED_P1 / "P1_120_rep1"))
    assert "left out" in without["cwc_notes"]["value"]
    # fell forward
    fell = wrench_cone_pis(compute_run(seated_robot_yaml, GENERATED_P1 / "P1_090_rep1"))
    # the fall's airborne frames are left out of the cone (no contact force): 96 % of the rest
    # inside
    assert fell["cwc_inside_pct"]["value"] < stood["cwc_inside_pct"]["value"] - 2.0
    assert fell["cwc_margin_min"]["value"] < 0


@pytest.mark.parametrize("trial", STS_TRIALS)
def test_real_trials_seated_frames_are_inside_the_cone_with_the_sample_seat_contact(trial):
    """The sample robot.yaml's chair_contact lies at the trial's chair height and ankle distance
    (condition.yaml, % of knee height) and the seated frames (the chair carries load) are inside the
    cone of feet + seat, as a robot sitting still must be.
    """
    result = load_result({**find_run_files(STS_EXPERIMENT / trial), "robot": REEMC_ROBOT_YAML})
    knee, condition = result.robot.knee_height, result.run.condition
    spec = result.robot.config.chair_contact
    positions, rotations = frame_placements(result.robot, result.run.q[:1], list(spec.frames))
    # (2, 3): left and right thigh at frame 0 (seated)
    seat = positions[0] + rotations[0] @ spec.point
    ankle_x = result.quantities.foot_position["l"][0, 0]
    np.testing.assert_allclose(seat[:, 2], knee * condition["chair_height_pct"] / 100, atol=0.005)
    np.testing.assert_allclose(
        ankle_x - seat[:, 0], knee * condition["foot_position_pct"] / 100, atol=0.005
    )
    margin, active = contact_margin(result)
    seated, notes = active.seated, active.notes
    assert (
        seated.sum() > 500
        and f"{seated.sum()} seated frames with the chair contacts" in "; ".join(notes)
    )
    assert margin.inside[seated].all() and np.min(margin.margin[seated]) > 80.0  # N
    assert np.isfinite(margin.margin).all() and margin.inside.all()  # after seat-off too


# -- cones shared between frames: the canonical geometry -----------------------------------------

def exact_margins(result, frames):
    """Margins (N) of ``frames`` from each one's own exact contacts (one hull per frame), and the
    inputs of ``rounding_bound``: the contact force along z (N) and the corners' reach (m).
    """
    fq = result.quantities
    active = contact_margin(result)[1].per_frame
    margins, normal, reach = [], [], []
    for k in frames:
        corners = np.vstack([c.corners for c in active[k]])
        centre = corners.mean(axis=0)
        w = -gravito_inertial_wrench(
            fq.mass,
            fq.com[k : k + 1],
            fq.com_acc[k : k + 1],
            fq.ang_mom_rate[k : k + 1],
            centre,
            result.robot.config.gravity,
        )
        margins.append(
            cone_margin(face_distances(contact_wrench_cone(active[k], centre), w)).margin[0]
        )
        normal.append(w[0, 2])
        reach.append(np.linalg.norm(corners - centre, axis=1).max())
    return np.array(margins), np.array(normal), np.array(reach)


def test_a_frames_margin_does_not_depend_on_the_frames_sharing_its_cone():
    """The hyon 40 N s push (the robot falls, feet on edge): with the first member's exact geometry
    as the shared cone, frame 219 changed by 92 N with the frames beside it. Now every frame
    computed alone, or among the run's frames in reverse order, gets the same margin.
    """
    result = compute_run(SAMPLE_DATA / "generated" / "push_recovery" / "hyon" / "robot.yaml",
                         SAMPLE_DATA / "generated" / "push_recovery" / "hyon" / "forward_40Ns")
    fq, active = result.quantities, contact_margin(result)[1]
    contacts, g = active.per_frame, result.robot.config.gravity

    def margins(order):
        return margin_over_frames(fq.mass, fq.com[order], fq.com_acc[order], fq.ang_mom_rate[order],
                                  [contacts[k] for k in order], g).margin

    n = result.run.n_frames
    together = margins(np.arange(n))
    np.testing.assert_allclose(margins(np.arange(n)[::-1])[::-1], together, rtol=0, atol=1e-9)
    alone = np.array([margins(np.array([k]))[0] for k in range(n)])
    # N; round-off of batched products
    np.testing.assert_allclose(alone, together, rtol=0, atol=1e-9)
    # it falls; the frames of the fall without contact force (free fall) are the only ones left out
    np.testing.assert_array_equal(np.isnan(together), active.no_force)
    assert (together < 0).sum() > 20 and active.no_force.sum() < 0.1 * n


@pytest.mark.parametrize("trial", STS_TRIALS)
def test_canonical_geometry_changes_inside_margins_by_less_than_the_bound(trial):
    """Real REEM-C trial (feet + seat, normals vertical): every 3rd frame's margin from its own
    exact contacts and from the canonical geometry differ by less than ``rounding_bound`` (~0.55 %
    of the normal force); the measured change (<= 0.37 N) is ~10x below it (>= 4.0 N).
    """
    result = load_result({**find_run_files(STS_EXPERIMENT / trial), "robot": REEMC_ROBOT_YAML})
    frames = np.arange(0, result.run.n_frames, 3)
    canonical = contact_margin(result)[0].margin[frames]
    exact, normal, reach = exact_margins(result, frames)
    assert (exact > 0).all() and (canonical > 0).all()
    bound = wrench_cone.rounding_bound(normal, np.maximum(exact, canonical), MU, reach)
    change = np.abs(canonical - exact)
    assert np.all(change < bound)
    assert change.max() < 0.6 and 3.0 < bound.min()  # N

"""RobotModel: Pinocchio free-flyer model, feet, soles, usable base of support, limits."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers.data import REEMC_ROBOT_YAML
from helpers.trials import write_robot

from pi_algorithms.errors import InputError
from pi_algorithms.ingest import load_robot_config
from pi_algorithms.model import RobotModel


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel.from_config(REEMC_ROBOT_YAML)


def test_model_dimensions_and_mass(robot):
    assert (robot.nq, robot.nv, len(robot.joint_names)) == (37, 36, 30)
    assert robot.model_mass == pytest.approx(77.59998, abs=1e-5)
    assert robot.config.mass == 77.5 and robot.leg_length == 0.85853 and robot.knee_height == 0.415
    # index maps agree with Pinocchio's own joint table
    for name, iq, iv in zip(
        robot.joint_names, robot.joint_q_indices, robot.joint_v_indices, strict=True
    ):
        joint = robot.model.joints[robot.model.getJointId(name)]
        assert (joint.idx_q, joint.idx_v) == (iq, iv)


def test_effort_limits_from_urdf(robot):
    legs = dict(zip(robot.joint_names, robot.effort_limit, strict=True))
    assert [legs[f"leg_left_{k}_joint"] for k in range(1, 7)] == [42.7, 64, 55.7, 138.3, 80.9, 64]
    # torso/arm/head: REEM-C's (PAL reemc_description), no longer 300 N m placeholders
    assert [legs[f"arm_right_{k}_joint"] for k in range(1, 8)] == [
        44.64,
        22.32,
        17.86,
        17.86,
        3,
        6.6,
        6.6,
    ]
    assert (legs["torso_2_joint"], legs["head_1_joint"], legs["head_2_joint"]) == (44.64, 3.4, 3.26)


def test_foot_joint_means_child_link_and_frames_resolve(robot):
    frames = robot.model.frames
    assert frames[robot.foot_frames["l"]].name == "leg_left_6_link"
    assert frames[robot.foot_frames["r"]].name == "leg_right_6_link"
    assert frames[robot.wrench_frames["l"]].name == "left_sole_link"
    # the sole frame sits at sole_pos in the foot frame, z up when the foot is flat
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, pin.neutral(robot.model))
    foot, sole = data.oMf[robot.foot_frames["l"]], data.oMf[robot.wrench_frames["l"]]
    np.testing.assert_allclose(foot.actInv(sole.translation), robot.config.sole_pos, atol=1e-9)


def test_foot_given_as_frame_name(tmp_path):
    robot = RobotModel.from_config(write_robot(tmp_path, foot_l="left_sole_link"))
    assert robot.model.frames[robot.foot_frames["l"]].name == "left_sole_link"


def test_unknown_foot_name_names_the_key(tmp_path):
    with pytest.raises(InputError) as err:
        RobotModel.from_config(write_robot(tmp_path, foot_r="no_such_joint"))
    assert err.value.key == "foot_r" and "no_such_joint" in err.value.message


def _area(points: np.ndarray) -> float:
    x, y = points[:, 0], points[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1)))


def test_usable_bos_scaled_or_explicit(tmp_path, robot):
    # full sole: 21 x 14 cm (foot frame y, z span the sole plane x = 0.12)
    assert _area(robot.sole_polygons["l"][:, 1:]) == pytest.approx(0.21 * 0.14)
    full_soles = {"bos_polygon_l": None, "bos_polygon_r": None}  # the sample robot.yaml has both
    scaled = RobotModel.from_config(write_robot(tmp_path, bos_scale=0.75, **full_soles))
    assert _area(scaled.bos_polygons["l"][:, 1:]) == pytest.approx(0.75**2 * 0.21 * 0.14)
    np.testing.assert_allclose(scaled.bos_polygons["l"].mean(0), robot.sole_polygons["l"].mean(0))
    usable = [[0.12, 0.053, -0.0775], [0.12, 0.053, 0.0775], [0.12, -0.053, 0.0775],
              [0.12, -0.053, -0.0775]]
    explicit = RobotModel.from_config(
        write_robot(tmp_path, bos_polygon_l=None, bos_polygon_r=usable)
    )
    assert _area(explicit.bos_polygons["r"][:, 1:]) == pytest.approx(0.155 * 0.106)
    np.testing.assert_allclose(explicit.bos_polygons["l"], robot.sole_polygons["l"], atol=1e-15)


def test_urdf_override(tmp_path):
    path = write_robot(tmp_path, robotmodel="missing.urdf")
    cfg = load_robot_config(path, urdf_path=tmp_path / "reemc_identified.urdf")
    assert cfg.urdf_path.name == "reemc_identified.urdf"


@pytest.mark.parametrize(
    "changes, key",
    [
        ({"sts_joints": ["leg_left_4_joint", "knee"]}, "sts_joints[1]"),
        (
            {"chair_contact": {"frames": ["leg_left_3_link", "thigh"], "point": [0, 0, 0]}},
            "chair_contact.frames[1]",
        ),
        (
            {"hand_contacts": [{"frame": "hand_left_mrl_link"}, {"frame": "palm"}]},
            "hand_contacts[1].frame",
        ),
        (
            {
                "compliance": {
                    "joints": ["leg_left_4_joint", "ankle"],
                    "stiffness": 1,
                    "motor_inertia": 1,
                    "kp_motor": 1,
                    "ankle_joints": ["ankle"],
                    "alpha": 0,
                }
            },
            "compliance.joints[1]",
        ),
        ({"torso_link": "chest"}, "torso_link"),
    ],
)
def test_names_in_optional_keys_must_exist_in_the_urdf(tmp_path, changes, key):
    cfg = load_robot_config(write_robot(tmp_path, **changes))
    with pytest.raises(InputError) as err:
        RobotModel.from_config(cfg)
    assert err.value.key == key

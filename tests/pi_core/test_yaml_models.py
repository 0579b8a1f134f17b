"""The pydantic models of robot.yaml (and its contacts, hand contacts and compliance sections)
and of protocol files: a misspelt key is an error naming it, its path and the closest known key;
a wrong type or range names the file and the key.
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from pi_algorithms.errors import InputError
from pi_algorithms.ingest.robot_config import load_robot_config
from pi_algorithms.protocol import load_protocol

REPO = next(p for p in Path(__file__).resolve().parents if (p / "pyproject.toml").is_file())
SAMPLE = REPO / "sample_data" / "reemc_sts"
SERIES_ELASTIC = REPO / "sample_data" / "generated" / "push_recovery" / "series-elastic"
ROBOT = yaml.safe_load((SAMPLE / "robot.yaml").read_text())
COMPLIANT_ROBOT = yaml.safe_load((SERIES_ELASTIC / "robot.yaml").read_text())
PROTOCOL = yaml.safe_load((REPO / "protocols" / "sts_chair_height.yaml").read_text())


def _rename(doc: dict, path: tuple, new: str) -> dict:
    """A copy of ``doc`` with the key at ``path`` (keys and list indices) renamed ``new``."""
    doc = copy.deepcopy(doc)
    parent = doc
    for part in path[:-1]:
        parent = parent[part]
    parent[new] = parent.pop(path[-1])
    return doc


def _robot_error(tmp_path: Path, doc: dict, urdf_dir: Path = SAMPLE) -> InputError:
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(InputError) as err:
        load_robot_config(path, urdf_path=urdf_dir / "reemc_identified.urdf")
    assert err.value.file == path
    return err.value


@pytest.mark.parametrize(
    "doc, path, misspelt, key, known",
    [
        (ROBOT, ("foot_l",), "foot_left", "foot_left", "foot_l"),
        (ROBOT, ("sole_shape_r",), "sole_shape_right", "sole_shape_right", "sole_shape_r"),
        (ROBOT, ("chair_contact", "point"), "points", "chair_contact.points", "point"),
        (
            {**ROBOT, "contacts": {"foot_l": {"friction": 1.0}}},
            ("contacts", "foot_l"),
            "foot_left",
            "contacts.foot_left",
            "foot_l",
        ),
        (
            {**ROBOT, "contacts": {"foot_r": {"friction": 1.0}}},
            ("contacts", "foot_r", "friction"),
            "fricton",
            "contacts.foot_r.fricton",
            "friction",
        ),
        (
            {**ROBOT, "hand_contacts": [{"frame": "arm_left_7_link", "normal": [1, 0, 0]}]},
            ("hand_contacts", 0, "normal"),
            "normale",
            "hand_contacts[0].normale",
            "normal",
        ),
        (
            COMPLIANT_ROBOT,
            ("compliance", "ankle_joints"),
            "ankle_joint",
            "compliance.ankle_joint",
            "ankle_joints",
        ),
        (
            COMPLIANT_ROBOT,
            ("compliance", "stiffness"),
            "stifness",
            "compliance.stifness",
            "stiffness",
        ),
    ],
)
def test_a_misspelt_robot_yaml_key_is_named_with_its_closest_known_key(
    tmp_path, doc, path, misspelt, key, known
):
    error = _robot_error(tmp_path, _rename(doc, path, misspelt))
    assert error.key == key
    assert error.message == f"unknown key (did you mean '{known}'?)"


def test_an_unknown_key_far_from_any_lists_the_known_ones(tmp_path):
    error = _robot_error(tmp_path, {**ROBOT, "contacts": {"foot_l": {"friction": 1.0, "zzz": 1}}})
    assert error.key == "contacts.foot_l.zzz"
    assert error.message == "unknown key (known: friction, polygon)"


@pytest.mark.parametrize(
    "changes, key, words",
    [
        ({"mass": "heavy"}, "mass", "a valid number, got 'heavy'"),
        ({"mass": True}, "mass", "a valid number, got True"),
        ({"mass": 0}, "mass", "greater than 0, got 0"),
        ({"gravity": [0, 0, "down"]}, "gravity[2]", "a valid number, got 'down'"),
        ({"bos_scale": 1.5}, "bos_scale", "less than or equal to 1, got 1.5"),
        ({"sole_pos": [0.1] * 1000}, "sole_pos", "at most 3 items"),
    ],
)
def test_wrong_types_and_ranges_name_the_key(tmp_path, changes, key, words):
    error = _robot_error(tmp_path, {**ROBOT, **changes})
    assert error.key == key and words in error.message
    assert len(error.message) < 200  # a huge value is not repeated whole


@pytest.mark.parametrize(
    "path, misspelt, key, known",
    [
        (("repetitions",), "repetitons", "repetitons", "repetitions"),
        (("scoring", "success_pi"), "sucess_pi", "scoring.sucess_pi", "success_pi"),
        (("pis", 3, "intra_run"), "intra", "pis[3].intra", "intra_run"),
        (("controlled_variables", 1, "range"), "ranges", "controlled_variables[1].ranges", "range"),
    ],
)
def test_a_misspelt_protocol_key_is_named_with_its_closest_known_key(
    tmp_path, path, misspelt, key, known
):
    path_file = tmp_path / "mine.yaml"
    path_file.write_text(yaml.safe_dump(_rename(PROTOCOL, path, misspelt)))
    with pytest.raises(InputError) as err:
        load_protocol(path_file)
    assert (err.value.key, err.value.file) == (key, path_file)
    assert err.value.message == f"unknown key (did you mean '{known}'?)"


def test_protocol_ranges_are_checked(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump({**PROTOCOL, "repetitions": 0}))
    with pytest.raises(InputError) as err:
        load_protocol(path)
    assert (
        err.value.key == "repetitions" and "greater than or equal to 1, got 0" in err.value.message
    )

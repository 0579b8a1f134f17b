"""The PI core's own defences, as the CLI meets them: the YAML budget loader and the rule that a
robot.yaml's ``robotmodel`` stays inside its folder (tests/service/test_api_hostile.py covers the
API).
"""

from __future__ import annotations

import shutil

import pytest
from helpers.data import REEMC_ROBOT_YAML

from pi_algorithms import safe_yaml
from pi_algorithms.errors import InputError
from pi_algorithms.ingest.robot_config import load_robot_config
from pi_algorithms.safe_yaml import load_yaml

URDF_NAME = "reemc_identified.urdf"


@pytest.fixture(params=["libyaml", "python"])
def loader(request, monkeypatch):
    """``load_yaml`` on libyaml's events (the default where PyYAML has it) and on PyYAML's own
    parser: the same documents and refusals.
    """
    if request.param == "libyaml" and safe_yaml.LOADER is safe_yaml._BudgetLoader:
        pytest.skip("PyYAML without libyaml")
    if request.param == "python":
        monkeypatch.setattr(safe_yaml, "LOADER", safe_yaml._BudgetLoader)
    return request.param


@pytest.mark.parametrize("text, message, key, row", [
    ("a: &x [1, 2]\nb: *x\n", r"aliases \(\*x\) are not allowed", None, 2),
    ("a:\n  when: 2024-01-31\n", "a date or time", "a.when", 2),
    ("a: [1, !!binary aGk=]\n", "binary data", "a[1]", 1),
    ("a: !!set {x}\n", "a set", "a", 1),
    ("a: !!python/name:os.system\n", "the tag", "a", 1),
    ("a: " + "9" * 19 + "\n", r"an integer beyond ±10\^18", "a", 1),
    ("a: " + "9" * 30 + "\n", "an integer of 30 digits", "a", 1),
    ("a: -999999999999999999\n", None, None, None),
    ("a: .nan\n", "non-finite", "a", 1),
    ("a: " + "[" * 65 + "]" * 65 + "\n", "nested deeper than 64", None, 1),
    ("a: [" + "1, " * 10_000 + "1]\n", "more than 10000 values", None, 1),
])
def test_yaml_budget_and_plain_values(loader, text, message, key, row):
    if message is None:
        assert load_yaml(text, "x.yaml") == {"a": -999999999999999999}
        return
    with pytest.raises(InputError, match=message) as err:
        load_yaml(text, "x.yaml")
    assert (err.value.key, err.value.row, str(err.value.file)) == (key, row, "x.yaml")


def test_both_loaders_read_the_same_documents(monkeypatch):
    texts = [REEMC_ROBOT_YAML.read_text(), "value: [1.5, .nan, -.inf, 2]\ntype: vector\n",
             "a: {b: [x, 'y', 3], c: null, d: true}\n"]
    default = [load_yaml(text, "x.yaml", finite=False) for text in texts]
    monkeypatch.setattr(safe_yaml, "LOADER", safe_yaml._BudgetLoader)
    assert repr(default) == repr([load_yaml(text, "x.yaml", finite=False) for text in texts])


def test_yaml_size_cap_and_non_finite_allowed_when_asked():
    with pytest.raises(InputError, match="larger than the limit of 10"):
        load_yaml("a: 1234567890\n", "x.yaml", max_bytes=10)
    value = load_yaml("a: .nan\n", "pi.yaml", finite=False)["a"]
    assert value != value


def robot_folder(tmp_path, robotmodel: str, urdf_at: str):
    """robot.yaml in tmp_path/robot naming ``robotmodel``, the REEM-C URDF at ``urdf_at``
    (relative).
    """
    folder = tmp_path / "robot"
    (folder / urdf_at).parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(REEMC_ROBOT_YAML.parent / URDF_NAME, folder / urdf_at)
    text = REEMC_ROBOT_YAML.read_text().replace(f"'{URDF_NAME}'", repr(robotmodel))
    (folder / "robot.yaml").write_text(text)
    return folder / "robot.yaml"


def test_robotmodel_beside_or_below_robot_yaml_loads(tmp_path):
    assert (
        load_robot_config(robot_folder(tmp_path, URDF_NAME, URDF_NAME)).urdf_path.name == URDF_NAME
    )
    nested = load_robot_config(
        robot_folder(tmp_path / "b", f"urdf/{URDF_NAME}", f"urdf/{URDF_NAME}")
    )
    assert nested.urdf_path == (tmp_path / "b" / "robot" / "urdf" / URDF_NAME).resolve()


@pytest.mark.parametrize(
    "reference",
    [
        "../" + URDF_NAME,
        "sub/../../" + URDF_NAME,
        "/abs/" + URDF_NAME,
        "..\\" + URDF_NAME,
        "C:" + URDF_NAME,
    ],
)
def test_robotmodel_outside_the_folder_is_refused_even_if_it_exists(tmp_path, reference):
    robot_yaml = robot_folder(tmp_path, reference, URDF_NAME)
    shutil.copy(robot_yaml.parent / URDF_NAME, tmp_path / URDF_NAME)  # ../ exists
    with pytest.raises(InputError, match="relative path inside robot.yaml's folder") as err:
        load_robot_config(robot_yaml)
    assert err.value.key == "robotmodel"


def test_missing_robotmodel_names_the_reference_not_a_server_path(tmp_path):
    robot_yaml = robot_folder(tmp_path, "other.urdf", URDF_NAME)
    with pytest.raises(InputError) as err:
        load_robot_config(robot_yaml)
    assert err.value.message == "robot model 'other.urdf' not found in robot.yaml's folder"

"""Protocol YAML files: the shipped ones load; schema errors name the file and the key."""

from __future__ import annotations

import copy

import pytest
import yaml
from helpers.data import REPO

from pi_algorithms.errors import InputError
from pi_algorithms.protocol import list_protocols, load_protocol, protocols_dir
from pi_algorithms.registry import get_program

SHIPPED = {"sts_chair_height", "sts_foot_position", "push_recovery", "heavy_interaction"}


def test_shipped_protocols_load_and_name_existing_programs():
    protocols = {p.id: p for p in list_protocols()}
    assert SHIPPED <= set(protocols)
    assert protocols_dir() == REPO / "protocols"
    for protocol in protocols.values():
        for algo in protocol.pi_algo:
            get_program(algo.name)  # raises for an unknown PI program
        assert protocol.scoring.success_pi in {p.name for p in protocol.pis}
    p1 = protocols["sts_chair_height"]
    assert (p1.scoring.variable, p1.scoring.harder, p1.scoring.min_successes, p1.repetitions) == (
        "chair_height_pct", "lower", None, 3)   # None: every repetition must succeed
    assert protocols["sts_foot_position"].scoring.harder == "higher"
    assert protocols["push_recovery"].scoring.group_by == ("controller", "push_direction")
    assert p1.pi("sts_duration").inter_run == ((0, "mean"), (0, "std"))
    assert p1.to_dict()["scoring"]["variable"] == "chair_height_pct"


def write(tmp_path, doc, name="custom.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc) if isinstance(doc, dict) else doc)
    return path


@pytest.fixture
def valid():
    return yaml.safe_load((REPO / "protocols" / "sts_chair_height.yaml").read_text())


@pytest.mark.parametrize("edit,key", [
    (lambda d: d.pop("scoring"), "scoring"),
    (lambda d: d["scoring"].update(variable="speed"), "scoring.variable"),
    (lambda d: d["scoring"].update(success_pi="nope"), "scoring.success_pi"),
    (lambda d: d["scoring"].update(harder="down"), "scoring.harder"),
    (lambda d: d["scoring"].update(min_successes=4), "scoring.min_successes"),
    (lambda d: d["scoring"].update(min_successes=0), "scoring.min_successes"),
    (lambda d: d["scoring"].update(min_successes="most"), "scoring.min_successes"),
    (lambda d: d["pis"][2].update(inter_run=[[0, "average"]]), "pis[2].inter_run[0]"),
    (lambda d: d["pis"][0].update(type="tensor"), "pis[0].type"),
    (lambda d: d["pis"].append(copy.deepcopy(d["pis"][0])), "pis"),
    (lambda d: d["controlled_variables"][0].update(range=[1]), "controlled_variables[0].range"),
    (lambda d: d.update(repetitions="three"), "repetitions"),
    (lambda d: d.update(plot=["nope"]), "plot[0]"),
    (lambda d: d["input_files"].pop("required"), "input_files.required"),
])
def test_schema_errors_name_file_and_key(tmp_path, valid, edit, key):
    edit(valid)
    path = write(tmp_path, valid)
    with pytest.raises(InputError) as err:
        load_protocol(path)
    assert err.value.key == key and err.value.file == path


def test_bad_yaml_unknown_id_and_env_override(tmp_path, valid, monkeypatch):
    with pytest.raises(InputError) as err:
        load_protocol(write(tmp_path, "id: [unclosed\n", "broken.yaml"))
    assert err.value.row is not None
    with pytest.raises(InputError, match="unknown protocol 'nope'.*sts_chair_height"):
        load_protocol("nope")
    monkeypatch.setenv("PIBENCH_PROTOCOLS_DIR", str(tmp_path / "mine"))
    (tmp_path / "mine").mkdir()
    valid["id"] = "mine"
    write(tmp_path / "mine", valid, "mine.yaml")
    assert [p.id for p in list_protocols()] == ["mine"]
    assert load_protocol("mine").name == valid["name"]
    write(tmp_path / "mine", valid, "other.yaml")
    with pytest.raises(InputError) as err:
        load_protocol("other")
    assert err.value.key == "id"

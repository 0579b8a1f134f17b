"""robot.yaml ``contacts``: per-contact geometry and friction of the wrench cone (parsing, fallbacks
named in the notes, and the simulator's own geometry making successful simulated runs balanced).
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml
from helpers.data import SAMPLE_DATA

from pi_algorithms.errors import InputError
from pi_algorithms.ingest.contacts_config import parse_contacts
from pi_algorithms.pipeline import compute_run
from pi_algorithms.stability.programs import wrench_cone_pis
from simulation.scene import SceneOptions

GENERATED = SAMPLE_DATA / "generated"
SOLE = [[0.12, 0.08, -0.09], [0.12, 0.08, 0.12], [0.12, -0.06, 0.12]]


@pytest.mark.parametrize("raw,key", [
    ({"feet": {"friction": 1.0}}, "contacts.feet"),
    ({"foot_l": {"friction": 1.0, "mu": 1.0}}, "contacts.foot_l.mu"),
    ({"foot_l": {"polygon": SOLE}}, "contacts.foot_l.friction"),
    ({"foot_r": {"friction": -1.0}}, "contacts.foot_r.friction"),
    ({"foot_r": {"friction": 1.0, "polygon": [[0, 0, 0]]}}, "contacts.foot_r.polygon"),
    ({"chair": {"friction": 0.5, "polygon": SOLE}}, "contacts.chair.polygon"),
    ({"hands": 1.0}, "contacts.hands"),
    ([], "contacts"),
])
def test_bad_contacts_sections_name_the_key(raw, key):
    with pytest.raises(InputError) as err:
        parse_contacts(raw, "robot.yaml")
    assert err.value.key == key


def test_declared_entries_are_read():
    c = parse_contacts({"foot_l": {"polygon": SOLE, "friction": 1.0}, "chair": {"friction": 0.5}})
    np.testing.assert_array_equal(c.foot("l").polygon, SOLE)
    assert (
        c.foot("l").friction == 1.0
        and c.foot("r") is None
        and c.chair.friction == 0.5
        and c.hands is None
    )


def robot_yaml_with(tmp_path, source, contacts):
    """A copy of the robot.yaml (and URDF) of ``source`` whose ``contacts`` section is ``contacts``
    (None: no section).
    """
    doc = yaml.safe_load((source / "robot.yaml").read_text())
    doc.pop("contacts", None)
    if contacts is not None:
        doc["contacts"] = contacts(doc)
    for urdf in source.glob("*.urdf"):
        shutil.copy(urdf, tmp_path)
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(doc))
    return tmp_path / "robot.yaml"


def simulated_contacts(doc):
    """What the simulator made the data with (``simulation.scene``): the full soles, foot
    friction.
    """
    mu = SceneOptions().foot_friction
    return {"foot_l": {"polygon": [list(p) for p in doc["sole_shape_l"]], "friction": mu},
            "foot_r": {"polygon": [list(p) for p in doc["sole_shape_r"]], "friction": mu}}


@pytest.mark.parametrize("run", ["push_recovery/hyon/forward_10Ns", "sit_to_stand_P1/P1_115_rep1"])
def test_successful_simulated_runs_are_inside_the_cone_of_the_simulated_contacts(tmp_path, run):
    """A recovered push (hyon, 10 N s) and a successful sit-to-stand: with the usable base of
    support and the default friction 0.7 the cone flags 9 % and 2.5 % of their frames (measured 91.2
    %, 97.5 % inside); with the soles and friction the simulator used, declared in ``contacts``,
    they are >= 99 % inside (measured 100 %) and the notes say what was used.
    """
    run_dir = GENERATED / run
    (tmp_path / "plain").mkdir()
    (tmp_path / "declared").mkdir()
    plain = wrench_cone_pis(
        compute_run(robot_yaml_with(tmp_path / "plain", run_dir.parent, None), run_dir)
    )
    declared = wrench_cone_pis(
        compute_run(
            robot_yaml_with(tmp_path / "declared", run_dir.parent, simulated_contacts), run_dir
        )
    )
    assert declared["cwc_inside_pct"]["value"] >= 99.0 > plain["cwc_inside_pct"]["value"]
    assert (
        "foot l: usable base of support (robot.yaml has no contacts polygon), friction 0.7 (default"
        in plain["cwc_notes"]["value"]
    )
    assert (
        "foot r: polygon of robot.yaml contacts.foot_r, friction 1 (robot.yaml contacts.foot_r)"
        in declared["cwc_notes"]["value"]
    )

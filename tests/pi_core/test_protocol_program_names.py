"""PI names are disjoint across PI programs: the service stores and merges the PIs of a run's jobs
by name, and ``pibench protocol`` writes every program's files into one folder per run.

Every program of every shipped protocol, plus the service's base program ``balance``, runs on a
real REEM-C trial whose inputs let each program write all its PIs (a reference motion, a push time,
a hand force, a compliance section with a stability guarantee).
"""

from __future__ import annotations

import fnmatch
import shutil
from itertools import combinations

import pytest
import yaml
from helpers.data import STS_EXPERIMENT

from pi_algorithms.ingest import find_run_files
from pi_algorithms.protocol import list_protocols
from pi_algorithms.registry import check_inputs, get_program

TRIAL = STS_EXPERIMENT / "477_104"
#: series-elastic knees and ankles (alpha 0: lambda_min(T_D) > alpha, so every Lyapunov PI is
#: written)
COMPLIANCE = {
    "joints": ["leg_left_4_joint", "leg_right_4_joint", "leg_left_5_joint", "leg_right_5_joint"],
    "stiffness": 3000.0,
    "motor_inertia": 0.5,
    "kp_motor": 500.0,
    "alpha": 0.0,
    "ankle_joints": ["leg_left_5_joint", "leg_right_5_joint"],
}


def protocol_programs() -> list[str]:
    names = {algo.name for protocol in list_protocols() for algo in protocol.pi_algo}
    return sorted(names | {"balance"})


@pytest.fixture(scope="module")
def outputs(tmp_path_factory) -> dict[str, set[str]]:
    """Program name -> the PI names it wrote on the trial."""
    tmp = tmp_path_factory.mktemp("names")
    run = tmp / "run"
    shutil.copytree(TRIAL, run)
    condition = yaml.safe_load((run / "condition.yaml").read_text())
    condition.update(push_time=9.0, push_duration=0.1, hand_force=10.0, load_time=9.0)
    (run / "condition.yaml").write_text(yaml.safe_dump(condition))
    shutil.copy(run / "pos.csv", run / "reference.csv")  # the trial itself as its reference motion
    robot = yaml.safe_load((STS_EXPERIMENT / "robot.yaml").read_text())
    robot["compliance"] = COMPLIANCE
    (tmp / "robot.yaml").write_text(yaml.safe_dump(robot))
    inputs = {**find_run_files(run), "robot": tmp / "robot.yaml",
              "urdf": STS_EXPERIMENT / robot["robotmodel"]}
    written = {}
    for name in protocol_programs():
        program = get_program(name)
        check_inputs(program, inputs)
        program.run(inputs, tmp / name)
        written[name] = {p.stem for p in (tmp / name).glob("*.yaml")}
    return written


def test_every_program_writes_pis_it_declares(outputs):
    assert {
        "sit_to_stand",
        "wrench_cone_margin",
        "lyapunov_margin",
        "push_recovery",
        "interaction",
    } <= set(outputs)
    for name, pis in outputs.items():
        declared = get_program(name).outputs
        assert pis, name
        assert [pi for pi in pis if not any(fnmatch.fnmatchcase(pi, p) for p in declared)] == [], (
            name
        )
    # the inputs above make the optional PIs appear
    assert {"joint_deviation_mean", "joint_deviation_l2", "zmp_bos_distance_min_phase2"} <= outputs[
        "sit_to_stand"
    ]
    assert "lyapunov_margin_min" in outputs["lyapunov_margin"]
    assert "metrics" not in outputs["balance"] and "computation_notes" in outputs["balance"]


def test_no_two_programs_write_the_same_pi_name(outputs):
    shared = {(a, b): sorted(outputs[a] & outputs[b]) for a, b in combinations(sorted(outputs), 2)}
    assert {pair: names for pair, names in shared.items() if names} == {}

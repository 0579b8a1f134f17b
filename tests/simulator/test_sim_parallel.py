"""Generation on a process pool writes the same bytes as generation in one process."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import yaml

from pi_algorithms.cli import main
from simulation.controllers.qp import QPNotSolved
from simulation.parallel import Runner

#: a ladder that fails at its third level (P2 35 %), so two workers run the fourth ahead of the
#: stop, and two short pushes of one controller
COMMANDS = {
    "sts": ["sit-to-stand", "--protocol", "P2", "--quick", "--max-levels", "4",
            "--repetitions", "1", "--no-plot"],
    "push": ["push-recovery", "--controller", "hyon", "--impulse", "10", "--impulse", "40",
             "--duration", "1.2", "--push-time", "0.3"],
}


def _files(root: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()
    }


def test_one_and_two_workers_write_identical_files(tmp_path):
    trees = {}
    for jobs in (1, 2):
        root = tmp_path / f"jobs{jobs}"
        for name, command in COMMANDS.items():
            assert main(["generate", *command, "--out", str(root / name), "--jobs", str(jobs)]) == 0
        trees[jobs] = _files(root)
    assert trees[1].keys() == trees[2].keys()
    assert [name for name in trees[1] if trees[1][name] != trees[2][name]] == []
    summary = yaml.safe_load(trees[1]["sts/summary.yaml"])
    assert [level["level_pct"] for level in summary["levels"]] == [25, 30, 35]  # stopped at 35 %
    assert summary["score"] == 30
    assert not any(name.startswith("sts/P2_040") for name in trees[2])  # run ahead, removed
    assert {"push/hyon/forward_10Ns/ground_truth.csv", "push/hyon/summary.yaml"} <= trees[2].keys()


def test_runner_returns_results_in_task_order_with_each_workers_cpu_time():
    with Runner(2) as runner:
        assert list(runner.map(pow, [(2, k) for k in range(12)])) == [2**k for k in range(12)]
        with pytest.raises(ValueError, match="invalid literal"):
            list(runner.map(int, [("12",), ("twelve",)]))
    assert (runner.finished, runner.submitted) == (13, 14)  # the failed task is not finished
    assert 1 <= len(runner.worker_cpu) <= 2 and os.getpid() not in runner.worker_cpu
    assert all(0.0 <= cpu < 60.0 for cpu in runner.worker_cpu.values())


def test_an_error_that_cannot_be_pickled_comes_back_with_its_message():
    task = (QPNotSolved, ("the active set cycles", -2))  # __init__ needs both: not rebuilt
    with Runner(2) as runner, pytest.raises(RuntimeError, match=r"QPNotSolved: the active set"):
        list(runner.map(_raise, [task]))


def _raise(error_class, args):
    raise error_class(*args)

"""Paths of the bundled data, the services CI starts, and copies of generated experiments."""

from __future__ import annotations

import os
import shutil
from contextlib import contextmanager
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SAMPLE_DATA = REPO / "sample_data"
#: experiment folder: REEM-C robot files + one folder per real sit-to-stand trial
STS_EXPERIMENT = SAMPLE_DATA / "reemc_sts"
REEMC_ROBOT_YAML = STS_EXPERIMENT / "robot.yaml"
STS_TRIALS = ("477_104", "498_125")
#: the original EUROBENCH tool's per-frame outputs for the trials above
STS_REFERENCE = REPO / "tests" / "data" / "sts_reference"


def service_url(env_var: str) -> str:
    """URL of a service CI starts (PostgreSQL, Redis); skip locally, fail in CI when missing."""
    url = os.environ.get(env_var)
    if not url:
        if os.environ.get("PIBENCH_REQUIRE_SERVICES"):
            pytest.fail(f"{env_var} is not set but PIBENCH_REQUIRE_SERVICES is")
        pytest.skip(f"{env_var} not set (.ci/run starts the service and sets it)")
    return url


def copy_without_ext_wrench(experiment: Path, folder: Path) -> Path:
    """A copy of a generated experiment folder without its ``ext_wrench.csv`` files: the runs as a
    lab without a record of the external forces has them, so that the PIs fall back on the declared
    hand contacts and the payload model (which ``ext_wrench.csv`` replaces).
    """
    shutil.copytree(experiment, folder, ignore=shutil.ignore_patterns("ext_wrench.csv"))
    return folder


@contextmanager
def module_experiment_without_ext_wrench(module, name: str, tmp_path_factory):
    """Point the test module's experiment folder ``module.<name>`` at a copy without its
    ``ext_wrench.csv`` files (``copy_without_ext_wrench``) while the context lasts: for tests of
    the hand-contact and payload models against the simulator, which apply when that file is absent
    (with it, the recorded wrenches replace them: test_ext_wrench.py, test_sim_generated_data.py).
    """
    shipped = getattr(module, name)
    setattr(
        module, name, copy_without_ext_wrench(shipped, tmp_path_factory.mktemp(name) / shipped.name)
    )
    try:
        yield
    finally:
        setattr(module, name, shipped)

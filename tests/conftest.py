"""Fixtures shared by the test modules (plain helpers: the ``helpers`` package beside this file)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from helpers.data import REEMC_ROBOT_YAML, STS_EXPERIMENT, STS_TRIALS, service_url


@pytest.fixture(scope="session", autouse=True)
def hypothesis_home(tmp_path_factory) -> None:
    """Hypothesis (the fuzzing of schemathesis) keeps its caches and example database in the
    session's temp dir, not in a ``.hypothesis`` folder of the working folder.
    """
    from hypothesis.configuration import set_hypothesis_home_dir

    set_hypothesis_home_dir(tmp_path_factory.mktemp("hypothesis"))


@pytest.fixture(scope="session")
def reemc_robot_yaml() -> Path:
    return REEMC_ROBOT_YAML


@pytest.fixture(scope="session", params=STS_TRIALS)
def sts_trial(request) -> str:
    return request.param


@pytest.fixture(scope="module", params=["sqlite", "postgres"])
def db_url(request, tmp_path_factory):
    """A fresh database per test module and kind: a SQLite file, and a new schema of the CI
    PostgreSQL (``PIBENCH_TEST_POSTGRES_URL``; skipped locally when unset, failing in CI).
    """
    if request.param == "sqlite":
        yield f"sqlite:///{tmp_path_factory.mktemp('sqlite') / 'pibench.db'}"
        return
    from helpers.api import postgres_schema  # the service's modules only for the tests using it

    with postgres_schema(service_url("PIBENCH_TEST_POSTGRES_URL")) as url:
        yield url


@pytest.fixture(scope="session")
def browser():
    """Headless Chromium through Playwright, one for the whole session: each test opens its own
    context (``helpers.browser.new_page``: own cache, cookies and storage), so tests stay apart.
    """
    from helpers.browser import chromium_path
    from helpers.devserver import CHROMIUM_ARGS

    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium_path(), args=CHROMIUM_ARGS)
        yield browser
        browser.close()


@pytest.fixture(scope="session")
def computed(tmp_path_factory) -> dict[str, dict]:
    """``pibench compute`` on the real trial 477_104: ``pis`` (PI name -> value, NaN as None as the
    API serves it) and the ``metrics`` CSV text; once per session (the service's results are
    checked against it with the local and the docker runner).
    """
    from helpers.api import TRIAL_FILES

    from app.jobs.outputs import json_safe

    trial = STS_EXPERIMENT / "477_104"
    out = tmp_path_factory.mktemp("compute")
    run_dir = out / "run"
    run_dir.mkdir()
    for name in TRIAL_FILES:
        (run_dir / name).write_bytes((trial / name).read_bytes())
    (run_dir / "condition.yaml").write_text(yaml.safe_dump(
        {"chair_height_pct": 100, "foot_position_pct": 25, "repetition": 1}))
    subprocess.run([sys.executable, "-m", "pi_algorithms.cli", "compute", "--robot",
                    str(REEMC_ROBOT_YAML), str(run_dir), str(out / "pis")], check=True,
                   capture_output=True)
    pis = {p.stem: json_safe(yaml.safe_load(p.read_text())) for p in (out / "pis").glob("*.yaml")}
    return {"pis": pis, "metrics": (out / "pis" / "metrics.csv").read_text()}

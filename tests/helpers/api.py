"""The service tests' settings, uploads and waits (their database: the ``db_url`` fixture of
conftest.py, on a fresh schema from ``postgres_schema``).
"""

from __future__ import annotations

import time
import uuid
from contextlib import ExitStack, contextmanager
from pathlib import Path

from sqlalchemy import create_engine, text

from app.core.config import Settings
from helpers.data import REPO, STS_EXPERIMENT

TRIAL_FILES = ("pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv", "chair_z_pre.csv")
URDF = STS_EXPERIMENT / "reemc_identified.urdf"
CONDITION = {"chair_height_pct": "100", "foot_position_pct": "25", "repetition": "1"}


@contextmanager
def postgres_schema(base_url: str):
    """A URL whose connections use a new, empty schema (dropped afterwards)."""
    schema = f"t_{uuid.uuid4().hex[:12]}"
    engine = create_engine(base_url)
    with engine.begin() as conn:
        conn.execute(text(f"CREATE SCHEMA {schema}"))
    sep = "&" if "?" in base_url else "?"
    try:
        yield f"{base_url}{sep}options=-csearch_path%3D{schema}"
    finally:
        with engine.begin() as conn:
            conn.execute(text(f"DROP SCHEMA {schema} CASCADE"))
        engine.dispose()


def make_settings(tmp_path: Path, db_url: str, **overrides) -> Settings:
    """Fast test settings: short leases and polls, the repository's protocols."""
    values = dict(data_dir=tmp_path / "data", database_url=db_url, protocols_dir=REPO / "protocols",
                  lease_seconds=3.0, heartbeat_seconds=0.5, sweep_seconds=0.5, poll_seconds=0.1,
                  workers=2)
    values.update(overrides)
    return Settings(**values)


def upload_robot(client, robot_yaml: Path = STS_EXPERIMENT / "robot.yaml", urdf: Path = URDF):
    with open(robot_yaml, "rb") as y, open(urdf, "rb") as u:
        return client.post("/api/v1/robots", files={"robot_yaml": ("robot.yaml", y),
                                                     "urdf": (urdf.name, u)})


def create_experiment(client, robot_id: int, protocol_id: str = "sts_chair_height") -> dict:
    response = client.post("/api/v1/experiments",
                           json={"protocol_id": protocol_id, "robot_id": robot_id, "name": "test"})
    assert response.status_code == 201, response.text
    return response.json()


def upload_run(client, experiment_id: int, trial_dir: Path, names=TRIAL_FILES, condition=None):
    with ExitStack() as stack:
        files = [("files", (n, stack.enter_context(open(trial_dir / n, "rb")))) for n in names]
        return client.post(f"/api/v1/experiments/{experiment_id}/runs", files=files,
                           data=CONDITION if condition is None else condition)


def wait_run(client, run_id: int, timeout: float = 60.0) -> dict:
    """Poll the run until its jobs are done; returns the run."""
    deadline = time.monotonic() + timeout
    while True:
        run = client.get(f"/api/v1/runs/{run_id}").json()
        if run["status"] not in ("queued", "running"):
            return run
        assert time.monotonic() < deadline, f"run {run_id} still {run['status']}"
        time.sleep(0.1)

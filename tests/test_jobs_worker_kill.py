"""A standalone ``pibench worker`` killed (SIGKILL) in the middle of a job: the lease expires,
another worker process re-runs the job, and its results are stored exactly once. SQLite and
PostgreSQL, real PI programs on a real REEM-C trial."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import yaml
from fastapi.testclient import TestClient
from sqlalchemy import func, select

from conftest import REPO, STS_EXPERIMENT
from test_api_fixtures import (create_experiment, db_url, make_settings, upload_robot,  # noqa: F401
                               upload_run, wait_run)

from app.db.models import Job, Result
from app.main import create_app


def one_program_protocol(folder: Path) -> Path:
    """The sit-to-stand protocol with ``balance`` as its only PI program (one job per run)."""
    doc = yaml.safe_load((REPO / "protocols" / "sts_chair_height.yaml").read_text())
    doc.update(id="sts_balance_only", pi_algo=[{"name": "balance", "description": "balance PIs"}])
    folder.mkdir()
    (folder / "sts_balance_only.yaml").write_text(yaml.safe_dump(doc))
    return folder


def start_worker(settings) -> subprocess.Popen:
    env = dict(os.environ, PIBENCH_DATA_DIR=str(settings.data_dir),
               PIBENCH_DATABASE_URL=settings.database_url, PIBENCH_LEASE_SECONDS="2",
               PIBENCH_HEARTBEAT_SECONDS="0.3", PIBENCH_SWEEP_SECONDS="0.3",
               PIBENCH_POLL_SECONDS="0.1", PIBENCH_PROTOCOLS_DIR=str(settings.protocols_dir),
               PIBENCH_BASE_PROGRAMS="[]")
    return subprocess.Popen([sys.executable, "-m", "pi_algorithms.cli", "worker", "--threads", "2"],
                            env=env, cwd=REPO, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def test_killed_worker_job_is_rerun_and_stored_once(tmp_path, db_url):  # noqa: F811
    settings = make_settings(tmp_path, db_url, job_backend="none", base_programs=[],
                             protocols_dir=one_program_protocol(tmp_path / "protocols"))
    with TestClient(create_app(settings)) as client:
        sessions = client.app.state.runtime.sessions
        experiment = create_experiment(client, upload_robot(client).json()["id"], "sts_balance_only")
        run = upload_run(client, experiment["id"], STS_EXPERIMENT / "498_125").json()
        assert [j["pi_program"] for j in run["jobs"]] == ["balance"]
        first = start_worker(settings)
        try:
            deadline = time.monotonic() + 60
            victim = None
            while victim is None:
                assert time.monotonic() < deadline and first.poll() is None, "no job started"
                with sessions() as s:
                    victim = s.scalar(select(Job).where(Job.run_id == run["id"],
                                                        Job.status == "running"))
                time.sleep(0.02)
            os.killpg(first.pid, signal.SIGKILL)  # the worker and its threads die mid-job
            first.wait()
        finally:
            if first.poll() is None:
                os.killpg(first.pid, signal.SIGKILL)
        assert victim.attempts == 1 and f":{first.pid}:" in victim.lease_owner

        second = start_worker(settings)
        try:
            done = wait_run(client, run["id"], timeout=90)
        finally:
            second.send_signal(signal.SIGTERM)
            assert second.wait(timeout=30) == 0

        assert done["status"] == "succeeded"
        with sessions() as s:
            job = s.get(Job, victim.id)
            assert job.status == "succeeded" and job.attempts == 2
            assert f":{second.pid}:" not in (job.lease_owner or "")  # lease released
            per_job = s.execute(select(Result.job_id, func.count(), func.count(Result.pi_name.distinct()))
                                .where(Result.run_id == run["id"]).group_by(Result.job_id)).all()
        assert {job_id for job_id, _, _ in per_job} == {j["id"] for j in done["jobs"]}
        assert all(n == distinct for _, n, distinct in per_job)
        results = client.get(f"/api/v1/runs/{run['id']}/results").json()
        assert results["pis"]["zmp_bos_distance_mean"]["type"] == "scalar"


def test_cancel_stops_a_running_job(tmp_path, db_url):  # noqa: F811
    """Cancel through the API: the worker's heartbeat sees it and kills the program at once."""
    from app.jobs.backend import PollingBackend
    from app.jobs.executor import JobExecutor
    from app.jobs.runners.local import LocalRunner

    slow = tmp_path / "slow_run_pi.py"
    slow.write_text("import time\ntime.sleep(60)\n")
    settings = make_settings(tmp_path, db_url, job_backend="none", base_programs=[],
                             pi_command=[sys.executable, str(slow)],
                             protocols_dir=one_program_protocol(tmp_path / "protocols"))
    with TestClient(create_app(settings)) as client:
        runtime = client.app.state.runtime
        experiment = create_experiment(client, upload_robot(client).json()["id"], "sts_balance_only")
        run = upload_run(client, experiment["id"], STS_EXPERIMENT / "477_104").json()
        backend = PollingBackend(runtime.queue)
        claim = backend.claim("test-worker", run["jobs"][0]["id"])
        executor = JobExecutor(runtime.sessions, runtime.store, settings,
                               LocalRunner.from_settings(settings))
        stored: list[bool] = []
        worker = threading.Thread(target=lambda: stored.append(executor.execute(claim, backend)))
        worker.start()
        time.sleep(1.0)
        assert client.get(f"/api/v1/jobs/{claim.job_id}").json()["status"] == "running"
        started = time.monotonic()
        assert client.post(f"/api/v1/jobs/{claim.job_id}/cancel").json()["status"] == "cancelled"
        worker.join(timeout=10)
        assert not worker.is_alive() and time.monotonic() - started < 5
        assert stored == [False]
        job = client.get(f"/api/v1/jobs/{claim.job_id}").json()
        assert job["status"] == "cancelled"
        assert client.get(f"/api/v1/runs/{run['id']}/results").json()["pis"] == {}

"""The Celery job backend for real: Redis (CI's, see .ci/run), two ``celery worker`` processes,
jobs submitted through the HTTP API (ASGI client), real PI programs, on PostgreSQL (the database
of workers on several hosts; a worker killed on SQLite: test_jobs_worker_kill.py; the queue's
claims, leases and stores on both: test_jobs_queue.py).

Messages the broker lost are re-sent from the database by a worker's sweeper. A worker killed
mid-job (SIGKILL of its whole process tree) loses nothing: the surviving worker's sweeper
re-queues the job when its lease expires and runs it; the result is stored once, and a task
delivered again for a finished job is skipped.
"""

from __future__ import annotations

import os
import sys
import time
import uuid
from contextlib import contextmanager
from pathlib import Path

import pytest
from helpers.api import create_experiment, make_settings, upload_robot, upload_run, wait_run
from helpers.auth import api_client
from helpers.celery_local import LocalWorkers, forget_queue, settings_env
from helpers.data import STS_EXPERIMENT, STS_TRIALS, service_url
from sqlalchemy import func, select

from app.db.models import Job, Result
from app.jobs.celery_app import CelerySettings

pytestmark = [pytest.mark.redis, pytest.mark.slow, pytest.mark.timeout(180)]

#: the local runner's command with a 1 s pause first, so that a job is reliably killed mid-run
SLOW_PI_COMMAND = [
    "sh",
    "-c",
    'sleep 1; exec "$0" "$@"',
    sys.executable,
    "-m",
    "pi_algorithms.cli",
    "run_pi",
]


@contextmanager
def cluster(tmp_path: Path, db_url: str, monkeypatch, **overrides):
    """The API (ASGI client, Celery backend) and two workers (not started) on one database and
    Redis queue; yields ``(workers, client, broker_url, queue)``.
    """
    broker_url = service_url("PIBENCH_TEST_REDIS_URL")
    celery_settings = CelerySettings(
        broker_url=broker_url, queue=f"pibench-test-{uuid.uuid4().hex[:8]}"
    )
    settings = make_settings(tmp_path, db_url, job_backend="celery", workers=0, **overrides)
    for key, value in settings_env(settings, celery_settings).items():
        if key.startswith("PIBENCH_CELERY_"):
            monkeypatch.setenv(key, value)  # the API's producer
    (tmp_path / "tmp").mkdir()
    workers = LocalWorkers({**os.environ, **settings_env(settings, celery_settings),
                            "TMPDIR": str(tmp_path / "tmp")}, tmp_path)
    try:
        with api_client(settings) as client:  # migrates before the workers start
            yield workers, client, broker_url, celery_settings.queue
    finally:
        workers.stop()
        forget_queue(broker_url, celery_settings.queue)


def submit_run(client, trial: str = STS_TRIALS[0]) -> dict:
    """Upload the REEM-C robot and one real trial: its PI jobs are queued."""
    robot = upload_robot(client)
    assert robot.status_code == 201, robot.text
    experiment = create_experiment(client, robot.json()["id"])
    response = upload_run(client, experiment["id"], STS_EXPERIMENT / trial)
    assert response.status_code == 201, response.text
    return response.json()


def job_rows(client, run_ids) -> list[Job]:
    with client.app.state.runtime.sessions() as session:
        return list(session.scalars(select(Job).where(Job.run_id.in_(run_ids)).order_by(Job.id)))


def result_counts(client, run_ids) -> dict[int, tuple[int, int]]:
    """Job id -> (result rows, distinct PI names)."""
    stmt = (select(Result.job_id, func.count(), func.count(func.distinct(Result.pi_name)))
            .where(Result.run_id.in_(run_ids)).group_by(Result.job_id))
    with client.app.state.runtime.sessions() as session:
        return {job_id: (n, distinct) for job_id, n, distinct in session.execute(stmt)}


def assert_results_stored_once(client, run: dict) -> None:
    """Every job of the run stored its PI values, each exactly once, and the API serves them."""
    job_ids = {j["id"] for j in run["jobs"]}
    counts = result_counts(client, [run["id"]])
    assert set(counts) == job_ids
    assert all(n == distinct > 0 for n, distinct in counts.values()), counts
    served = client.get(f"/api/v1/runs/{run['id']}/results").json()
    assert served["status"] == "succeeded"
    assert len(served["pis"]) == sum(n for n, _ in counts.values())


def wait_for(predicate, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while not (value := predicate()):
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)
    return value


@pytest.mark.parametrize("db_url", ["postgres"], indirect=True)
def test_two_workers_one_killed_mid_job_every_job_completes_once(tmp_path, db_url, monkeypatch):
    with cluster(tmp_path, db_url, monkeypatch, pi_command=SLOW_PI_COMMAND) as (
        c,
        client,
        broker_url,
        queue,
    ):
        run = submit_run(client)
        # the broker loses the messages before any worker runs: the database still has the jobs
        forget_queue(broker_url, queue)
        for name in ("w1", "w2"):
            c.start(name)
        c.wait_ready()
        running = wait_for(lambda: next((j for j in job_rows(client, [run["id"]])
                                         if j.status == "running" and j.lease_owner), None),
                           60, "a running job")
        victim = c.owner_of(running.lease_owner)
        c.kill(victim)
        survivor = next(n for n in c.procs if n != victim)

        done = wait_run(client, run["id"], timeout=120)
        assert done["status"] == "succeeded", (done, c.log(survivor))
        jobs = {j.id: j for j in job_rows(client, [run["id"]])}
        assert len(jobs) == len(run["jobs"]) >= 2
        assert all(j.status == "succeeded" and j.runner == "local" for j in jobs.values())
        killed = jobs[running.id]
        assert killed.attempts == 2 and killed.error is None
        assert all(j.attempts == 1 for j in jobs.values() if j.id != killed.id)
        # a sweeper re-sent the jobs the broker had lost
        resent = f"re-sent job(s) {sorted(jobs)}: queued, but not in the broker"
        assert any(resent in c.log(n) for n in c.procs)
        # the survivor's sweeper re-queued the dead worker's job and ran it
        assert f"re-queued job(s) [{killed.id}]" in c.log(survivor)
        assert f"job {killed.id} ({killed.pi_program}) attempt 2 on " in c.log(survivor)
        assert_results_stored_once(client, run)

        # deliver the task of a finished job again: nobody claims it, nothing is stored twice
        counts = result_counts(client, [run["id"]])
        client.app.state.runtime.backend.enqueue([killed.id])
        wait_for(lambda: f"job {killed.id} skipped: succeeded" in c.log(survivor), 30,
                 "the duplicate to be skipped")
        after = {j.id: (j.status, j.attempts, j.finished_at) for j in job_rows(client, [run["id"]])}
        assert after == {j.id: (j.status, j.attempts, j.finished_at) for j in jobs.values()}
        assert result_counts(client, [run["id"]]) == counts

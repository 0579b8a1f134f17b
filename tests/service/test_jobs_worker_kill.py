"""A standalone ``pibench worker`` killed (SIGKILL) in the middle of a job: its PI program dies
with it, the lease expires, another worker process re-runs the job, stores its results exactly
once and removes the dead worker's job dir. Cancelling a running job stops the program and keeps
its log. Real PI programs on a real REEM-C trial; the kill on SQLite (on PostgreSQL:
test_celery_workers.py), the cancel on PostgreSQL; the queue's claims, leases and cancels on both:
test_jobs_queue.py.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml
from helpers.api import create_experiment, make_settings, upload_robot, upload_run, wait_run
from helpers.auth import api_client
from helpers.data import REPO, STS_EXPERIMENT
from sqlalchemy import func, select

from app.db.models import Job, Result


def one_program_protocol(folder: Path) -> Path:
    """The sit-to-stand protocol with ``balance`` as its only PI program (one job per run)."""
    doc = yaml.safe_load((REPO / "protocols" / "sts_chair_height.yaml").read_text())
    doc.update(id="sts_balance_only", pi_algo=[{"name": "balance", "description": "balance PIs"}])
    folder.mkdir()
    (folder / "sts_balance_only.yaml").write_text(yaml.safe_dump(doc))
    return folder


def children(pid: int) -> list[int]:
    """Live (not zombie) child processes of ``pid``, from /proc."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid and fields[0] not in "ZX":
            found.append(int(stat.parent.name))
    return found


def alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] not in "ZX"
    except OSError:
        return False


def start_worker(settings, **env_vars: str) -> subprocess.Popen:
    """``pibench worker`` on the test's database; each PI program a fresh interpreter, a child of
    the worker itself (no warm processes to start for the one job of the run).
    """
    env = dict(os.environ, **env_vars, PIBENCH_PI_WARM="0", PIBENCH_DATA_DIR=str(settings.data_dir),
               PIBENCH_JOB_WORK_DIR=str(settings.job_work_dir),
               PIBENCH_DATABASE_URL=settings.database_url, PIBENCH_LEASE_SECONDS="2",
               PIBENCH_HEARTBEAT_SECONDS="0.3", PIBENCH_SWEEP_SECONDS="0.3",
               PIBENCH_POLL_SECONDS="0.1", PIBENCH_PROTOCOLS_DIR=str(settings.protocols_dir),
               PIBENCH_BASE_PROGRAMS="[]")
    return subprocess.Popen([sys.executable, "-m", "pi_algorithms.cli", "worker", "--threads", "2"],
                            env=env, cwd=REPO, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def module_robot_id(client) -> int:
    """The robot of the module's database: uploaded by the first test, 409 with its id after."""
    robot = upload_robot(client).json()
    return robot.get("id") or robot["error"]["robot_id"]


@pytest.fixture(scope="module")
def data_dir(db_url, tmp_path_factory) -> Path:
    """The file store of the module's database: the tests share the robot the first uploads."""
    return tmp_path_factory.mktemp("data")


@pytest.mark.parametrize("db_url", ["sqlite"], indirect=True)
def test_killed_worker_job_is_rerun_and_stored_once(tmp_path, db_url, data_dir):
    settings = make_settings(tmp_path, db_url, data_dir=data_dir, job_backend="none",
                             base_programs=[],
                             protocols_dir=one_program_protocol(tmp_path / "protocols"),
                             job_work_dir=tmp_path / "work")
    with api_client(settings) as client:
        sessions = client.app.state.runtime.sessions
        experiment = create_experiment(client, module_robot_id(client), "sts_balance_only")
        run = upload_run(client, experiment["id"], STS_EXPERIMENT / "498_125").json()
        assert [j["pi_program"] for j in run["jobs"]] == ["balance"]
        slow = tmp_path / "slow_run_pi.py"  # the real run_pi after 30 s: still running when killed
        slow.write_text("import runpy, sys, time\ntime.sleep(30)\nsys.argv[1:1] = ['run_pi']\n"
                        "runpy.run_module('pi_algorithms.cli', run_name='__main__')\n")
        first = start_worker(settings, PIBENCH_PI_COMMAND=json.dumps([sys.executable, str(slow)]))
        try:
            deadline = time.monotonic() + 60
            victim, program = None, []
            while victim is None or not program:
                assert time.monotonic() < deadline and first.poll() is None, "no job started"
                with sessions() as s:
                    victim = s.scalar(select(Job).where(Job.run_id == run["id"],
                                                        Job.status == "running"))
                program = children(first.pid)  # run_pi, in a session of its own
                time.sleep(0.02)
            os.killpg(first.pid, signal.SIGKILL)  # the worker and its threads die mid-job
            first.wait()
        finally:
            if first.poll() is None:
                os.killpg(first.pid, signal.SIGKILL)
        assert victim.attempts == 1 and f":{first.pid}:" in victim.lease_owner
        assert os.getpgid(program[0]) != first.pid  # not reached by the killpg above
        deadline = time.monotonic() + 5
        while alive(program[0]):  # PR_SET_PDEATHSIG: the program dies with its worker
            assert time.monotonic() < deadline, f"run_pi {program[0]} outlived its worker"
            time.sleep(0.02)
        orphans = list(settings.job_work_dir.iterdir())
        assert [p.name.split("-")[0] for p in orphans] == [f"job{victim.id}"]

        second = start_worker(settings)
        try:
            done = wait_run(client, run["id"], timeout=90)
        finally:
            second.send_signal(signal.SIGTERM)
            assert second.wait(timeout=30) == 0

        assert done["status"] == "succeeded"
        assert list(settings.job_work_dir.iterdir()) == []  # the orphan and its own dir are gone
        with sessions() as s:
            job = s.get(Job, victim.id)
            assert job.status == "succeeded" and job.attempts == 2
            assert f":{second.pid}:" not in (job.lease_owner or "")  # lease released
            per_job = s.execute(
                select(Result.job_id, func.count(), func.count(Result.pi_name.distinct()))
                .where(Result.run_id == run["id"])
                .group_by(Result.job_id)
            ).all()
        assert {job_id for job_id, _, _ in per_job} == {j["id"] for j in done["jobs"]}
        assert all(n == distinct for _, n, distinct in per_job)
        results = client.get(f"/api/v1/runs/{run['id']}/results").json()
        assert results["pis"]["zmp_bos_distance_mean"]["type"] == "scalar"


@pytest.mark.parametrize("db_url", ["postgres"], indirect=True)
def test_cancel_stops_a_running_job(tmp_path, db_url, data_dir):
    """Cancel through the API: the worker's heartbeat sees it and kills the program at once."""
    from app.jobs.backend import PollingBackend
    from app.jobs.executor import JobExecutor
    from app.jobs.runners.local import LocalRunner

    slow, printed = tmp_path / "slow_run_pi.py", tmp_path / "printed"
    slow.write_text(f"import pathlib, time\nprint('computing', flush=True)\n"
                    f"pathlib.Path({str(printed)!r}).touch()\ntime.sleep(60)\n")
    settings = make_settings(tmp_path, db_url, data_dir=data_dir, job_backend="none",
                             base_programs=[], pi_command=[sys.executable, str(slow)],
                             protocols_dir=one_program_protocol(tmp_path / "protocols"))
    with api_client(settings) as client:
        runtime = client.app.state.runtime
        experiment = create_experiment(client, module_robot_id(client), "sts_balance_only")
        run = upload_run(client, experiment["id"], STS_EXPERIMENT / "477_104").json()
        backend = PollingBackend(runtime.queue)
        claim = backend.claim("test-worker", run["jobs"][0]["id"])
        executor = JobExecutor(runtime.sessions, runtime.store, settings,
                               LocalRunner.from_settings(settings))
        stored: list[bool] = []
        worker = threading.Thread(target=lambda: stored.append(executor.execute(claim, backend)))
        worker.start()
        deadline = time.monotonic() + 60
        while not printed.exists():  # it printed its line: the log has it (load may delay it)
            assert time.monotonic() < deadline and worker.is_alive(), "the program did not start"
            time.sleep(0.02)
        assert client.get(f"/api/v1/jobs/{claim.job_id}").json()["status"] == "running"
        started = time.monotonic()
        assert client.post(f"/api/v1/jobs/{claim.job_id}/cancel").json()["status"] == "cancelled"
        worker.join(timeout=10)
        assert not worker.is_alive() and time.monotonic() - started < 5
        assert stored == [False]
        job = client.get(f"/api/v1/jobs/{claim.job_id}").json()
        assert job["status"] == "cancelled" and job["log"] == "computing\n"
        assert job["exit_code"] == -9 and "cancelled" in job["error"]
        assert client.get(f"/api/v1/runs/{run['id']}/results").json()["pis"] == {}

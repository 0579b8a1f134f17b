"""Throughput of PI jobs with 1 and 2 Celery workers, and the end-to-end latency of each job.

A batch of REEM-C runs (the two bundled sit-to-stand trials, repeated) is uploaded through the
HTTP API (in-process ASGI client, Celery backend); ``celery worker --concurrency 1`` processes
run the PI jobs with the local runner against one database (SQLite by default, or
``--database-url``) and one Redis (``--redis-url``; by default a private ``redis-server`` on a
free loopback port). Per worker count, with a fresh database each time:

- throughput: jobs / (last job finished - first upload accepted), jobs/s;
- latency of each job: finished - its run's upload accepted (queue wait + run), s: p50/p90/max;
- run time of each job: finished - started, s (median).

    python3 benchmarks/worker_throughput.py                # 50 runs, 1 and 2 workers
    python3 benchmarks/worker_throughput.py --runs 10 --workers 2 --json out.json
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import subprocess
import sys
import tempfile
import time
import uuid
from contextlib import ExitStack, contextmanager
from pathlib import Path

import numpy as np
import yaml
from fastapi.testclient import TestClient
from sqlalchemy import select

from app.core.config import Settings
from app.db.base import as_utc
from app.db.models import Job, Run
from app.jobs.celery_app import CelerySettings
from app.main import create_app

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))  # the local Celery workers of the tests
from helpers.celery_local import LocalWorkers, forget_queue, settings_env  # noqa: E402

SAMPLE = REPO / "sample_data" / "reemc_sts"
TRIALS = ("477_104", "498_125")
PROTOCOL = "sts_chair_height"


@contextmanager
def private_redis():
    """A throw-away ``redis-server`` on a free loopback port; yields its URL."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen(
        [
            "redis-server",
            "--bind",
            "127.0.0.1",
            "--port",
            str(port),
            "--save",
            "",
            "--appendonly",
            "no",
        ],
        stdout=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 10
        while (
            subprocess.run(
                ["redis-cli", "-p", str(port), "ping"], capture_output=True
            ).stdout.strip()
            != b"PONG"
        ):
            if time.monotonic() > deadline:
                raise TimeoutError("redis-server did not start")
            time.sleep(0.1)
        yield f"redis://127.0.0.1:{port}/0"
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def protocol_dir(dest: Path, programs: list[str]) -> Path:
    """The sit-to-stand protocol with ``programs`` as its PI programs (same id)."""
    protocol = yaml.safe_load((REPO / "protocols" / f"{PROTOCOL}.yaml").read_text())
    protocol["pi_algo"] = [{"name": p, "description": p} for p in programs]
    dest.mkdir()
    (dest / f"{PROTOCOL}.yaml").write_text(yaml.safe_dump(protocol))
    return dest


def upload_batch(client: TestClient, runs: int) -> None:
    robot_yaml, urdf = SAMPLE / "robot.yaml", SAMPLE / "reemc_identified.urdf"
    with open(robot_yaml, "rb") as y, open(urdf, "rb") as u:
        robot = client.post(
            "/api/v1/robots", files={"robot_yaml": ("robot.yaml", y), "urdf": (urdf.name, u)}
        )
    robot.raise_for_status()
    experiment = client.post(
        "/api/v1/experiments",
        json={"protocol_id": PROTOCOL, "robot_id": robot.json()["id"], "name": "throughput"},
    )
    experiment.raise_for_status()
    for i in range(runs):
        trial = SAMPLE / TRIALS[i % len(TRIALS)]
        with ExitStack() as stack:
            files = [
                ("files", (p.name, stack.enter_context(open(p, "rb"))))
                for p in sorted(trial.glob("*.csv"))
            ]
            response = client.post(
                f"/api/v1/experiments/{experiment.json()['id']}/runs",
                files=files,
                data={
                    "chair_height_pct": "100",
                    "foot_position_pct": "25",
                    "repetition": str(i + 1),
                },
            )
        response.raise_for_status()


def wait_done(client: TestClient, timeout: float) -> list[tuple]:
    """(run created, job started, job finished, status) of every job once none is active."""
    sessions = client.app.state.runtime.sessions
    deadline = time.monotonic() + timeout
    while True:
        with sessions() as session:
            rows = session.execute(
                select(Run.created_at, Job.started_at, Job.finished_at, Job.status).join(
                    Job, Job.run_id == Run.id
                )
            ).all()
        if rows and all(r.status not in ("queued", "running") for r in rows):
            return rows
        if time.monotonic() > deadline:
            raise TimeoutError("jobs still active")
        time.sleep(0.2)


def measure(workers: int, runs: int, programs: list[str], broker_url: str, database_url: str | None,
            timeout: float) -> dict:
    with tempfile.TemporaryDirectory(prefix="pibench-bench-") as tmp:
        tmp = Path(tmp)
        settings = Settings(
            data_dir=tmp / "data",
            database_url=database_url or f"sqlite:///{tmp / 'pibench.db'}",
            protocols_dir=protocol_dir(tmp / "protocols", programs),
            base_programs=[],
            job_backend="celery",
            workers=0,
            auth="local",
        )
        celery_settings = CelerySettings(
            broker_url=broker_url, queue=f"pibench-bench-{uuid.uuid4().hex[:8]}"
        )
        env = settings_env(settings, celery_settings)
        os.environ.update({k: v for k, v in env.items() if k.startswith("PIBENCH_CELERY_")})
        fleet = LocalWorkers({**os.environ, **env}, tmp)
        try:
            with TestClient(create_app(settings)) as client:
                for i in range(workers):
                    fleet.start(f"w{i + 1}")
                fleet.wait_ready()
                t0 = time.time()
                upload_batch(client, runs)
                rows = wait_done(client, timeout)
        finally:
            fleet.stop()
            forget_queue(broker_url, celery_settings.queue)
    created = np.array([as_utc(r.created_at).timestamp() for r in rows])
    started = np.array([as_utc(r.started_at).timestamp() for r in rows])
    finished = np.array([as_utc(r.finished_at).timestamp() for r in rows])
    latency = finished - created
    return {
        "workers": workers, "runs": runs, "jobs": len(rows),
        "succeeded": sum(r.status == "succeeded" for r in rows),
        "wall_s": round(float(finished.max() - min(created.min(), t0)), 2),
        "jobs_per_s": round(len(rows) / float(finished.max() - created.min()), 3),
        "latency_p50_s": round(float(np.percentile(latency, 50)), 2),
        "latency_p90_s": round(float(np.percentile(latency, 90)), 2),
        "latency_max_s": round(float(latency.max()), 2),
        "job_run_median_s": round(float(np.median(finished - started)), 2),
        "load_avg_1min": round(os.getloadavg()[0], 2),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument(
        "--programs",
        nargs="+",
        default=["balance"],
        help="PI programs per run (default: balance, every balance PI + metrics.csv)",
    )
    parser.add_argument("--redis-url", default=os.environ.get("PIBENCH_TEST_REDIS_URL"))
    parser.add_argument(
        "--database-url", default=None, help="default: a fresh SQLite file per measurement"
    )
    parser.add_argument("--timeout", type=float, default=1800.0)
    parser.add_argument("--json", type=Path, default=None, help="also write the results here")
    args = parser.parse_args()

    with ExitStack() as stack:
        broker_url = args.redis_url or stack.enter_context(private_redis())
        results = [measure(n, args.runs, args.programs, broker_url, args.database_url, args.timeout)
                   for n in args.workers]
    print(
        f"{'workers':>7} {'jobs':>5} {'ok':>4} {'wall s':>7} {'jobs/s':>7} {'p50 s':>6} "
        f"{'p90 s':>6} "
        f"{'max s':>6} {'run s':>6} {'load':>5}"
    )
    for r in results:
        print(
            f"{r['workers']:>7} {r['jobs']:>5} {r['succeeded']:>4} {r['wall_s']:>7} "
            f"{r['jobs_per_s']:>7} "
            f"{r['latency_p50_s']:>6} {r['latency_p90_s']:>6} {r['latency_max_s']:>6} "
            f"{r['job_run_median_s']:>6} {r['load_avg_1min']:>5}"
        )
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

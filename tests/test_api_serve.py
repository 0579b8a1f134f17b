"""``pibench serve`` on uvicorn (127.0.0.1): the embedded default loads the bundled REEM-C robot,
the protocols and a sit-to-stand experiment with both real trials, once, and serves /docs."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from contextlib import contextmanager

import httpx

from conftest import REPO, STS_TRIALS


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextmanager
def serve(data_dir, *extra: str):
    port = free_port()
    env = dict(os.environ, PIBENCH_DATA_DIR=str(data_dir), PIBENCH_WORKERS="0")
    env.pop("PIBENCH_DATABASE_URL", None)
    proc = subprocess.Popen([sys.executable, "-m", "pi_algorithms.cli", "serve", "--port", str(port),
                             *extra], env=env, cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while True:
            assert proc.poll() is None, proc.stdout.read()
            assert time.monotonic() < deadline, "pibench serve did not come up"
            try:
                if httpx.get(f"{url}/api/v1/health", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                time.sleep(0.1)
        yield url
    finally:
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 0


def test_serve_loads_the_samples_once(tmp_path):
    with serve(tmp_path / "data") as url:
        health = httpx.get(f"{url}/api/v1/health").json()
        assert health == {"status": "ok", "database": "sqlite", "runner": "local",
                          "job_backend": "PollingBackend"}
        assert httpx.get(f"{url}/docs").status_code == 200
        assert "/api/v1/runs/{run_id}/results" in httpx.get(f"{url}/openapi.json").json()["paths"]
        robots = httpx.get(f"{url}/api/v1/robots").json()["items"]
        assert [r["name"] for r in robots] == ["reemc"]
        experiments = httpx.get(f"{url}/api/v1/experiments").json()["items"]
        assert len(experiments) == 1 and experiments[0]["protocol_id"] == "sts_chair_height"
        runs = httpx.get(f"{url}/api/v1/experiments/{experiments[0]['id']}/runs").json()
        assert [r["condition"]["trial"] for r in runs["items"]] == list(STS_TRIALS)
        assert all(len(r["jobs"]) == 3 and r["status"] == "queued" for r in runs["items"])
    assert (tmp_path / "data" / "pibench.db").is_file()
    with serve(tmp_path / "data") as url:  # a restart finds the samples and adds nothing
        assert httpx.get(f"{url}/api/v1/experiments").json()["total"] == 1
        assert httpx.get(f"{url}/api/v1/robots").json()["total"] == 1


def test_serve_without_samples(tmp_path):
    with serve(tmp_path / "data", "--no-samples") as url:
        assert httpx.get(f"{url}/api/v1/robots").json()["total"] == 0
        assert httpx.get(f"{url}/api/v1/protocols").json()["total"] >= 2

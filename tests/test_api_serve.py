"""``pibench serve`` on uvicorn (127.0.0.1): the embedded default loads the bundled REEM-C robot,
the protocols and one sit-to-stand experiment per protocol of its real trials, once, and serves
/docs.
"""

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

from app.services.accounts import read_credentials


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextmanager
def serve(data_dir, *extra: str, env: dict[str, str] | None = None, process: list | None = None,
          log=None):
    """``pibench serve`` on a free port with ``env`` added; yields its URL (``process``, when
    given, receives the server's ``Popen``; ``log``, a path, receives its output).
    """
    port = free_port()
    env = dict(os.environ, PIBENCH_DATA_DIR=str(data_dir), PIBENCH_WORKERS="0", **(env or {}))
    env.pop("PIBENCH_DATABASE_URL", None)
    output = open(log, "w") if log is not None else subprocess.PIPE
    proc = subprocess.Popen(
        [sys.executable, "-m", "pi_algorithms.cli", "serve", "--port", str(port), *extra],
        env=env,
        cwd=REPO,
        stdout=output,
        stderr=subprocess.STDOUT,
        text=True,
    )
    if process is not None:
        process.append(proc)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 180  # generous: CI machines may be loaded
        while True:
            assert proc.poll() is None, proc.stdout.read() if proc.stdout else open(log).read()
            assert time.monotonic() < deadline, "pibench serve did not come up"
            try:
                if httpx.get(f"{url}/api/v1/health", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                time.sleep(0.1)
        yield url
    finally:
        proc.send_signal(signal.SIGINT)
        code = proc.wait(timeout=30)
        if log is not None:
            output.close()
        assert code == 0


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
        runs = {
            e["protocol_id"]: httpx.get(f"{url}/api/v1/experiments/{e['id']}/runs").json()["items"]
            for e in experiments
        }
        assert len(experiments) == 2 and set(runs) == {"sts_chair_height", "sts_foot_position"}
        # the conditions come from the trials' condition.yaml (docs/protocols.md)
        p1, = runs["sts_chair_height"]
        p2, = runs["sts_foot_position"]
        assert p1["condition"] == {"protocol": "sts_chair_height", "chair_height_pct": 115,
                                   "foot_position_pct": 25, "repetition": 1, "trial": STS_TRIALS[0]}
        assert p2["condition"] == {"protocol": "sts_foot_position", "chair_height_pct": 120,
                                   "foot_position_pct": 30, "repetition": 1, "trial": STS_TRIALS[1]}
        assert all(len(r["jobs"]) == 3 and r["status"] == "queued" for r in (p1, p2))
    assert (tmp_path / "data" / "pibench.db").is_file()
    # the local admin, made on first start
    credentials = tmp_path / "data" / "admin-credentials.txt"
    assert credentials.stat().st_mode & 0o777 == 0o600
    token = read_credentials(credentials)["token"]
    with serve(tmp_path / "data") as url:  # a restart finds the samples and adds nothing
        assert httpx.get(f"{url}/api/v1/experiments").json()["total"] == 2
        assert httpx.get(f"{url}/api/v1/robots").json()["total"] == 1
        # on loopback: local single-user mode; the token works as well; browsers need a session
        assert httpx.get(f"{url}/api/v1/auth/me").json()["via"] == "local"
        me = httpx.get(f"{url}/api/v1/auth/me", headers={"Authorization": f"Bearer {token}"}).json()
        assert (me["via"], me["name"], me["scope"]) == ("token", "admin", "admin")
        assert httpx.post(f"{url}/api/v1/robots").status_code == 422  # a caller, a bad body
        assert (
            httpx.post(
                f"{url}/api/v1/robots", headers={"Origin": "http://evil.example"}
            ).status_code
            == 403
        )
    assert read_credentials(credentials)["token"] == token  # written once


def test_serve_without_samples(tmp_path):
    with serve(tmp_path / "data", "--no-samples") as url:
        assert httpx.get(f"{url}/api/v1/robots").json()["total"] == 0
        assert httpx.get(f"{url}/api/v1/protocols").json()["total"] >= 2

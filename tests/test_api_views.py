"""The cached run views: fresh entries cost no query, a stale one is re-checked by one request
while the others keep being served, and a finished job shows within the TTL."""

from __future__ import annotations

import time

from fastapi.testclient import TestClient

from conftest import STS_EXPERIMENT
from test_api_fixtures import create_experiment, make_settings, upload_robot, upload_run

from app.jobs.queue import JobOutcome
from app.main import create_app
from app.services.views import TTL_SECONDS, ViewCache


def test_view_cache_refresh_protocol():
    cache = ViewCache(ttl=0.05)
    built = []
    make = lambda: built.append(1) or b"v1"  # noqa: E731
    assert cache.fresh(("r", 1)) is None
    assert cache.get(("r", 1), (1,), make) == b"v1" and cache.fresh(("r", 1)) == b"v1"
    time.sleep(0.06)
    assert cache.fresh(("r", 1)) is None  # this caller re-checks ...
    assert cache.fresh(("r", 1)) == b"v1"  # ... the others are served meanwhile
    assert cache.get(("r", 1), (1,), make) == b"v1" and built == [1]  # same version: not rebuilt
    time.sleep(0.06)
    assert cache.fresh(("r", 1)) is None
    cache.release(("r", 1))  # the re-check failed: the next caller tries again
    assert cache.fresh(("r", 1)) is None
    assert cache.get(("r", 1), (2,), lambda: b"v2") == b"v2"


def test_results_view_follows_jobs_within_the_ttl(tmp_path):
    settings = make_settings(tmp_path, f"sqlite:///{tmp_path / 'db.sqlite'}", job_backend="none")
    with TestClient(create_app(settings)) as client:
        experiment = create_experiment(client, upload_robot(client).json()["id"])
        run = upload_run(client, experiment["id"], STS_EXPERIMENT / "477_104").json()
        url = f"/api/v1/runs/{run['id']}/results"
        assert client.get(url).json() == {"run_id": run["id"], "status": "queued", "pis": {},
                                          "by_program": {}}
        queue = client.app.state.runtime.queue
        claim = queue.claim("w", run["jobs"][0]["id"])
        assert queue.finish(claim, JobOutcome("local", "x", None, 0, "", pis={
            "a": {"type": "scalar", "value": 1.0}}))
        time.sleep(TTL_SECONDS + 0.1)
        body = client.get(url).json()
        assert body["pis"] == {"a": {"type": "scalar", "value": 1.0}}
        assert body["by_program"] == {"balance": body["pis"]} and body["status"] == "running"
        assert client.get(f"/api/v1/runs/{run['id']}").json()["jobs"][0]["status"] == "succeeded"
        assert client.get("/api/v1/runs/999/results").status_code == 404

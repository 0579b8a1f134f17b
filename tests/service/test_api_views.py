"""The cached run views: fresh entries cost no query, a stale one is re-checked by one request
while the others keep being served, and a finished job shows within the TTL; only entries of
public runs are served from memory (others after an access check: tests/service/test_auth.py).
"""

from __future__ import annotations

import json
import time
from contextlib import contextmanager

import pytest
from helpers.api import create_experiment, make_settings, upload_robot, upload_run
from helpers.auth import api_client
from helpers.data import STS_EXPERIMENT

from app.jobs.queue import JobOutcome
from app.services.results import metrics_json
from app.services.views import TTL_SECONDS, ViewCache
from pi_algorithms.errors import InputError
from pi_algorithms.outputs.metrics_table import METRICS_COLUMNS


def _settings(tmp_path):
    """A SQLite service without a job backend: the jobs stay queued unless a test completes them."""
    return make_settings(tmp_path, f"sqlite:///{tmp_path / 'db.sqlite'}", job_backend="none")


@contextmanager
def _client_and_queued_run(tmp_path):
    """A client of that service and a real trial uploaded to it (its jobs queued)."""
    with api_client(_settings(tmp_path)) as client:
        experiment = create_experiment(client, upload_robot(client).json()["id"])
        yield client, upload_run(client, experiment["id"], STS_EXPERIMENT / "477_104").json()


def test_view_cache_refresh_protocol():
    cache = ViewCache(ttl=0.05)
    built = []
    make = lambda: built.append(1) or b"v1"  # noqa: E731
    assert cache.fresh(("r", 1)) is None
    assert cache.get(("p", 1), (1,), lambda: b"private") == b"private"  # not public: never served
    assert cache.fresh(("p", 1)) is None and cache.peek(("p", 1)) is None
    assert cache.get(("r", 1), (1,), make, public=True) == b"v1" and cache.fresh(("r", 1)) == b"v1"
    time.sleep(0.06)
    assert cache.peek(("r", 1)) is None and cache.peek(("r", 2)) is None  # stale; claims nothing
    assert cache.fresh(("r", 1)) is None  # this caller re-checks ...
    assert cache.fresh(("r", 1)) == b"v1"  # ... the others are served meanwhile
    assert cache.get(("r", 1), (1,), make, public=True) == b"v1" and built == [1]  # same version
    time.sleep(0.06)
    assert cache.fresh(("r", 1)) is None
    cache.release(("r", 1))  # the re-check failed: the next caller tries again
    assert cache.fresh(("r", 1)) is None
    assert cache.get(("r", 1), (2,), lambda: b"v2", public=True) == b"v2"


def test_results_view_follows_jobs_within_the_ttl(tmp_path):
    with _client_and_queued_run(tmp_path) as (client, run):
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


def test_metrics_json_is_columnar_and_names_a_bad_cell(tmp_path):
    path = tmp_path / "metrics.csv"
    columns = {name: ["0.0", "0.0", "0.0"] for name in METRICS_COLUMNS}
    columns["time"], columns["com_x"] = ["0.0", "0.02", "0.04"], ["0.1", "nan", "inf"]
    path.write_text(
        "\n".join(",".join(row) for row in zip(*([n, *v] for n, v in columns.items()), strict=True))
    )
    answer = json.loads(metrics_json(path, 7))
    assert (answer["run_id"], answer["frames"], list(answer["columns"])) == (
        7,
        3,
        list(METRICS_COLUMNS),
    )
    assert answer["columns"]["time"] == [0.0, 0.02, 0.04] and answer["columns"]["com_x"] == [
        0.1,
        None,
        None,
    ]
    bad = ["0"] * len(METRICS_COLUMNS)
    bad[METRICS_COLUMNS.index("com_x")] = "abc"
    path.write_text(
        "\n".join([",".join(METRICS_COLUMNS), ",".join(["0"] * len(bad)), ",".join(bad)])
    )
    with pytest.raises(InputError) as err:
        metrics_json(path, 7)
    assert (err.value.row, err.value.column) == (3, "com_x")


def test_fresh_views_are_answered_before_routing(tmp_path):
    """The CachedViews middleware: byte-identical answers from memory; stale entries go through
    the route, which re-checks them (peek never claims the re-check). The run is published.
    """
    with api_client(_settings(tmp_path)) as client:
        robot_id = upload_robot(client).json()["id"]
        experiment = create_experiment(client, robot_id)
        client.patch(f"/api/v1/robots/{robot_id}", json={"published": True})
        client.patch(f"/api/v1/experiments/{experiment['id']}", json={"published": True})
        run = upload_run(client, experiment["id"], STS_EXPERIMENT / "477_104").json()
        base = f"/api/v1/runs/{run['id']}"
        for url in (
            base,
            f"{base}/results",
            f"{base}/results?format=json",
            f"{base}/results?format=csv",
        ):
            routed = client.get(url)  # a miss: the route builds the entry
            cached = client.get(url)  # fresh: answered by the middleware
            assert cached.status_code == routed.status_code == 200
            assert cached.content == routed.content
            assert cached.headers["content-type"] == routed.headers["content-type"]
            assert cached.headers["content-length"] == routed.headers["content-length"]
        cache = client.app.state.runtime.views
        assert cache.peek(("results", run["id"])) is not None
        cache.get(("run", 999), (), lambda: b'{"sentinel": true}', public=True)  # no such run
        assert client.get("/api/v1/runs/999").json() == {"sentinel": True}  # served from memory
        time.sleep(TTL_SECONDS + 0.1)
        assert cache.peek(("run", 999)) is None
        assert client.get("/api/v1/runs/999").status_code == 404  # stale: the route re-checks


def test_a_job_finished_in_this_process_shows_at_once(tmp_path):
    with _client_and_queued_run(tmp_path) as (client, run):
        url = f"/api/v1/runs/{run['id']}/results"
        assert client.get(url).json()["pis"] == {}  # cached now
        backend = client.app.state.runtime.backend
        claim = backend.claim("w", run["jobs"][0]["id"])
        assert backend.complete(claim, JobOutcome("local", "x", None, 0, "", pis={
            "a": {"type": "scalar", "value": 2.0}}))
        # no TTL wait
        assert client.get(url).json()["pis"] == {"a": {"type": "scalar", "value": 2.0}}

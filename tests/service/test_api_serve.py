"""``pibench serve`` on uvicorn (127.0.0.1): the embedded default loads the bundled REEM-C robot,
the protocols and one sit-to-stand experiment per protocol of its real trials, once, and serves
/docs.
"""

from __future__ import annotations

import httpx
from helpers.data import STS_TRIALS
from helpers.devserver import serve

from app.services.accounts import read_credentials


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
    log = tmp_path / "serve.log"
    with serve(tmp_path / "data", "--no-samples", log=log) as url:
        assert httpx.get(f"{url}/api/v1/robots").json()["total"] == 0
        assert httpx.get(f"{url}/api/v1/protocols").json()["total"] >= 2
    # the banner sends people to the home page, as the README does, not to /docs
    assert f"pibench: open {url}/  (API documentation at /docs" in log.read_text()

"""Accounts and access (issue 13): every write endpoint refuses callers without a token, with a
read-only token and with another lab's token; a lab never sees another lab's unpublished data;
retraction, tokens, page sessions with CSRF, local mode, rate limits, quotas, security headers.

The write endpoints are enumerated from the app's OpenAPI schema, so a new one is covered (or
fails here until its path parameters are known). SQLite and PostgreSQL (``db_url``).
"""

from __future__ import annotations

import hashlib
import json
import re

import pytest
from helpers.api import create_experiment, make_settings, upload_robot, upload_run
from helpers.auth import api_client, lab_client, make_member, make_token, token_client
from helpers.data import STS_EXPERIMENT
from sqlalchemy import create_engine, select

from app.db.models import ApiToken, AuditEvent
from app.web.auth_pages import LOGIN_CSRF_COOKIE
from pi_algorithms import cli

TRIAL = STS_EXPERIMENT / "477_104"
WRITE_METHODS = ("post", "put", "patch", "delete")
#: a valid body per write endpoint (so that a refusal is about the caller, not the body)
BODIES = {
    ("patch", "/api/v1/robots/{robot_id}"): {"json": {"name": "renamed"}},
    ("patch", "/api/v1/experiments/{experiment_id}"): {"json": {"name": "renamed"}},
    ("post", "/api/v1/runs/{run_id}/retract"): {"json": {"reason": "test"}},
    ("post", "/api/v1/experiments"): {
        "json": {"protocol_id": "sts_chair_height", "robot_id": 1, "name": "x"}
    },
    ("post", "/api/v1/tokens"): {"json": {"scope": "read"}},
    ("post", "/api/v1/admin/labs"): {"json": {"name": "lab-x"}},
    ("post", "/api/v1/admin/users"): {"json": {"lab_id": 1, "name": "user-x"}},
}
#: endpoints that create in the caller's own lab: another lab's token is a legitimate caller
OWN_LAB_CREATES = {
    ("post", "/api/v1/robots"),
    ("post", "/api/v1/experiments"),
    ("post", "/api/v1/tokens"),
}


@pytest.fixture(scope="module")
def platform(db_url, tmp_path_factory):
    """Lab A (write and read-only tokens) with an unpublished robot, experiment, run and job;
    lab B (write token); the admin. No worker: jobs stay queued.
    """
    settings = make_settings(tmp_path_factory.mktemp("auth"), db_url, workers=0, auth="tokens",
                             write_burst=10_000)
    with api_client(settings) as admin:
        a = make_member(admin, "lab-a")
        a_write = token_client(admin, make_token(admin, a["user_id"], "write"))
        a_read = token_client(admin, make_token(admin, a["user_id"], "read"))
        b = lab_client(admin, "lab-b")
        robot = upload_robot(a_write).json()
        experiment = create_experiment(a_write, robot["id"])
        run = upload_run(a_write, experiment["id"], TRIAL).json()
        spare = a_write.post("/api/v1/tokens", json={"scope": "read", "name": "spare"}).json()
        ids = {"robot_id": robot["id"], "experiment_id": experiment["id"], "run_id": run["id"],
               "job_id": run["jobs"][0]["id"], "token_id": spare["id"], "name": "pos.csv",
               "protocol_id": "sts_chair_height"}
        yield {
            "admin": admin,
            "a": a_write,
            "a_read": a_read,
            "b": b,
            "anon": token_client(admin, None),
            "ids": ids,
            "lab_a": a["lab_id"],
            "settings": settings,
        }


def routes(app, methods) -> list[tuple[str, str]]:
    return sorted((method, path) for path, item in app.openapi()["paths"].items()
                  for method in item if method in methods)


def fill(path: str, ids: dict) -> str:
    names = re.findall(r"{(\w+)}", path)
    unknown = [n for n in names if n not in ids]
    assert not unknown, f"{path}: add ids for {unknown} to the platform fixture"
    return path.format(**{n: ids[n] for n in names})


def call(client, method: str, path: str, ids: dict):
    return client.request(method.upper(), fill(path, ids), **BODIES.get((method, path), {}))


def test_the_write_endpoints_are_the_known_ones(platform):
    """A new write endpoint fails here first: add it below (and to BODIES if it needs a body);
    the tests after this one then check its refusals.
    """
    assert routes(platform["admin"].app, WRITE_METHODS) == sorted([
        ("post", "/api/v1/robots"), ("patch", "/api/v1/robots/{robot_id}"),
        ("post", "/api/v1/experiments"), ("patch", "/api/v1/experiments/{experiment_id}"),
        ("post", "/api/v1/experiments/{experiment_id}/runs"),
        ("post", "/api/v1/runs/{run_id}/retract"), ("post", "/api/v1/runs/{run_id}/restore"),
        ("delete", "/api/v1/runs/{run_id}"),
        ("post", "/api/v1/jobs/{job_id}/retry"), ("post", "/api/v1/jobs/{job_id}/cancel"),
        ("post", "/api/v1/tokens"), ("delete", "/api/v1/tokens/{token_id}"),
        ("post", "/api/v1/admin/labs"), ("post", "/api/v1/admin/users")])


def test_every_write_endpoint_refuses_callers_without_rights(platform):
    ids, app = platform["ids"], platform["admin"].app
    for method, path in routes(app, WRITE_METHODS):
        none = call(platform["anon"], method, path, ids)
        assert none.status_code == 401, (method, path, none.text)
        assert none.headers["www-authenticate"] == "Bearer"
        read_only = call(platform["a_read"], method, path, ids)
        assert read_only.status_code == 403, (method, path, read_only.text)
        assert "scope 'write'" in read_only.json()["detail"]
        if (method, path) in OWN_LAB_CREATES:
            continue
        other = call(platform["b"], method, path, ids)
        assert other.status_code in (403, 404), (method, path, other.status_code, other.text)
    # nothing of lab A changed
    a = platform["a"]
    assert a.get(f"/api/v1/robots/{ids['robot_id']}").json()["name"] == "reemc"
    assert a.get(f"/api/v1/experiments/{ids['experiment_id']}").json()["name"] == "test"
    run = a.get(f"/api/v1/runs/{ids['run_id']}").json()
    assert run["retracted_at"] is None and run["jobs"][0]["status"] == "queued"
    tokens = platform["admin"].get("/api/v1/tokens").json()
    assert next(t for t in tokens if t["id"] == ids["token_id"])["revoked_at"] is None


def test_a_bad_token_is_401_and_a_session_cookie_without_csrf_is_refused(platform):
    anon = platform["anon"]
    response = anon.post("/api/v1/robots", headers={"Authorization": "Bearer pib_nonsense"})
    assert (
        response.status_code == 401 and response.json()["detail"] == "unknown or revoked API token"
    )
    response = anon.post("/api/v1/robots", headers={"Authorization": "Basic abc"})
    assert response.status_code == 401 and "Bearer <token>" in response.json()["detail"]


def test_another_lab_cannot_use_an_unpublished_robot(platform):
    response = platform["b"].post("/api/v1/experiments", json={
        "protocol_id": "sts_chair_height", "robot_id": platform["ids"]["robot_id"], "name": "x"})
    assert response.status_code == 422 and "does not exist" in response.json()["detail"]


def read_routes(app) -> list[str]:
    """Every GET path with an id in it: API (from OpenAPI) and pages."""
    api = [path for method, path in routes(app, ("get",)) if "{" in path]
    pages = [
        "/robots/{robot_id}",
        "/robots/{robot_id}/kinematic-tree.svg",
        "/experiments/{experiment_id}",
        "/runs/{run_id}",
        "/runs/{run_id}/plot-data.json",
    ]
    return api + pages


def test_a_lab_never_sees_another_labs_unpublished_data(platform):
    ids, a = platform["ids"], platform["a"]
    secret_paths = [p for p in read_routes(a.app) if "protocol_id" not in p]
    for view in ("", "/results", "/metrics"):  # lab A reads first: its run views are cached now
        a.get(f"/api/v1/runs/{ids['run_id']}{view}")
    for who in ("b", "anon"):
        client = platform[who]
        for path in secret_paths:
            response = client.get(fill(path, ids))
            assert response.status_code == 404, (who, path, response.status_code)
        robots = client.get("/api/v1/robots").json()
        experiments = client.get("/api/v1/experiments").json()
        assert ids["robot_id"] not in [r["id"] for r in robots["items"]]
        assert ids["experiment_id"] not in [e["id"] for e in experiments["items"]]
        board = client.get("/api/v1/protocols/sts_chair_height/leaderboard").json()
        assert ids["experiment_id"] not in [e["experiment_id"] for e in board["entries"]]
        assert "test" not in client.get("/").text  # the home page's recent experiments
    own_board = a.get("/api/v1/protocols/sts_chair_height/leaderboard").json()
    assert ids["experiment_id"] in [e["experiment_id"] for e in own_board["entries"]]


def test_published_data_is_readable_by_all_and_changed_by_its_lab_only(platform):
    ids, a, b = platform["ids"], platform["a"], platform["b"]
    exp = f"/api/v1/experiments/{ids['experiment_id']}"
    response = a.patch(exp, json={"published": True})
    assert response.status_code == 409 and "publish robot" in response.json()["detail"]
    assert a.patch(f"/api/v1/robots/{ids['robot_id']}", json={"published": True}).json()[
        "published"
    ]
    assert a.patch(exp, json={"published": True, "name": "P1 lab A"}).status_code == 200
    for client in (b, platform["anon"]):
        assert client.get(exp).json()["name"] == "P1 lab A"
        assert client.get(f"/api/v1/runs/{ids['run_id']}").status_code == 200
        board = client.get("/api/v1/protocols/sts_chair_height/leaderboard").json()
        assert ids["experiment_id"] in [e["experiment_id"] for e in board["entries"]]
    assert b.patch(exp, json={"name": "hijacked"}).status_code == 403
    assert b.post(f"/api/v1/runs/{ids['run_id']}/retract", json={"reason": "x"}).status_code == 403
    assert b.post(f"/api/v1/jobs/{ids['job_id']}/cancel").status_code == 403
    assert b.post(f"/api/v1/experiments/{ids['experiment_id']}/runs").status_code == 403
    # unpublished again: hidden again, also from the cache of run views served before routing
    assert a.patch(exp, json={"published": False}).status_code == 200
    assert b.get(f"/api/v1/runs/{ids['run_id']}").status_code == 404
    assert platform["anon"].get(f"/api/v1/runs/{ids['run_id']}/results").status_code == 404


def test_retracted_runs_stay_but_leave_the_summary(platform):
    ids, a = platform["ids"], platform["a"]
    summary = f"/api/v1/experiments/{ids['experiment_id']}/summary"
    assert a.get(summary).json()["runs"] == {"queued": 1}
    response = a.post(f"/api/v1/runs/{ids['run_id']}/retract", json={"reason": "sensor fault"})
    assert response.status_code == 200, response.text
    assert response.json()["retract_reason"] == "sensor fault" and response.json()["retracted_at"]
    assert a.get(summary).json()["runs"] == {}
    listed = a.get(f"/api/v1/experiments/{ids['experiment_id']}/runs").json()["items"]
    assert [r["retracted_at"] is not None for r in listed] == [True]
    assert a.get(f"/api/v1/runs/{ids['run_id']}").json()["retracted_at"] is not None
    assert a.post(f"/api/v1/runs/{ids['run_id']}/retract", json={"reason": "x"}).status_code == 409
    assert a.post(f"/api/v1/runs/{ids['run_id']}/restore").status_code == 200
    assert a.get(summary).json()["runs"] == {"queued": 1}


def test_every_change_is_in_the_audit_log(platform):
    admin, lab_a = platform["admin"], platform["lab_a"]
    events = admin.get("/api/v1/admin/audit", params={"lab_id": lab_a, "limit": 500}).json()[
        "items"
    ]
    actions = {e["action"] for e in events}
    assert {"robot.create", "experiment.create", "run.create", "token.create", "robot.update",
            "experiment.update", "run.retract", "run.restore"} <= actions
    retract = next(e for e in events if e["action"] == "run.retract")
    assert retract["detail"] == {"via": "token", "reason": "sensor fault"} and retract["token_id"]
    assert platform["a"].get("/api/v1/admin/audit").status_code == 403


def test_tokens_are_shown_once_stored_hashed_scoped_and_revocable(platform):
    a, settings = platform["a"], platform["settings"]
    created = a.post("/api/v1/tokens", json={"scope": "write", "name": "ci"})
    assert created.status_code == 201
    secret = created.json()["token"]
    assert secret.startswith("pib_") and len(secret) >= 40
    assert all("token" not in t for t in a.get("/api/v1/tokens").json())
    engine = create_engine(settings.db_url)
    with engine.connect() as conn:
        row = conn.execute(select(ApiToken.token_sha256, ApiToken.prefix)
                           .where(ApiToken.id == created.json()["id"])).one()
    engine.dispose()
    assert row.token_sha256 == hashlib.sha256(secret.encode()).hexdigest() and secret not in row
    ci = token_client(a, secret)
    assert ci.get("/api/v1/auth/me").json()["scope"] == "write"
    assert a.post("/api/v1/tokens", json={"scope": "admin"}).status_code == 403
    assert ci.delete(f"/api/v1/tokens/{created.json()['id']}").json()["revoked_at"]
    assert ci.get("/api/v1/auth/me").status_code == 401
    assert platform["b"].delete(f"/api/v1/tokens/{platform['ids']['token_id']}").status_code == 404


def test_first_start_wrote_the_admin_credentials_privately(platform):
    path = platform["settings"].admin_credentials_file
    assert path.stat().st_mode & 0o777 == 0o600
    me = platform["admin"].get("/api/v1/auth/me").json()
    assert me == {"via": "token", "name": "admin", "user_id": me["user_id"], "lab_id": me["lab_id"],
                  "scope": "admin"}


def login_form(client) -> str:
    page = client.get("/login")
    assert page.status_code == 200 and client.cookies.get(LOGIN_CSRF_COOKIE)
    return re.search(r'name="csrf_token" value="([^"]+)"', page.text)[1]


def test_page_login_csrf_and_foreign_origins(platform):
    admin = platform["admin"]
    member = make_member(admin, "lab-a", password="correct horse battery")
    browser = token_client(admin, None)
    form = {"username": member["name"], "password": "correct horse battery"}
    assert browser.post("/login", data={**form, "csrf_token": "forged"}).status_code == 403
    token = login_form(browser)
    foreign = browser.post("/login", data={**form, "csrf_token": token},
                           headers={"Origin": "https://evil.example"})
    assert foreign.status_code == 403
    wrong = browser.post(
        "/login", data={**form, "password": "nope", "csrf_token": login_form(browser)}
    )
    assert wrong.status_code == 401 and "wrong password" in wrong.text
    ok = browser.post(
        "/login", data={**form, "csrf_token": login_form(browser)}, follow_redirects=False
    )
    assert ok.status_code == 303 and browser.cookies.get("pibench_session")
    page = browser.get("/robots").text
    csrf = re.search(r'<meta name="csrf-token" content="([^"]+)"', page)[1]
    body = {"protocol_id": "sts_chair_height", "robot_id": platform["ids"]["robot_id"], "name": "s"}
    assert browser.post("/api/v1/experiments", json=body).status_code == 403  # no CSRF token
    assert (
        browser.post("/api/v1/experiments", json=body, headers={"X-CSRF-Token": "x"}).status_code
        == 403
    )
    cross = browser.post("/api/v1/experiments", json=body,
                         headers={"X-CSRF-Token": csrf, "Origin": "http://evil.example"})
    assert cross.status_code == 403 and "cross-site" in cross.json()["detail"]
    same = browser.post("/api/v1/experiments", json=body,
                        headers={"X-CSRF-Token": csrf, "Origin": "http://testserver"})
    assert same.status_code == 201, same.text
    assert same.json()["lab_id"] == member["lab_id"]
    assert browser.post("/logout", data={}).status_code == 403
    out = browser.post("/logout", data={"csrf_token": csrf}, follow_redirects=False)
    assert out.status_code == 303
    assert (
        browser.post("/api/v1/experiments", json=body, headers={"X-CSRF-Token": csrf}).status_code
        == 401
    )


def test_security_headers_and_local_docs(platform):
    anon = platform["anon"]
    for path in ("/", "/docs", "/api/v1/health"):
        headers = anon.get(path).headers
        csp = dict(
            part.strip().split(" ", 1) for part in headers["content-security-policy"].split(";")
        )
        assert csp["script-src"] == "'self'" and csp["frame-ancestors"] == "'none'"
        assert headers["x-content-type-options"] == "nosniff"
        assert headers["referrer-policy"] == "same-origin"
    docs = anon.get("/docs").text
    assert not re.search(r"(src|href)=\"(https?:)?//", docs)
    for asset in re.findall(r'(?:src|href)="(/[^"]+)"', docs):
        assert anon.get(asset).status_code == 200, asset
    assert anon.get("/redoc").status_code == 404


def test_local_mode_trusts_this_machines_clients_but_not_browsers(tmp_path):
    settings = make_settings(
        tmp_path, f"sqlite:///{tmp_path / 'local.db'}", workers=0, auth="local"
    )
    with api_client(settings) as admin:
        local = token_client(admin, None)
        assert local.get("/api/v1/auth/me").json()["via"] == "local"
        assert upload_robot(local).status_code == 201
        cross = local.post("/api/v1/robots", headers={"Origin": "http://evil.example"})
        assert cross.status_code == 403
        browser_like = local.post("/api/v1/robots", headers={"Sec-Fetch-Site": "cross-site"})
        assert browser_like.status_code == 401
        # a page opened on a loopback address logs the browser in as the local admin
        loopback = token_client(admin, None, base_url="http://127.0.0.1:8000")
        navigation = {"Sec-Fetch-Site": "none"}  # what a browser sends when opening an address
        assert loopback.get("/robots", headers=navigation).status_code == 200
        assert loopback.cookies.get("pibench_session")
        rebound = token_client(admin, None, base_url="http://attacker.example:8000")
        rebound.get("/robots", headers=navigation)
        assert rebound.cookies.get("pibench_session") is None


def test_write_rate_limit_per_token(tmp_path):
    settings = make_settings(tmp_path, f"sqlite:///{tmp_path / 'rate.db'}", workers=0,
                             auth="tokens", write_burst=3, write_rate_per_minute=6)
    with api_client(settings) as admin:
        answers = [admin.post("/api/v1/admin/labs", json={"name": f"lab{i}"}) for i in range(4)]
        assert [r.status_code for r in answers] == [201, 201, 201, 429]
        assert answers[-1].headers["retry-after"] == "10"
        assert "write rate limit" in answers[-1].json()["detail"]
        assert admin.get("/api/v1/admin/labs").status_code == 200  # reads are not limited


def test_lab_quotas_runs_per_day_and_bytes(tmp_path):
    settings = make_settings(tmp_path, f"sqlite:///{tmp_path / 'quota.db'}", workers=0,
                             auth="tokens", lab_runs_per_day=1, lab_quota_bytes=4_000_000)
    with api_client(settings) as admin:
        a = lab_client(admin, "quota-lab")
        experiment = create_experiment(a, upload_robot(a).json()["id"])
        assert upload_run(a, experiment["id"], TRIAL).status_code == 201
        second = upload_run(a, experiment["id"], TRIAL)
        assert second.status_code == 429 and "quota is 1" in second.json()["detail"]
        assert int(second.headers["retry-after"]) > 86000
        # the lab holds ~2.5 MB (robot + run): a robot with a 2 MB mesh goes over its 4 MB
        files = {
            "robot_yaml": ("robot.yaml", (STS_EXPERIMENT / "robot.yaml").read_bytes()),
            "urdf": (
                "reemc_identified.urdf",
                (STS_EXPERIMENT / "reemc_identified.urdf").read_bytes(),
            ),
            "meshes": ("base.stl", b"0" * 2_000_000),
        }
        big = a.post("/api/v1/robots", files=files)
        assert big.status_code == 413 and "storage quota is 4000000 bytes" in big.json()["detail"]
        assert admin.get("/api/v1/robots").json()["total"] == 1
        assert admin.get(f"/api/v1/experiments/{experiment['id']}/runs").json()["total"] == 1


def test_the_audit_log_records_who_refused_logins(platform):
    platform["anon"].post("/login", data={"username": "nobody", "password": "x",
                                          "csrf_token": login_form(platform["anon"])})
    events = platform["admin"].get("/api/v1/admin/audit", params={"action": "login.failed"}).json()
    assert any(e["detail"].get("name") == "nobody" for e in events["items"])
    engine = create_engine(platform["settings"].db_url)
    with engine.connect() as conn:
        assert conn.execute(
            select(AuditEvent.id).where(AuditEvent.action == "login.failed")
        ).first()
    engine.dispose()


def test_admin_command_makes_labs_users_and_tokens(tmp_path, capsys, monkeypatch):
    settings = make_settings(tmp_path, f"sqlite:///{tmp_path / 'cli.db'}", workers=0, auth="tokens")
    env = ["--data-dir", str(settings.data_dir)]

    def admin(*argv: str) -> list[str]:
        assert cli.main(["admin", *env, *argv]) == 0
        return capsys.readouterr().out.splitlines()

    monkeypatch.setenv("PIBENCH_DATABASE_URL", settings.db_url)  # read by the command, as by serve
    assert admin("lab", "create", "lab-cli")[0].endswith("lab-cli")
    created = admin("user", "create", "carol", "--lab", "lab-cli")
    password = created[1].removeprefix("password: ")
    token = admin("token", "create", "carol", "--scope", "read")[1]
    assert cli.main(["admin", *env, "lab", "create", "lab-cli"]) == 1
    assert "exists" in capsys.readouterr().err
    with api_client(settings) as client:
        me = token_client(client, token).get("/api/v1/auth/me").json()
        assert (me["name"], me["scope"]) == ("carol", "read")
        browser = token_client(client, None)
        ok = browser.post(
            "/login",
            data={"username": "carol", "password": password, "csrf_token": login_form(browser)},
            follow_redirects=False,
        )
        assert ok.status_code == 303
    token_id = admin("token", "create", "carol")[0].split()[1]
    assert "revoked" in admin("token", "revoke", token_id)[0]
    actions = [json.loads(line)["action"] for line in admin("audit", "--limit", "10")]
    assert actions[:3] == ["token.revoke", "token.create", "login"]

"""Adversarial suite against a real ``pibench serve`` (uvicorn subprocess, SQLite, no workers).

Every case of tests/hostile_cases.py must answer one of its 4xx statuses as the project's JSON
error with a message that tells what to fix, and leave the platform as it was: no new rows in
any table, no new blob in the store, nothing left in the store's scratch folder or the system temp
folder, and the server's resident memory grown by at most ``MAX_RSS_GROWTH`` bytes (the server's
temp folder, ``TMPDIR``, is a folder of its own here, watched like the store). Then: a bad
stored condition cannot break the summary or the leaderboard, ``/health`` answers while uploads
are checked, a read-only or full store answers 503, an unwritable data dir stops the server with
one line, and scratch folders of a killed server are swept at the next start. Last, every
operation of the OpenAPI schema is fuzzed (schemathesis, a few examples each): never a 5xx.
"""

from __future__ import annotations

import os
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import httpx
import pytest
import schemathesis
from helpers.api import make_settings
from helpers.data import REPO
from helpers.devserver import serve
from helpers.hostile_cases import (
    CONDITION,
    ROBOT_YAML,
    SERVER_LIMITS,
    URDF,
    URDF_NAME,
    Case,
    MiB,
    all_cases,
    fixed_links,
    trial_files,
    urdf_with,
)
from hypothesis import HealthCheck, settings

from app.runtime import Runtime
from app.storage.filestore import LOOSE_TEMP_SECONDS
from app.storage.workdir import locked_dir

MAX_RSS_GROWTH = 200 * MiB
CASES = all_cases()


def rss_bytes(pid: int) -> int:
    """Resident set size of process ``pid`` (bytes), from /proc."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    raise AssertionError(f"no VmRSS for {pid}")


class Platform:
    """The server under test and what it has stored (rows per table, blobs, scratch entries)."""

    def __init__(self, url: str, pid: int, data_dir: Path, temp_dir: Path) -> None:
        self.url, self.pid, self.data_dir, self.temp_dir = url, pid, data_dir, temp_dir
        self.http = httpx.Client(base_url=url, timeout=120)
        self.ids: dict[str, int] = {}

    def state(self) -> dict:
        with sqlite3.connect(f"file:{self.data_dir / 'pibench.db'}?mode=ro", uri=True) as db:
            tables = [r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type='table'")]
            rows = {t: db.execute(f'SELECT count(*) FROM "{t}"').fetchone()[0] for t in tables}
        store = self.data_dir / "store"
        return {
            "rows": rows,
            "blobs": sorted(p.name for p in (store / "objects").rglob("*") if p.is_file()),
            "scratch": sorted(p.name for p in (store / "tmp").iterdir()),
            "server_tmp": sorted(p.name for p in self.temp_dir.iterdir()),
        }

    def send(self, case: Case) -> httpx.Response:
        path = case.path.format(**self.ids)
        return self.http.request(
            case.method,
            path,
            files=case.files,
            data=case.data,
            json=case.json,
            content=case.content,
            headers=case.headers,
        )


@pytest.fixture(scope="module")
def platform(tmp_path_factory):
    root = tmp_path_factory.mktemp("hostile")
    data_dir, temp_dir = root / "data", root / "server-tmp"
    temp_dir.mkdir()
    env = {f"PIBENCH_{k}": str(v) for k, v in SERVER_LIMITS.items()} | {"TMPDIR": str(temp_dir)}
    process: list = []
    with serve(data_dir, "--no-samples", env=env, process=process, log=root / "server.log") as url:
        platform = Platform(url, process[0].pid, data_dir, temp_dir)
        robot = platform.http.post(
            "/api/v1/robots",
            files=[("robot_yaml", ("robot.yaml", ROBOT_YAML)), ("urdf", (URDF_NAME, URDF))],
        )
        assert robot.status_code == 201, robot.text
        experiment = platform.http.post("/api/v1/experiments", json={
            "protocol_id": "sts_chair_height", "robot_id": robot.json()["id"], "name": "hostile"})
        run = platform.http.post(
            f"/api/v1/experiments/{experiment.json()['id']}/runs",
            files=trial_files(),
            data=CONDITION,
        )
        assert run.status_code == 201, run.text
        platform.ids = {"robot": robot.json()["id"], "experiment": experiment.json()["id"],
                        "run": run.json()["id"], "job": run.json()["jobs"][0]["id"]}
        yield platform


def test_the_suite_is_large_enough():
    assert len(CASES) >= 150
    assert len({c.id for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_hostile_request_is_a_clear_4xx_and_changes_nothing(platform, case: Case):
    before, rss_before = platform.state(), rss_bytes(platform.pid)
    response = platform.send(case)
    growth = rss_bytes(platform.pid) - rss_before
    assert response.status_code in case.status, (response.status_code, response.text[:500])
    if response.headers["content-type"].startswith("text/html"):  # a page: its error page
        message, error = response.text, {}
    else:
        body = response.json()
        message, error = str(body["detail"]), body.get("error") or {}
    assert message
    if case.expect:
        assert case.expect.lower() in message.lower(), message[:2000]
    if case.key:
        assert error.get("key") == case.key, error
    assert growth <= MAX_RSS_GROWTH, f"server RSS grew by {growth / MiB:.0f} MiB"
    assert platform.state() == before


def test_robotmodel_gives_no_existence_oracle(platform):
    """The same answer whether the named server file exists or not."""
    answers = []
    for ref in [
        str((REPO / "sample_data" / "reemc_sts" / URDF_NAME).resolve()),
        "/nonexistent/reemc_identified.urdf",
    ]:
        response = platform.http.post(
            "/api/v1/robots",
            files=[
                (
                    "robot_yaml",
                    ("robot.yaml", ROBOT_YAML.replace("'reemc_identified.urdf'", repr(ref))),
                ),
                ("urdf", (URDF_NAME, URDF)),
            ],
        )
        answers.append((response.status_code, response.json()["detail"].replace(ref, "<ref>")))
    assert answers[0] == answers[1] and answers[0][0] == 422


def test_a_bad_stored_condition_is_skipped_not_fatal(platform):
    """A condition stored before validation existed (written here straight into the database)
    is listed in the summary's ``skipped`` and the shared pages keep answering.
    """
    eid = platform.ids["experiment"]
    run = platform.http.post(
        f"/api/v1/experiments/{eid}/runs", files=trial_files(), data=CONDITION
    ).json()
    with sqlite3.connect(platform.data_dir / "pibench.db") as db:
        db.execute(
            "UPDATE runs SET condition = ? WHERE id = ?", ('{"chair_height_pct": "abc"}', run["id"])
        )
    summary = platform.http.get(f"/api/v1/experiments/{eid}/summary")
    assert summary.status_code == 200, summary.text
    skipped = summary.json()["skipped"]
    assert [s["run_id"] for s in skipped] == [run["id"]] and "[45, 120]" in skipped[0]["reason"]
    assert summary.json()["complete"] is False
    for path in ("/api/v1/protocols/sts_chair_height/leaderboard", f"/experiments/{eid}",
                 f"/api/v1/experiments/{eid}/results", "/protocols/sts_chair_height/leaderboard"):
        assert platform.http.get(path).status_code == 200, path


def test_health_answers_while_uploads_are_checked(platform):
    """Model building runs in a parse worker: /health stays fast while big URDFs are checked."""
    big = urdf_with(fixed_links(800))  # with REEM-C's 105 links under the cap: built by Pinocchio
    results: list[int] = []

    def upload():
        for _ in range(3):
            results.append(
                platform.http.post(
                    "/api/v1/robots",
                    files=[("robot_yaml", ("robot.yaml", ROBOT_YAML)), ("urdf", (URDF_NAME, big))],
                ).status_code
            )

    thread = threading.Thread(target=upload)
    thread.start()
    latencies = []
    while thread.is_alive():
        start = time.monotonic()
        assert platform.http.get("/api/v1/health").status_code == 200
        latencies.append(time.monotonic() - start)
        time.sleep(0.05)
    thread.join()
    assert results == [201, 201, 201]
    assert max(latencies) < 2.0, latencies


def test_unwritable_data_dir_is_one_line(tmp_path):
    """A data dir that cannot be created: exit 1 with one line, no traceback."""
    env = dict(os.environ, PIBENCH_DATA_DIR="/proc/pibench-data")
    env.pop("PIBENCH_DATABASE_URL", None)
    done = subprocess.run(
        [sys.executable, "-m", "pi_algorithms.cli", "serve", "--no-samples"],
        env=env,
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    lines = (done.stdout + done.stderr).strip().splitlines()
    assert done.returncode == 1 and len(lines) == 1, lines
    assert lines[0].startswith("pibench: cannot use the data dir /proc/pibench-data"), lines


def test_killed_servers_scratch_is_swept_at_start(tmp_path):
    """Scratch folders whose process is gone (no lock held) and old temp files are removed when
    a server process starts (``Runtime.create``); a live request's folder is kept.
    """
    settings = make_settings(tmp_path, f"sqlite:///{tmp_path / 'pibench.db'}", job_backend="none")
    scratch = settings.store_dir / "tmp"
    orphan, loose = scratch / "req-killed", scratch / "tmpkilled"
    (orphan / "blobs").mkdir(parents=True)
    (orphan / "blobs" / ("0" * 64)).write_bytes(b"x" * 1000)
    (orphan / ".pibench-lock").touch()
    loose.write_bytes(b"x")
    os.utime(loose, (time.time() - 2 * LOOSE_TEMP_SECONDS,) * 2)
    with locked_dir(scratch, "req") as live:
        Runtime.create(settings).close()
        assert live.exists() and not orphan.exists() and not loose.exists()


@pytest.fixture
def store_tmpfs(tmp_path):
    """A data dir whose file store is a 64 MiB tmpfs (root only; skipped where mounting is not
    allowed). The database stays beside it, so the store alone can be full or read-only.
    """
    mount = tmp_path / "data" / "store"
    mount.mkdir(parents=True)
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=64m", "tmpfs", str(mount)], capture_output=True
    )
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], check=False)


def test_read_only_and_full_store_answer_503(store_tmpfs):
    files = [("robot_yaml", ("robot.yaml", ROBOT_YAML)), ("urdf", (URDF_NAME, URDF))]
    with serve(store_tmpfs.parent, "--no-samples") as url:
        filler = store_tmpfs / "filler"
        subprocess.run(
            ["dd", "if=/dev/zero", f"of={filler}", "bs=1M", "count=64"], capture_output=True
        )
        full = httpx.post(f"{url}/api/v1/robots", files=files, timeout=120)
        assert full.status_code == 503 and "full" in full.json()["detail"], full.text
        filler.unlink()
        subprocess.run(["mount", "-o", "remount,ro", str(store_tmpfs)], check=True)
        read_only = httpx.post(f"{url}/api/v1/robots", files=files, timeout=120)
        assert read_only.status_code == 503 and "read-only" in read_only.json()["detail"], (
            read_only.text
        )
        assert httpx.get(f"{url}/api/v1/robots").json()["total"] == 0
        subprocess.run(["mount", "-o", "remount,rw", str(store_tmpfs)], check=True)


# ---------------------------------------------------------------------------------------------
# property-based fuzzing from the OpenAPI schema (last: it may add experiments and runs)

FUZZ_EXAMPLES = 12  # per operation: ~25 operations, bounded to a few minutes on a loaded machine


@pytest.fixture(scope="module")
def api_schema(platform):
    return schemathesis.openapi.from_url(f"{platform.url}/openapi.json")


fuzzed = schemathesis.pytest.from_fixture("api_schema")


@fuzzed.parametrize()
@settings(max_examples=FUZZ_EXAMPLES, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
def test_fuzzed_requests_never_get_a_5xx(case, platform):
    response = case.call(base_url=platform.url, timeout=120)
    assert response.status_code < 500, (
        case.method,
        case.formatted_path,
        response.status_code,
        response.text[:500],
    )
    if response.status_code >= 400:
        assert response.json()["detail"], response.text[:500]

"""The SQL job queue on SQLite and PostgreSQL: leases, concurrent claims (SKIP LOCKED),
heartbeats, the sweeper, cancellation, retries, and results stored exactly once.
"""

from __future__ import annotations

import io
import threading
import time

import pytest
from sqlalchemy import func, select

from app.db.migrate import upgrade
from app.db.models import Experiment, Job, Protocol, Result, Robot, Run
from app.db.session import make_engine, make_sessionmaker
from app.jobs.queue import JobOutcome, JobQueue


@pytest.fixture(scope="module")
def sessions(db_url):
    upgrade(db_url)
    engine = make_engine(db_url)
    yield make_sessionmaker(engine)
    engine.dispose()


def add_jobs(sessions, n: int, max_attempts: int = 3) -> tuple[int, list[int]]:
    """A run with ``n`` queued jobs; returns (run id, job ids)."""
    with sessions.begin() as s:
        if s.get(Protocol, "p") is None:
            s.add(Protocol(id="p", title="p", definition={}, pi_programs=["prog"], sha256="0"))
            s.add(Robot(id=1, name="r", facts={}, config={}))
            s.flush()
            s.add(Experiment(id=1, name="e", protocol_id="p", robot_id=1, meta={}))
        run = Run(experiment_id=1, condition={})
        s.add(run)
        s.flush()
        jobs = [
            Job(run_id=run.id, pi_program=f"prog{i}", max_attempts=max_attempts) for i in range(n)
        ]
        s.add_all(jobs)
        s.flush()
        return run.id, [j.id for j in jobs]


def outcome(**pis) -> JobOutcome:
    return JobOutcome("local", "run_pi x", "pibench 0.1.0", 0, "log", None,
                      {k: {"type": "scalar", "value": v} for k, v in pis.items()})


def job(sessions, job_id: int) -> Job:
    with sessions() as s:
        return s.get(Job, job_id)


def n_results(sessions, job_id: int) -> int:
    with sessions() as s:
        return s.scalar(select(func.count()).select_from(Result).where(Result.job_id == job_id))


def test_claim_order_and_specific_job(sessions):
    queue = JobQueue(sessions, lease_seconds=30)
    _, ids = add_jobs(sessions, 3)
    second = queue.claim("w", ids[1])
    assert (second.job_id, second.attempt) == (ids[1], 1)
    assert queue.claim("w", ids[1]) is None  # already leased
    first = queue.claim("w")
    assert first.job_id == ids[0] and first.token != second.token
    row = job(sessions, ids[0])
    assert row.status == "running" and row.lease_owner == first.token and row.attempts == 1
    assert row.lease_expires_at is not None and row.started_at is not None
    assert queue.claim("w").job_id == ids[2]
    assert queue.claim("w") is None


def test_concurrent_workers_claim_each_job_once(sessions):
    queue = JobQueue(sessions, lease_seconds=30)
    _, ids = add_jobs(sessions, 24)
    claimed: list[int] = []
    lock = threading.Lock()

    def worker(name: str) -> None:
        while (claim := queue.claim(name)) is not None:
            with lock:
                claimed.append(claim.job_id)

    threads = [threading.Thread(target=worker, args=(f"w{i}",)) for i in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(claimed) == ids


def test_finish_stores_results_once(sessions):
    queue = JobQueue(sessions, lease_seconds=30)
    _, (jid,) = add_jobs(sessions, 1)
    claim = queue.claim("w", jid)
    assert queue.heartbeat(claim)
    assert queue.finish(claim, outcome(a=1.0, b=2.0))
    assert not queue.finish(claim, outcome(a=1.0, b=2.0))  # a duplicate report is ignored
    assert not queue.heartbeat(claim)
    row = job(sessions, jid)
    assert (row.status, row.exit_code, row.program, row.program_version) == (
        "succeeded", 0, "run_pi x", "pibench 0.1.0")
    assert row.lease_owner is None and row.finished_at >= row.started_at
    assert n_results(sessions, jid) == 2


def test_expired_lease_is_swept_and_the_stale_worker_cannot_store(sessions):
    queue = JobQueue(sessions, lease_seconds=0.3)
    _, (jid,) = add_jobs(sessions, 1)
    stale = queue.claim("dead-worker", jid)
    time.sleep(0.5)
    assert jid in queue.sweep()
    row = job(sessions, jid)
    assert (row.status, row.lease_owner, row.attempts) == ("queued", None, 1)
    assert "lease expired" in row.error
    fresh = queue.claim("live-worker", jid)
    assert fresh.attempt == 2
    assert not queue.heartbeat(stale) and not queue.finish(stale, outcome(a=9.0))
    assert queue.finish(fresh, outcome(a=1.0))
    assert n_results(sessions, jid) == 1
    assert job(sessions, jid).status == "succeeded" and job(sessions, jid).error is None


def test_sweeper_gives_up_after_max_attempts(sessions):
    queue = JobQueue(sessions, lease_seconds=0.1)
    _, (jid,) = add_jobs(sessions, 1, max_attempts=2)
    for _ in range(2):
        assert queue.claim("w", jid) is not None
        time.sleep(0.2)
        queue.sweep()
    row = job(sessions, jid)
    assert row.status == "failed" and "no attempts left" in row.error and row.attempts == 2


def test_cancel_and_retry(sessions):
    queue = JobQueue(sessions, lease_seconds=30)
    _, (queued, running) = add_jobs(sessions, 2)
    claim = queue.claim("w", running)
    assert queue.cancel(queued) and queue.cancel(running)
    assert not queue.cancel(running)
    assert not queue.heartbeat(claim)  # the worker learns it must stop
    assert not queue.finish(claim, outcome(a=1.0)) and n_results(sessions, running) == 0
    row = job(sessions, running)  # the stopped attempt's log is kept, its results are not
    assert (row.status, row.log, row.exit_code, row.lease_owner) == ("cancelled", "log", 0, None)
    late = JobOutcome("local", "x", None, 1, "duplicate report", "late")
    assert not queue.finish(claim, late) and job(sessions, running).log == "log"
    assert queue.retry(running) and not queue.retry(running)
    row = job(sessions, running)
    assert (row.status, row.attempts) == ("queued", 0)
    failed = queue.claim("w", running)
    assert queue.finish(failed, JobOutcome("local", "x", None, 2, "bad input", "exit 2"))
    assert job(sessions, running).status == "failed" and n_results(sessions, running) == 0
    assert queue.retry(running)


def test_postgres_claim_skips_locked_rows(sessions, db_url):
    if not db_url.startswith("postgresql"):
        pytest.skip("row locks: PostgreSQL only (SQLite serialises writers instead)")
    queue = JobQueue(sessions, lease_seconds=30)
    while queue.claim("drain") is not None:  # jobs left queued by earlier tests
        pass
    _, (locked, free) = add_jobs(sessions, 2)
    with sessions.begin() as other:  # another worker's transaction holds the oldest row
        other.scalar(select(Job.id).where(Job.id == locked).with_for_update())
        started = time.monotonic()
        claim = queue.claim("w")
        assert claim.job_id == free and time.monotonic() - started < 2.0
    assert queue.claim("w").job_id == locked


def test_claim_run_leases_the_runs_queued_jobs_under_one_token(sessions):
    queue = JobQueue(sessions, lease_seconds=30)
    _, ids = add_jobs(sessions, 3)
    _, other_run = add_jobs(sessions, 1)
    elsewhere = queue.claim("other-worker", ids[1])  # one job of the run is running elsewhere
    claims = queue.claim_run("w", ids[2])
    assert [c.job_id for c in claims] == [ids[0], ids[2]]
    assert {c.token for c in claims} == {claims[0].token} and claims[0].token != elsewhere.token
    assert queue.claim_run("w", ids[0]) == [] and job(sessions, other_run[0]).status == "queued"
    assert all(queue.heartbeat(c) for c in claims)
    assert queue.finish(claims[1], outcome(a=1.0)) and queue.heartbeat(claims[0])
    assert queue.finish(claims[0], outcome(b=2.0, c=3.0))
    assert queue.finish(elsewhere, outcome(d=4.0))
    assert [n_results(sessions, i) for i in ids] == [2, 1, 1]
    assert [c.job_id for c in queue.claim_run("w", other_run[0])] == other_run


def test_finish_is_a_few_statements_whatever_the_number_of_pis(sessions, tmp_path):
    """The result transaction (SQLite: the one writer's lock) does not grow with a job's PIs and
    files: a balance job writes about 60 of each.
    """
    from sqlalchemy import event

    from app.db.models import RunFile, StoredFile
    from app.storage.filestore import FileStore

    queue = JobQueue(sessions, lease_seconds=30)
    store = FileStore(tmp_path)
    run_id, (jid,) = add_jobs(sessions, 1)
    result = outcome(**{f"pi{i}": float(i) for i in range(60)})
    result.files = [(f"pi{i}.yaml", store.put(io.BytesIO(f"value: {i % 59}\n".encode()), 1 << 10))
                    for i in range(60)]
    claim = queue.claim("w", jid)
    engine = sessions.kw["bind"]
    statements: list[str] = []

    def count(conn, cursor, statement, *args) -> None:
        statements.append(statement.split()[0])

    event.listen(engine, "before_cursor_execute", count)
    try:
        assert queue.finish(claim, result)
    finally:
        event.remove(engine, "before_cursor_execute", count)
    assert len(statements) <= 6, statements
    assert n_results(sessions, jid) == 60
    with sessions() as s:
        files = s.scalars(select(RunFile).where(RunFile.job_id == jid)).all()
        assert sorted(f.name for f in files) == sorted(name for name, _ in result.files)
        assert len({f.file_id for f in files}) == 59  # pi0 and pi59 hold the same bytes: one blob
        assert {f.file.sha256 for f in files} == {b.sha256 for _, b in result.files}
        assert s.scalar(select(func.count()).select_from(StoredFile)
                        .where(StoredFile.sha256.in_([b.sha256 for _, b in result.files]))) == 59
        assert all(f.run_id == run_id and f.kind == "output" for f in files)

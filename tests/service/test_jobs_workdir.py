"""Per-job temp dirs: locked by their worker while it lives, removed by the next sweep once it
died.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

from app.storage.workdir import GRACE_SECONDS, LOCK, job_dir, locked_dir, remove_orphans

HOLDER = """
import sys, time
from pathlib import Path
from app.storage.workdir import job_dir
with job_dir(Path(sys.argv[1]), 7) as path:
    print(path, flush=True)
    time.sleep(60)
"""


def test_a_live_job_dir_is_kept_and_removed_at_exit(tmp_path):
    with job_dir(tmp_path, 3) as path:
        assert path.parent == tmp_path and path.name.startswith("job3-") and (path / LOCK).is_file()
        (path / "in").mkdir()
        assert remove_orphans(tmp_path) == [] and path.is_dir()  # another thread's sweep: kept
    assert list(tmp_path.iterdir()) == []


def test_a_sweep_between_any_two_steps_of_making_a_job_dir_keeps_it(tmp_path):
    """Another worker thread's sweep may run at any moment while a job dir is made: a line tracer
    sweeps before every line of ``locked_dir`` (no timing luck needed), and none removes the
    folder (a lock file found before it is locked would let the sweep remove a live job's folder,
    which its job then re-creates without a lock file: left behind by every later sweep).
    """
    body = locked_dir.__wrapped__.__code__
    swept = []

    def sweep_each_line(frame, event, arg):
        if event == "line":
            swept.extend(remove_orphans(tmp_path))
        return sweep_each_line

    previous = sys.gettrace()
    sys.settrace(lambda frame, event, arg: sweep_each_line if frame.f_code is body else None)
    try:
        with job_dir(tmp_path, 4) as path:
            assert (path / LOCK).is_file() and swept == []
    finally:
        sys.settrace(previous)
    assert swept == [] and list(tmp_path.iterdir()) == []


def test_the_dir_of_a_killed_process_is_removed(tmp_path):
    proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(tmp_path)], stdout=subprocess.PIPE,
                            text=True)
    try:
        path = tmp_path / os.path.basename(proc.stdout.readline().strip())
        assert path.is_dir() and remove_orphans(tmp_path) == []  # its owner lives
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert path.is_dir()  # SIGKILL: no cleanup ran
    assert remove_orphans(tmp_path) == [path] and not path.exists()


def test_a_dir_without_lock_is_removed_after_the_grace_period(tmp_path):
    young, old = tmp_path / "job1-young", tmp_path / "job2-old"
    young.mkdir()
    old.mkdir()
    past = time.time() - GRACE_SECONDS - 1
    os.utime(old, (past, past))
    (tmp_path / "unrelated").mkdir()
    assert remove_orphans(tmp_path) == [old]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["job1-young", "unrelated"]

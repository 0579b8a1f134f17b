"""Per-job temp dirs that do not outlive their worker.

Each job runs in a fresh folder below one root (``Settings.job_work_dir``). The worker process
holds an exclusive ``flock`` on the folder's lock file while the job runs; the kernel releases it
when the process dies, even by SIGKILL. :func:`remove_orphans` deletes every folder whose lock can
be taken, i.e. whose worker is gone. Workers call it before each job and on each sweep, so a
killed worker's folder is removed by the next worker on the same host.
"""

from __future__ import annotations

import fcntl
import os
import shutil
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

LOCK = ".pibench-lock"
#: a folder younger than this without a lock file may be in creation: left alone (s)
GRACE_SECONDS = 60.0


@contextmanager
def job_dir(root: Path, job_id: int) -> Iterator[Path]:
    """A fresh folder ``root/job<id>-*`` locked by this process; removed on exit."""
    with locked_dir(root, f"job{job_id}") as path:
        yield path


@contextmanager
def locked_dir(root: Path, prefix: str) -> Iterator[Path]:
    """A fresh folder ``root/<prefix>-*`` locked by this process; removed on exit.

    The lock file gets its name only once it is locked (made under a temporary name, locked, then
    renamed): a sweep of another worker or thread never finds it unlocked, which would let it
    remove the folder of a live job (until then the folder has no lock file, and a young folder
    without one is left alone, see ``GRACE_SECONDS``).
    """
    root.mkdir(parents=True, exist_ok=True)
    path = Path(tempfile.mkdtemp(prefix=f"{prefix}-", dir=root))
    unnamed = path / f"{LOCK}.new"
    fd = os.open(unnamed, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        unnamed.rename(path / LOCK)
        yield path
    finally:
        shutil.rmtree(path, ignore_errors=True)
        os.close(fd)


def _age(path: Path) -> float:
    """Seconds since ``path`` was modified (0 if it is gone)."""
    try:
        return time.time() - path.stat().st_mtime
    except OSError:
        return 0.0


def remove_orphans(root: Path, pattern: str = "job*-*") -> list[Path]:
    """Delete the folders ``root/<pattern>`` whose process is gone (job folders by default);
    returns them.
    """
    removed = []
    for path in root.glob(pattern):
        try:
            fd = os.open(path / LOCK, os.O_RDWR | os.O_CLOEXEC)
        except FileNotFoundError:
            if _age(path) > GRACE_SECONDS:
                shutil.rmtree(path, ignore_errors=True)
                removed.append(path)
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)  # its worker is alive
            continue
        try:
            shutil.rmtree(path, ignore_errors=True)
            removed.append(path)
        finally:
            os.close(fd)
    return removed

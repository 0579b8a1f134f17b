"""A real uvicorn server on loopback in a child process, for browser tests, screenshots and the
page-latency benchmark: ``with running_server(data_dir) as base_url: ...``; and how they start
headless Chromium (``CHROMIUM_ARGS``, ``chromium_executable()``).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx

REPO = Path(__file__).resolve().parents[2]
#: headless Chromium on a machine without GPU or network access
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def chromium_executable() -> str:
    """Debian's Chromium, or the one ``PIBENCH_CHROMIUM`` names."""
    return os.environ.get("PIBENCH_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextlib.contextmanager
def running_server(data_dir: Path, env: dict[str, str] | None = None,
                   startup_timeout: float = 120.0) -> Iterator[str]:
    """Start ``uvicorn app.main:create_app`` with ``PIBENCH_DATA_DIR=data_dir`` (plus ``env``;
    ``PIBENCH_AUTH`` defaults to ``local``, as ``pibench serve`` on loopback), wait until
    ``/api/v1/health`` answers, yield the base URL, then stop the server.

    The server's output goes to ``data_dir/server.log`` (shown in the error when it dies).
    """
    port = free_port()
    data_dir.mkdir(parents=True, exist_ok=True)
    log_path = data_dir / "server.log"
    child_env = {
        "PIBENCH_AUTH": "local",
        **os.environ,
        "PIBENCH_DATA_DIR": str(data_dir),
        **(env or {}),
    }
    command = [sys.executable, "-m", "uvicorn", "--factory", "app.main:create_app",
               "--host", "127.0.0.1", "--port", str(port), "--log-level", "warning"]
    with open(log_path, "wb") as log:
        process = subprocess.Popen(
            command, cwd=REPO, env=child_env, stdout=log, stderr=subprocess.STDOUT
        )
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + startup_timeout
        while True:
            if process.poll() is not None:
                raise RuntimeError(
                    f"server exited with {process.returncode}:\n{log_path.read_text()[-3000:]}"
                )
            try:
                with urllib.request.urlopen(base + "/api/v1/health", timeout=2) as response:
                    if response.status == 200:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError(
                    f"server not healthy after {startup_timeout} s:\n{log_path.read_text()[-3000:]}"
                )
            time.sleep(0.2)
        yield base
    finally:
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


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
        cwd=Path(__file__).resolve().parents[2],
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

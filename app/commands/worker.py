"""``pibench worker``: a standalone PI worker against the shared database (SIGTERM stops it)."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "run PI jobs from the shared database (PIBENCH_DATABASE_URL) until stopped"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``pibench worker``: data dir shared with the API, worker threads."""
    parser.add_argument("--data-dir", type=Path, default=None,
                        help="file store shared with the API (default: $PIBENCH_DATA_DIR)")
    parser.add_argument("--threads", type=int, default=1, help="jobs run in parallel (default 1)")
    parser.add_argument("--once", action="store_true", help="exit when no job is queued")


def main(args: argparse.Namespace) -> int:
    """Run job workers against the service's database until SIGINT/SIGTERM; 0 on a clean stop."""
    import signal
    import threading

    from app.commands.logs import log_to_stderr
    from app.core.config import Settings
    from app.jobs.backend import PollingBackend
    from app.runtime import Runtime

    overrides = {"data_dir": args.data_dir} if args.data_dir is not None else {}
    log_to_stderr()
    runtime = Runtime.create(Settings(**overrides), workers=0)
    backend = PollingBackend(runtime.queue)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    try:
        if args.once:
            worker = runtime.make_worker(backend)
            backend.sweep()
            while worker.run_once():
                pass
            return 0
        threads = [threading.Thread(target=runtime.make_worker(backend, str(i)).run, args=(stop,))
                   for i in range(args.threads)]
        for thread in threads:
            thread.start()
        print(f"pibench worker: {args.threads} thread(s) on "
              f"{runtime.engine.url.render_as_string(hide_password=True)}", flush=True)
        while not stop.wait(0.5):
            pass
        for thread in threads:
            thread.join()
        return 0
    finally:
        runtime.close()

"""``pibench serve [--host H] [--port P]``: the API plus an in-process worker (embedded default)."""

from __future__ import annotations

import argparse
import gc
import ipaddress
import sys
from pathlib import Path
from typing import Any

HELP = "start the HTTP API (+ in-process PI worker; SQLite and the local runner by default)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``pibench serve``: bind address, port, data dir, workers."""
    parser.add_argument("--host", default="127.0.0.1", help="bind address (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=8000, help="port (default 8000)")
    parser.add_argument(
        "--data-dir",
        type=Path,
        default=None,
        help="file store + SQLite folder (default: $PIBENCH_DATA_DIR or ./pibench-data)",
    )
    parser.add_argument("--workers", type=int, default=None,
                        help="in-process worker threads (default: $PIBENCH_WORKERS or 2)")
    parser.add_argument(
        "--access-log",
        action="store_true",
        help="log every request (off by default: it doubles the CPU cost of a cached query)",
    )
    parser.add_argument("--no-samples", action="store_true",
                        help="do not load the bundled REEM-C robot and sit-to-stand experiments")


def is_loopback(host: str) -> bool:
    """True for a loopback address (127.0.0.0/8, ::1, or ``localhost``)."""
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return host == "localhost"


def access_summary(runtime) -> str:
    """One line: the access mode and where the local admin's credentials are."""
    settings, admin = runtime.settings, runtime.local_admin
    mode = ("local single-user mode (PIBENCH_AUTH=local): this machine's clients act as admin "
            f"{admin.name!r}" if settings.auth_mode == "local"
            else "tokens (PIBENCH_AUTH=tokens): writes need an API token or a page login")
    where = (f"created the local admin {admin.name!r}; its token and password are in "
             f"{admin.credentials_file.resolve()} (mode 0600)" if admin.credentials_file
             else f"make tokens with 'pibench admin token create {admin.name}'")
    return f"pibench: access: {mode}; {where}"


def main(args: argparse.Namespace) -> int:
    """Start the API, the web pages and the embedded workers with uvicorn; 1 with a message when the
    data dir or the database cannot be used.
    """
    import uvicorn
    from sqlalchemy.exc import OperationalError

    from app.commands.logs import log_to_stderr
    from app.commands.samples import load_sample_experiments
    from app.core.config import Settings
    from app.main import create_app
    from app.runtime import Runtime

    overrides: dict[str, Any] = {}
    if Settings().auth == "auto":
        overrides["auth"] = "local" if is_loopback(args.host) else "tokens"
    if args.data_dir is not None:
        overrides["data_dir"] = args.data_dir
    if args.workers is not None:
        overrides["workers"] = args.workers
    settings = Settings(**overrides)
    log_to_stderr()
    try:
        runtime = Runtime.create(settings)
        if not args.no_samples:
            load_sample_experiments(runtime)
    except (OSError, OperationalError) as exc:
        reason = (
            exc.strerror
            if isinstance(exc, OSError) and exc.strerror
            else str(getattr(exc, "orig", exc))
        )
        print(
            f"pibench: cannot use the data dir {settings.data_dir}: {reason} (make it writable or "
            "choose "
            "another with --data-dir)",
            file=sys.stderr,
        )
        return 1
    database = runtime.engine.url.render_as_string(hide_password=True)
    print(f"pibench: open http://{args.host}:{args.port}/  (API documentation at /docs; data in "
          f"{runtime.settings.data_dir}, database {database})", flush=True)
    print(access_summary(runtime), flush=True)
    app = create_app(runtime=runtime)
    # Everything loaded so far (Pinocchio, pandas, the app: ~200k objects) lives as long as the
    # process: keep it out of the collector, whose full passes over it stalled requests ~0.1-0.3 s.
    gc.collect()
    gc.freeze()
    uvicorn.run(app, host=args.host, port=args.port, log_level="info", timeout_keep_alive=30,
                access_log=args.access_log)
    return 0

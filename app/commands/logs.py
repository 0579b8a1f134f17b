"""The service's own log lines (``pibench.*``: job timelines, errors) on stderr."""

from __future__ import annotations

import logging
import sys


def log_to_stderr(level: int = logging.INFO) -> None:
    """Print the ``pibench`` loggers' records of ``level`` and above on stderr, time-stamped (once
    per process: a second call adds no second handler).
    """
    logger = logging.getLogger("pibench")
    logger.setLevel(level)
    if not any(getattr(h, "pibench_stderr", False) for h in logger.handlers):
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
        handler.pibench_stderr = True  # type: ignore[attr-defined]
        logger.addHandler(handler)

"""Per-caller token buckets for writes (in process memory: each server process counts its own)."""

from __future__ import annotations

import threading
import time

#: buckets kept at most (the idlest are dropped first; a dropped bucket starts full again)
MAX_BUCKETS = 10_000


class RateLimiter:
    """``rate_per_minute`` writes per key on average, bursts of up to ``burst``."""

    def __init__(self, rate_per_minute: float, burst: int) -> None:
        self.rate = rate_per_minute / 60.0
        self.burst = float(burst)
        self._buckets: dict[str, tuple[float, float]] = {}  # key -> (tokens, monotonic time)
        self._lock = threading.Lock()

    def hit(self, key: str) -> float:
        """Take one write for ``key``: 0.0 if allowed, else the seconds until one is."""
        now = time.monotonic()
        with self._lock:
            tokens, then = self._buckets.pop(key, (self.burst, now))
            tokens = min(self.burst, tokens + (now - then) * self.rate)
            wait = 0.0 if tokens >= 1.0 else (1.0 - tokens) / self.rate
            self._buckets[key] = (tokens - 1.0 if wait == 0.0 else tokens, now)
            if len(self._buckets) > MAX_BUCKETS:
                self._buckets.pop(next(iter(self._buckets)))
            return wait

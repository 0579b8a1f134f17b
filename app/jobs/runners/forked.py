"""Reading the replies of a warm process's run process (``runners.zygote``): shared by the local
runner (a warm process) and the docker runner (a warm container).
"""

from __future__ import annotations

import json
import select
from collections.abc import Callable
from typing import IO

#: a program's (error, exit code, CPU seconds)
Outcome = tuple[str | None, int | None, float | None]


class ForkedRun:
    """A run process forked by a warm process (``runners.zygote``, a request with ``requests``),
    read from the warm process's reply stream (unbuffered): it reports each program's pid when it
    starts and its exit code when it ended, then the warm process reports the run process's own
    exit. ``kill()`` ends the run process (or what holds it).
    """

    def __init__(self, replies: IO[bytes], kill: Callable[[], None]) -> None:
        self.replies, self._kill = replies, kill
        self.started: dict[int, int] = {}  # key: pid, while it runs
        self.ended: dict[int, dict] = {}  # key: its reply
        self.reasons: dict[int, str] = {}  # key: why the runner stopped it
        self.prepare_cpu: float | None = None  # CPU seconds of the run process's prepare
        self.lost = False  # the warm process ended before reporting the run's end
        self._done = False

    def running(self, wait: float = 0.0) -> bool:
        """Read the replies that arrived within ``wait`` s; False once the run process ended."""
        while not self._done and select.select([self.replies], [], [], wait)[0]:
            wait = 0.0
            line = self.replies.readline()
            if not line:
                self.lost = self._done = True
                break
            reply = json.loads(line)
            if "prepared" in reply:
                self.prepare_cpu = reply["prepared"]
            elif "key" not in reply:  # the run process's own exit
                self._done = True
            elif "pid" in reply:
                self.started[reply["key"]] = reply["pid"]
            else:
                self.started.pop(reply["key"], None)
                self.ended[reply["key"]] = reply
        return not self._done

    def kill(self) -> None:
        """Kill the run process (its programs die with it) and wait for its end to be reported."""
        self._kill()
        while self.running(wait=1.0):
            pass

    def outcome(self, key: int, timeout: float) -> Outcome | None:
        """(error, exit code, CPU seconds) of program ``key``; None if it never started."""
        reply = self.ended.get(key)
        if reply is not None:
            timed_out = f"timed out after {timeout:g} s" if reply["timed_out"] else None
            return self.reasons.get(key) or timed_out, reply["exit"], reply.get("cpu")
        if key in self.started:
            return "the warm run process died while the program ran", None, None
        return None

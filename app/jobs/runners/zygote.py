"""A warm worker process for the local runner: the libraries imported once, one fork per job.

Started by ``LocalRunner`` (``python -P zygote.py MODULE...``, a script: nothing of the service
is imported, and ``-P`` keeps its folder off ``sys.path``) with the runner's
minimal environment; it imports the ``MODULE``s (``pi_algorithms.preload``: Pinocchio, pandas,
scipy, the PI programs), then serves one request at a time, one JSON line each on stdin::

    {"argv": [...], "cwd": DIR, "env": {...}, "log": FILE, "memory_bytes": N}

For each it forks a child that takes the local runner's isolation: its own session and process
group, SIGKILL when this process dies (``PR_SET_PDEATHSIG``, and this process gets it when its
runner thread dies), ``RLIMIT_AS``, the job's environment, working directory, stdin from
/dev/null, stdout and stderr into the log; then it runs ``argv`` in-process: ``python -m MODULE
ARGS`` as ``runpy.run_module``, ``python SCRIPT ARGS`` as ``runpy.run_path``, with ``sys.argv`` set.
Replies (JSON lines on stdout): ``{"pid": P}`` once forked, ``{"exit": CODE}`` when it ended
(negative: killed by that signal). EOF on stdin ends this process. Standard library only.

A request may also be a whole run (the local runner's batches: every PI program of one run)::

    {"requests": [REQUEST, ...], "prepare": "MODULE:FUNCTION", "inputs": [FILE, ...],
     "cwd": DIR, "env": {...}, "log": FILE, "memory_bytes": N, "parallel": N}

for which it forks one run process (isolated as a child above, its own output into ``log``) that
calls ``prepare(inputs)`` (what the run's programs share, e.g. its PI-core result: computed
once, inherited by every program's fork; a failure is printed and left to the programs to
report), then runs the requests, each in a forked child as above, ``parallel`` (default 1) at
once in list order, and replies on the reply channel: ``{"prepared": CPU_SECONDS}`` once
prepared, ``{"key": KEY, "pid": P}`` when a program starts and ``{"key": KEY, "exit": CODE,
"timed_out": BOOL, "cpu": CPU_SECONDS}`` when it ended (in the order they end); then this
process replies ``{"exit": CODE}`` for the run process.

Warm container mode (the docker runner's long-lived PI container)::

    python -P zygote.py --fifos FOLDER MODULE...

serves as above, requests and replies through the FIFOs ``FOLDER/requests`` and
``FOLDER/replies``; between two requests every other process of the container is killed and
``/tmp`` emptied.

Batch mode (the docker runner's entry point: every PI program of a job in one container)::

    python -P zygote.py --batch '[REQUEST, ...]' MODULE...

imports the ``MODULE``s once, calls ``$PIBENCH_PREPARE`` (``MODULE:FUNCTION``, if set) with the
first request's input files (its ``"inputs"``, if any), then runs the requests one after the
other, each in a forked child as above; a request may add ``"timeout"`` (s: the child's process
group is killed past it) and ``"memory_bytes"`` may be null (no ``RLIMIT_AS``: the container's
memory limit applies), ``"env"`` null (this process's environment). The log file is created.
One JSON line per request on stdout, in order: ``{"key": KEY, "exit": CODE, "timed_out":
BOOL, "cpu": CPU_SECONDS}`` (``key`` echoes the request's). ``argv[0]`` may also be a command
on ``PATH`` (``run_pi``): a Python script runs in-process, anything else is exec'd.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import importlib
import json
import math
import os
import resource
import runpy
import select
import shutil
import signal
import sys
import tempfile
import time
import traceback

PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def _die_with_parent() -> None:
    """SIGKILL this process when its parent thread ends."""
    libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


def _is_python_script(path: str) -> bool:
    """True when ``path`` is a file whose ``#!`` line names a Python interpreter (or a ``.py``)."""
    if path.endswith(".py"):
        return True
    with open(path, "rb") as f:
        first = f.readline(200)
    return first.startswith(b"#!") and b"python" in first


def _run_program(argv: list[str]) -> int:
    """Run ``python ARGV...`` in this process (``ARGV[0]`` a command on ``PATH``: that command;
    a Python script in-process, anything else exec'd); its exit code.
    """
    try:
        if argv[0] == "-m":
            sys.argv = [argv[1], *argv[2:]]
            runpy.run_module(argv[1], run_name="__main__", alter_sys=True)
            return 0
        path = argv[0] if os.sep in argv[0] else shutil.which(argv[0])
        if path is None:
            print(f"{argv[0]}: command not found", file=sys.stderr)
            return 127
        if not _is_python_script(path):
            os.execv(path, [path, *argv[1:]])
        sys.argv = [path, *argv[1:]]
        runpy.run_path(path, run_name="__main__")
        return 0
    except SystemExit as exc:
        if exc.code is None or isinstance(exc.code, int):
            return exc.code or 0
        print(exc.code, file=sys.stderr)
        return 1
    except BaseException:  # the program's own failure: its traceback into the log, as python does
        traceback.print_exc()
        return 1


def _isolate(request: dict, parent: int, channels: tuple[int, ...]) -> None:
    """In a forked child: close ``channels``, own session, death with ``parent``, the request's
    address-space limit, working directory, environment, stdin from /dev/null and stdout and
    stderr into its log.
    """
    for fd in channels:
        os.close(fd)
    os.setsid()
    _die_with_parent()
    if os.getppid() != parent:
        os._exit(137)
    limit = request["memory_bytes"]
    if limit is not None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    os.chdir(request["cwd"])
    if request["env"] is not None:
        os.environ.clear()
        os.environ.update(request["env"])
    tempfile.tempdir = None
    null = os.open(os.devnull, os.O_RDONLY)
    log = os.open(request["log"], os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    os.dup2(null, 0)
    os.dup2(log, 1)
    os.dup2(log, 2)
    os.close(null)
    os.close(log)


def _child(request: dict, parent: int, channels: tuple[int, ...], replies=None) -> None:
    """In the forked child: isolate, run the program (or, for a run's request, prepare and run
    its programs, replying on ``replies``), exit (never returns).
    """
    code = 1
    try:
        kept = () if replies is None else (replies.fileno(),)
        _isolate(request, parent, tuple(fd for fd in channels if fd not in kept))
        if "requests" in request:
            before = _cpu_seconds()
            _prepare(request.get("prepare"), request.get("inputs") or [])
            _reply(replies, {"prepared": _cpu_seconds() - before})
            batch(request["requests"], replies, announce=True,
                  parallel=request.get("parallel", 1))
            code = 0
        else:
            code = _run_program(request["argv"])
    except BaseException:
        traceback.print_exc()
    finally:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code if 0 <= code < 256 else 1)


def _prepare(function: str | None, inputs: list[str]) -> None:
    """Call ``function`` (``"MODULE:FUNCTION"``) with ``inputs`` before a run's programs fork, so
    that each inherits what it computed; its failure is printed (the programs report their own).
    """
    if not function:
        return
    module, _, name = function.partition(":")
    try:
        getattr(importlib.import_module(module), name)(inputs)
    except Exception:
        traceback.print_exc()


def serve(requests, replies, between=None) -> None:
    """Answer requests (JSON lines of ``requests``) until EOF, replies on ``replies``; call
    ``between()`` after each request's child ended, before replying its exit.
    """
    me = os.getpid()
    for line in requests:
        request = json.loads(line)
        pid = os.fork()
        if pid == 0:  # a run's process keeps the reply channel for its programs' replies
            _child(request, me, (requests.fileno(), replies.fileno()),
                   replies if "requests" in request else None)
        _reply(replies, {"pid": pid})
        _, status = os.waitpid(pid, 0)
        if between is not None:
            between()
        _reply(replies, {"exit": os.waitstatus_to_exitcode(status)})


def _cpu_seconds() -> float:
    """User + system CPU seconds of this process so far."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _reply(replies, message: dict) -> None:
    replies.write(json.dumps(message) + "\n")
    replies.flush()


def batch(requests: list[dict], replies, announce: bool = False, parallel: int = 1) -> None:
    """Run ``requests``, each in a forked child, at most ``parallel`` at once (started in list
    order); one reply line each as it ends (and, with ``announce``, one with its pid when it
    starts). A child still running past its request's ``"timeout"`` (s) has its process group
    killed. Waits on pid file descriptors: no polling.
    """
    me = os.getpid()
    waiting = list(requests)
    running: dict[int, tuple[dict, int, float]] = {}  # pidfd: (request, pid, deadline)
    while waiting or running:
        while waiting and len(running) < max(1, parallel):
            request = waiting.pop(0)
            pid = os.fork()
            if pid == 0:
                _child(request, me, (replies.fileno(), *running))
            if announce:
                _reply(replies, {"key": request.get("key"), "pid": pid})
            timeout = request.get("timeout")
            running[os.pidfd_open(pid)] = (
                request, pid, math.inf if timeout is None else time.monotonic() + timeout)
        wait = min(deadline for _, _, deadline in running.values()) - time.monotonic()
        ended = select.select(list(running), [], [],
                              None if wait == math.inf else max(0.0, wait))[0]
        now = time.monotonic()
        for fd in [fd for fd in running if fd in ended or running[fd][2] <= now]:
            request, pid, deadline = running.pop(fd)
            os.close(fd)
            timed_out = fd not in ended
            if timed_out:
                _kill_group(pid)
            _, status, usage = os.wait4(pid, 0)
            _reply(replies, {"key": request.get("key"), "exit": os.waitstatus_to_exitcode(status),
                             "timed_out": timed_out, "cpu": usage.ru_utime + usage.ru_stime})


def _kill_group(pid: int) -> None:
    """SIGKILL the process group led by ``pid`` (and ``pid``, in case it has not made it yet)."""
    for kill in (os.killpg, os.kill):
        try:
            kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


PR_SET_DUMPABLE = 4  # <linux/prctl.h>


def _end_the_rest(tmp: str = "/tmp") -> None:
    """Between two runs of a warm container, whose main process (PID 1) this is: kill every other
    process of the container (whatever a program left running) and reap them, and empty ``tmp``
    (whatever it left there), so that nothing of one run reaches the next.
    """
    if os.getpid() == 1:
        try:
            os.kill(-1, signal.SIGKILL)  # from PID 1: every process of the namespace but itself
        except ProcessLookupError:
            pass
        while True:
            try:
                os.waitpid(-1, 0)
            except ChildProcessError:
                break
    for entry in os.scandir(tmp):
        if entry.is_dir(follow_symlinks=False):
            shutil.rmtree(entry.path, ignore_errors=True)
        else:
            try:
                os.unlink(entry.path)
            except OSError:
                pass


def serve_fifos(folder: str) -> None:
    """The warm container's loop (``--fifos FOLDER``): requests from the FIFO ``FOLDER/requests``,
    replies on ``FOLDER/replies`` (made by the runner), until the runner closes its end; see
    :func:`_end_the_rest` for what happens between two requests. This process cannot be traced
    or read by its programs (not dumpable).
    """
    libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
    libc.prctl(PR_SET_DUMPABLE, 0, 0, 0, 0)
    requests = open(os.path.join(folder, "requests"))  # noqa: SIM115 - for the process's life
    replies = open(os.path.join(folder, "replies"), "w")  # noqa: SIM115
    os.dup2(os.open(os.devnull, os.O_RDWR), 0)
    os.dup2(2, 1)
    _reply(replies, {"ready": True})
    serve(requests, replies, between=_end_the_rest)


def main() -> None:
    """Zygote process: import the modules named on the command line, then fork one child per request
    read from stdin and report its pid and exit code on stdout.
    """
    _die_with_parent()
    args = sys.argv[1:]
    requests = json.loads(args[1]) if args[:1] == ["--batch"] else None
    for module in args[2:] if args[:1] in (["--batch"], ["--fifos"]) else args:
        importlib.import_module(module)
    if args[:1] == ["--fifos"]:
        serve_fifos(args[1])
        return
    if requests is not None:
        replies = os.fdopen(os.dup(1), "w")
        os.dup2(2, 1)  # a program's stray output never mixes with the replies
        _prepare(os.environ.get("PIBENCH_PREPARE"), (requests[:1] or [{}])[0].get("inputs", []))
        batch(requests, replies)
        return
    requests = os.fdopen(os.dup(0), "r")
    replies = os.fdopen(os.dup(1), "w")
    # the program's own output goes to the job's log; nothing of it onto the reply channel
    os.dup2(os.open(os.devnull, os.O_RDWR), 0)
    os.dup2(2, 1)
    replies.write(json.dumps({"ready": True}) + "\n")
    replies.flush()
    serve(requests, replies)


if __name__ == "__main__":
    main()

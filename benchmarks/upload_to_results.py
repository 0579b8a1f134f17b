"""What a user waits for: HTTP upload of one trial → every result stored, on a running server.

``pibench serve --no-samples`` (uvicorn, SQLite, embedded workers) runs as a subprocess for each
configuration, with a fresh data dir:

- ``local cold``: the local runner, a fresh interpreter per PI program (``PIBENCH_PI_WARM=false``,
  the default before the warm pool; the baseline of this run);
- ``local warm``: the local runner's default: the run's programs forked, as many at once as
  there are cores, from one run process of a warm process, which computed their shared PI-core
  result once; each job stored as its program ends;
- ``local serial``: the same, one program at a time (``PIBENCH_PI_PARALLEL=1``: the warm
  runner before its programs ran side by side; a second baseline of ``local warm``);
- ``docker run``: the docker runner, every PI program of the run in one new container
  (``PIBENCH_PI_WARM=false``; the baseline of ``docker warm``);
- ``docker warm``: the docker runner's default, the run's programs in a long-lived warm PI
  container (both need an engine at ``DOCKER_HOST`` and the image, see docs/deployment.md;
  skipped with the reason otherwise).

For each: upload the REEM-C robot, make a sit-to-stand experiment, upload the held-out trial
once (warm-up: page cache, image layers; not counted), then ``--repeats`` times: POST the run's
files, poll ``GET /runs/{id}`` every 0.25 s until no job is queued or running, and take the wall
time from the request to the last job's ``finished_at`` (stamped in the transaction that stores
its results; all jobs succeeded: balance, sit_to_stand, wrench_cone_margin). It is split into
the upload request (files stored and validated, jobs queued) and the jobs after it; beside it,
the CPU seconds the server's process tree used meanwhile (the fair figure on a loaded machine;
the docker runner's container is outside that tree), and the timeline of the median repetition
(the run recorded, the response, the first claim, the last result; the executor's steps from
the server's log, with each program's CPU seconds). Prints p50/p95 per configuration, the warm
ones against their baseline (``local cold``, ``docker run``), with the 1-minute load average
beside every figure.

    python3 benchmarks/upload_to_results.py                     # 5 repetitions each
    DOCKER_HOST=unix:///run/pibench-podman.sock python3 benchmarks/upload_to_results.py --repeats 10
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

import httpx
import numpy as np
import tomllib

REPO = Path(__file__).resolve().parents[1]
EXPERIMENT = REPO / "sample_data" / "reemc_sts"
#: the trial not used to build the bundled sample experiment (tests/conftest.py: STS_TRIALS)
TRIAL = EXPERIMENT / "477_104"
TRIAL_FILES = ("pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv", "chair_z_pre.csv")
CONDITION = {"chair_height_pct": "100", "foot_position_pct": "25"}
VERSION = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]
TARGETS = {"local warm": 1.0, "docker warm": 2.5}  # s, issue 12 item 3
#: the baselines each configuration is compared with (same run, same machine)
BASELINES = {"local warm": ["local cold", "local serial"], "docker warm": ["docker run"]}
#: how often the run is polled: seldom, so that polling adds little CPU (the time measured is
#: the jobs' own ``finished_at``, not the poll that saw it)
POLL_SECONDS = 0.25


def load() -> str:
    return f"load {os.getloadavg()[0]:.2f}"


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextmanager
def server(data_dir: Path, env: dict[str, str]):
    """``pibench serve --no-samples`` on a free loopback port; yields its API base URL, its pid
    and its log file.
    """
    port = free_port()
    env = {**os.environ, "PIBENCH_DATA_DIR": str(data_dir), **env}
    env.pop("PIBENCH_DATABASE_URL", None)
    log_path = data_dir.parent / "server.log"
    log = open(log_path, "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "pi_algorithms.cli", "serve", "--no-samples", "--port", str(port)],
        env=env,
        cwd=REPO,
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    url = f"http://127.0.0.1:{port}/api/v1"
    try:
        deadline = time.monotonic() + 300
        while True:
            if proc.poll() is not None or time.monotonic() > deadline:
                log.flush()
                output = log_path.read_text()
                raise SystemExit(f"pibench serve did not come up:\n{output}")
            try:
                if httpx.get(f"{url}/health", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                time.sleep(0.1)
        yield url, proc.pid, log_path
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
        log.close()


def tree_cpu_seconds(root: int) -> float:
    """CPU seconds (user + system) used so far by process ``root``, its live descendants and
    every descendant they reaped (Linux ``/proc``); a container's processes are not among them.
    """
    tree: dict[int, list[int]] = {}
    ticks: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:  # ended meanwhile
            continue
        tree.setdefault(int(fields[1]), []).append(int(entry))
        ticks[int(entry)] = sum(map(int, fields[11:15]))  # utime, stime, cutime, cstime
    total, todo = 0, [root]
    while todo:
        pid = todo.pop()
        total += ticks.get(pid, 0)
        todo += tree.get(pid, [])
    return total / os.sysconf("SC_CLK_TCK")


def make_experiment(client: httpx.Client) -> int:
    with (
        open(EXPERIMENT / "robot.yaml", "rb") as y,
        open(EXPERIMENT / "reemc_identified.urdf", "rb") as u,
    ):
        robot = client.post(
            "/robots", files={"robot_yaml": ("robot.yaml", y), "urdf": ("reemc_identified.urdf", u)}
        )
    robot.raise_for_status()
    experiment = client.post(
        "/experiments",
        json={"protocol_id": "sts_chair_height", "robot_id": robot.json()["id"], "name": "bench"},
    )
    experiment.raise_for_status()
    return experiment.json()["id"]


@dataclass
class Repetition:
    """One upload → results: seconds from the request (client clock = server clock, one host)."""

    total: float  # the last job's ``finished_at`` (set in the transaction storing its results)
    accepted: float  # the upload request's response (files stored and validated, jobs queued)
    recorded: float  # the run row's ``created_at`` (after storing and validating the files)
    claimed: float  # the first job's ``started_at`` (claimed by a worker)
    run_id: int
    cpu: float = 0.0  # CPU seconds of the server's process tree meanwhile
    worker: list[str] = field(default_factory=list)  # the executor's timeline lines of this run

    def line(self) -> str:
        """The timeline in ms from the request, then the worker's steps."""
        ms = lambda s: f"{s * 1000:.0f}"  # noqa: E731
        worker = "; ".join(self.worker) or "(no executor timeline in the server log)"
        return (f"run recorded {ms(self.recorded)}, response {ms(self.accepted)}, first job "
                f"claimed {ms(self.claimed)}, last result {ms(self.total)} ms | worker: {worker}")


def stamp(text: str) -> float:
    """A UTC time stamp of the API as POSIX seconds."""
    return datetime.fromisoformat(text).timestamp()


def upload_to_results(client: httpx.Client, experiment_id: int) -> Repetition:
    """Upload the trial, wait until every job succeeded; its timeline (see ``Repetition``)."""
    started_at, start = time.time(), time.perf_counter()
    with ExitStack() as stack:
        files = [("files", (n, stack.enter_context(open(TRIAL / n, "rb")))) for n in TRIAL_FILES]
        response = client.post(f"/experiments/{experiment_id}/runs", files=files, data=CONDITION)
    response.raise_for_status()
    accepted = time.perf_counter() - start
    run = response.json()
    while run["status"] in ("queued", "running"):
        time.sleep(POLL_SECONDS)
        run = client.get(f"/runs/{run['id']}").json()
    jobs = [client.get(f"/jobs/{j['id']}").json() for j in run["jobs"]]
    if run["status"] != "succeeded":
        failures = [(j["pi_program"], j["error"], j["log"][-2000:]) for j in jobs]
        raise SystemExit(f"run {run['status']}: {failures}")
    return Repetition(
        total=max(stamp(j["finished_at"]) for j in jobs) - started_at, accepted=accepted,
        recorded=stamp(run["created_at"]) - started_at,
        claimed=min(stamp(j["started_at"]) for j in jobs) - started_at, run_id=run["id"])


def executor_lines(server_log: Path, run_id: int) -> list[str]:
    """The steps the executor logged for ``run_id`` (``app.jobs.executor``: one line per batch)."""
    pattern = re.compile(
        rf"pibench\.jobs: run {run_id}, jobs [\d,]+ \(([^)]*)\), \w+ runner: (.*)$")
    return [f"{m[1]}: {m[2]}" for m in map(pattern.search, server_log.read_text().splitlines())
            if m]


def measure(name: str, env: dict[str, str], repeats: int) -> list[Repetition]:
    with tempfile.TemporaryDirectory(prefix="pibench-upload-") as tmp:
        with (
            server(Path(tmp) / "data", env) as (url, pid, server_log),
            httpx.Client(base_url=url, timeout=600) as client,
        ):
            experiment_id = make_experiment(client)
            warmup = upload_to_results(client, experiment_id)
            print(f"  {name:12} warm-up {warmup.total:6.2f} s  {load()}", flush=True)
            repetitions = []
            for _ in range(repeats):
                cpu_before = tree_cpu_seconds(pid)
                rep = upload_to_results(client, experiment_id)
                rep.cpu = tree_cpu_seconds(pid) - cpu_before
                repetitions.append(rep)
                print(f"  {name:12} {rep.total:6.2f} s (upload request {rep.accepted:.2f} s, jobs "
                      f"{rep.total - rep.accepted:.2f} s), server CPU {rep.cpu:.2f} s  {load()}",
                      flush=True)
            time.sleep(0.5)  # the executor logs its line right after storing the last result
            for rep in repetitions:
                rep.worker = executor_lines(server_log, rep.run_id)
    return repetitions


def docker_unavailable(image: str) -> str | None:
    """Why the docker configuration cannot run here (None: it can)."""
    try:
        import docker

        client = docker.from_env()
        client.ping()
        if not client.images.list(name=image):
            return f"image {image} missing (docker/build_images.sh)"
    except Exception as exc:  # no SDK, no socket, no daemon
        return f"no container engine at DOCKER_HOST ({exc.__class__.__name__})"
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--image", default=f"pibench:{VERSION}", help="the docker runner's image")
    parser.add_argument("--skip", nargs="*", default=[],
                        choices=["cold", "warm", "serial", "docker", "docker-run"])
    args = parser.parse_args()
    configs = {
        "local cold": {"PIBENCH_RUNNER": "local", "PIBENCH_PI_WARM": "false"},
        "local warm": {"PIBENCH_RUNNER": "local", "PIBENCH_PI_WARM": "true"},
        "local serial": {"PIBENCH_RUNNER": "local", "PIBENCH_PI_WARM": "true",
                         "PIBENCH_PI_PARALLEL": "1"},
        "docker run": {"PIBENCH_RUNNER": "docker", "PIBENCH_PI_IMAGE": args.image,
                       "PIBENCH_PI_WARM": "false"},
        "docker warm": {"PIBENCH_RUNNER": "docker", "PIBENCH_PI_IMAGE": args.image,
                        "PIBENCH_PI_WARM": "true"},
    }
    skipped = {"cold": ["local cold"], "warm": ["local warm"], "serial": ["local serial"],
               "docker": ["docker run", "docker warm"], "docker-run": ["docker run"]}
    configs = {k: v for k, v in configs.items()
               if not any(k in skipped[name] for name in args.skip)}
    print(
        f"upload -> every result stored, trial {TRIAL.name} (3 PI programs), "
        f"{args.repeats} repetitions, {os.cpu_count()} cores, "
        f"DOCKER_HOST={os.environ.get('DOCKER_HOST', '(default)')}  {load()}"
    )
    docker = [name for name in configs if name.startswith("docker")]
    if docker and (reason := docker_unavailable(args.image)):
        print(f"  docker: skipped: {reason}")
        for name in docker:
            del configs[name]
    results = {name: measure(name, env, args.repeats) for name, env in configs.items()}
    print("timeline of the median repetition (ms from the upload request):")
    for name, repetitions in results.items():
        median = sorted(repetitions, key=lambda rep: rep.total)[len(repetitions) // 2]
        print(f"  {name:12} {median.line()}")
    for name, repetitions in results.items():
        seconds, cpu = [rep.total for rep in repetitions], [rep.cpu for rep in repetitions]
        p50, p95 = np.percentile(seconds, [50, 95])
        target = f", target < {TARGETS[name]:.1f} s" if name in TARGETS else ""
        against = "".join(
            f", {p50 / np.median([rep.total for rep in results[base]]):.2f} x {base}'s p50"
            for base in BASELINES.get(name, []) if base in results)
        container = " (+ the container)" if name.startswith("docker") else ""
        print(f"{name:12}: p50 {p50:.2f} s, p95 {p95:.2f} s{target}{against}; server CPU "
              f"median {np.median(cpu):.2f} s{container}  {load()}")


if __name__ == "__main__":
    main()

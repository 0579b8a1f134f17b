"""What a user waits for: HTTP upload of one trial → every result stored, on a running server.

``pibench serve --no-samples`` (uvicorn, SQLite, embedded workers) runs as a subprocess for each
configuration, with a fresh data dir:

- ``local cold``: the local runner, a fresh interpreter per PI program (``PIBENCH_PI_WARM=false``,
  the default before the warm pool; the baseline of this run);
- ``local warm``: the local runner forking each program from a warm process (the default);
- ``docker``: the docker runner, every PI program of the run in one container (needs an engine at
  ``DOCKER_HOST`` and the image, see docs/deployment.md; skipped with the reason otherwise).

For each: upload the REEM-C robot, make a sit-to-stand experiment, upload the held-out trial
once (warm-up: page cache, image layers; not counted), then ``--repeats`` times: POST the run's
files, poll ``GET /runs/{id}`` every 20 ms until no job is queued or running, and take the wall
time from the request to the finished run (all jobs succeeded: balance, sit_to_stand,
wrench_cone_margin). Prints p50/p95 per configuration, each against the cold baseline, with the
1-minute load average beside every figure.

    python3 benchmarks/upload_to_results.py                     # 5 repetitions each
    DOCKER_HOST=unix:///run/pibench-podman.sock python3 benchmarks/upload_to_results.py --repeats 10
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from contextlib import ExitStack, contextmanager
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
TARGETS = {"local warm": 1.0, "docker": 2.5}  # s, issue 12 item 3


def load() -> str:
    return f"load {os.getloadavg()[0]:.2f}"


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextmanager
def server(data_dir: Path, env: dict[str, str]):
    """``pibench serve --no-samples`` on a free loopback port; yields its API base URL."""
    port = free_port()
    env = {**os.environ, "PIBENCH_DATA_DIR": str(data_dir), **env}
    env.pop("PIBENCH_DATABASE_URL", None)
    log = open(data_dir.parent / "server.log", "w")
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
                output = (data_dir.parent / "server.log").read_text()
                raise SystemExit(f"pibench serve did not come up:\n{output}")
            try:
                if httpx.get(f"{url}/health", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                time.sleep(0.1)
        yield url
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
        log.close()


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


def upload_to_results(client: httpx.Client, experiment_id: int) -> float:
    """Seconds from the upload request to the run with every job succeeded."""
    start = time.perf_counter()
    with ExitStack() as stack:
        files = [("files", (n, stack.enter_context(open(TRIAL / n, "rb")))) for n in TRIAL_FILES]
        response = client.post(f"/experiments/{experiment_id}/runs", files=files, data=CONDITION)
    response.raise_for_status()
    run = response.json()
    while run["status"] in ("queued", "running"):
        time.sleep(0.02)
        run = client.get(f"/runs/{run['id']}").json()
    seconds = time.perf_counter() - start
    if run["status"] != "succeeded":
        jobs = [client.get(f"/jobs/{j['id']}").json() for j in run["jobs"]]
        failures = [(j["pi_program"], j["error"], j["log"][-2000:]) for j in jobs]
        raise SystemExit(f"run {run['status']}: {failures}")
    return seconds


def measure(name: str, env: dict[str, str], repeats: int) -> list[float]:
    with tempfile.TemporaryDirectory(prefix="pibench-upload-") as tmp:
        with (
            server(Path(tmp) / "data", env) as url,
            httpx.Client(base_url=url, timeout=600) as client,
        ):
            experiment_id = make_experiment(client)
            warmup = upload_to_results(client, experiment_id)
            print(f"  {name:10} warm-up {warmup:6.2f} s  {load()}", flush=True)
            seconds = []
            for _ in range(repeats):
                seconds.append(upload_to_results(client, experiment_id))
                print(f"  {name:10} {seconds[-1]:6.2f} s  {load()}", flush=True)
    return seconds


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
    parser.add_argument("--skip", nargs="*", default=[], choices=["cold", "warm", "docker"])
    args = parser.parse_args()
    configs = {
        "local cold": {"PIBENCH_RUNNER": "local", "PIBENCH_PI_WARM": "false"},
        "local warm": {"PIBENCH_RUNNER": "local", "PIBENCH_PI_WARM": "true"},
        "docker": {"PIBENCH_RUNNER": "docker", "PIBENCH_PI_IMAGE": args.image},
    }
    configs = {k: v for k, v in configs.items() if k.split()[-1] not in args.skip}
    print(
        f"upload -> every result stored, trial {TRIAL.name} (3 PI programs), "
        f"{args.repeats} repetitions, {os.cpu_count()} cores, "
        f"DOCKER_HOST={os.environ.get('DOCKER_HOST', '(default)')}  {load()}"
    )
    if "docker" in configs and (reason := docker_unavailable(args.image)):
        print(f"  docker: skipped: {reason}")
        del configs["docker"]
    results = {name: np.array(measure(name, env, args.repeats)) for name, env in configs.items()}
    base = np.median(results["local cold"]) if "local cold" in results else None
    for name, seconds in results.items():
        p50, p95 = np.percentile(seconds, [50, 95])
        target = f", target < {TARGETS[name]:.1f} s" if name in TARGETS else ""
        against = (
            f", {base / p50:.1f}x faster than local cold"
            if base is not None and name != "local cold"
            else ""
        )
        print(f"{name:10}: p50 {p50:.2f} s, p95 {p95:.2f} s{target}{against}  {load()}")


if __name__ == "__main__":
    main()

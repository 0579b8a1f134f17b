"""Cost of the docker runner against the local runner, the image already present.

Per job: one PI program (default ``balance``, the heaviest) on one real REEM-C trial, run by
each runner ``--repeats`` times, alternating; median wall seconds of ``Runner.run`` each, the
difference (target: docker at most 1.5 s more per job) and the ratio. Upload → every result
stored, through a running server, with each runner: ``benchmarks/upload_to_results.py``.

The engine is the one of ``DOCKER_HOST`` (podman's Docker API in .ci/run). Every figure is
printed with the 1-minute load average.

    DOCKER_HOST=unix:///run/pibench-podman.sock python3 benchmarks/docker_runner.py
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

import tomllib

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from app.core.config import Settings  # noqa: E402
from app.jobs.runners import RunSpec, make_runner  # noqa: E402
from app.jobs.runners.base import out_dir  # noqa: E402

EXPERIMENT = REPO / "sample_data" / "reemc_sts"
TRIAL = EXPERIMENT / "477_104"
VERSION = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]


def load() -> str:
    return f"load {os.getloadavg()[0]:.2f}"


def job_inputs(folder: Path) -> list[Path]:
    """The files a job of the trial gets (robot files, run files, condition), as the executor writes
    them.
    """
    folder.mkdir()
    sources = [EXPERIMENT / "robot.yaml", EXPERIMENT / "reemc_identified.urdf",
               *sorted(TRIAL.glob("*.csv")), TRIAL / "condition.yaml"]
    return [Path(shutil.copy(src, folder / src.name)) for src in sources]


def time_job(runner, inputs: list[Path], work: Path, program: str) -> float:
    out = out_dir(work / "jobs", f"{runner.name}-{time.monotonic_ns()}")
    start = time.perf_counter()
    result = runner.run(RunSpec(program, inputs, out, threading.Event()))
    seconds = time.perf_counter() - start
    if result.error:
        raise SystemExit(f"{runner.name} runner: {result.error}\n{result.log}")
    return seconds


def per_job(image: str, program: str, repeats: int) -> None:
    runners = [make_runner(Settings(runner=name, pi_image=image)) for name in ("local", "docker")]
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        inputs = job_inputs(work / "in")
        for runner in runners:  # warm-up: page cache, image layers, the engine's connection
            time_job(runner, inputs, work, program)
        seconds = {runner.name: [] for runner in runners}
        for _ in range(repeats):
            for runner in runners:
                seconds[runner.name].append(time_job(runner, inputs, work, program))
                print(f"  {runner.name:6} {seconds[runner.name][-1]:6.2f} s  {load()}")
    local, docker = (statistics.median(seconds[n]) for n in ("local", "docker"))
    print(f"per job ({program}, trial {TRIAL.name}, median of {repeats}): local {local:.2f} s, "
          f"docker {docker:.2f} s, docker - local {docker - local:+.2f} s (target <= +1.50 s), "
          f"ratio {docker / local:.2f}  {load()}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--image", default=f"pibench:{VERSION}")
    parser.add_argument("--program", default="balance", help="PI program of the per-job figure")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print(f"engine DOCKER_HOST={os.environ.get('DOCKER_HOST', '(default)')}, image {args.image}, "
          f"{os.cpu_count()} cores, {load()}")
    per_job(args.image, args.program, args.repeats)


if __name__ == "__main__":
    main()

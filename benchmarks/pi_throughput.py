"""Throughput of the full per-frame balance metric set on the REEM-C model.

Tiles a real sit-to-stand trial to at least ``--frames`` frames (default 100,000), then times
``compute_frame_quantities`` (the Pinocchio pass) + ``per_frame_metrics`` (ZMP, CoP, CP, FPE,
BoS distances, torque usage, ...) + the aggregate PIs, on one thread. Prints frames/s per stage
and in total (CPU time of this process), the peak RSS (resource) and the peak traced
Python/numpy heap (tracemalloc, second pass); then the same figures of the baseline revision
(``--baseline``, default ``BASELINE``): this script run again on a ``git archive`` of it.

    python3 benchmarks/pi_throughput.py [--frames 100000] [--mode physical|reference]
        [--baseline REV | --baseline ""]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import resource  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from pi_algorithms.dynamics import compute_frame_quantities  # noqa: E402
from pi_algorithms.ingest import read_run  # noqa: E402
from pi_algorithms.model import RobotModel  # noqa: E402
from pi_algorithms.pipeline import RunResult, aggregate_pis, per_frame_metrics  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
EXPERIMENT = REPO / "sample_data" / "reemc_sts"
#: main before issue 12's round on the core (dccrba pass, gift-wrapped BoS distances over
#: (queries x edges x frames) arrays, FPE bisection with trigonometric functions)
BASELINE = "21b24b0"


def tiled_run(robot: RobotModel, frames: int):
    """The trial 498_125 repeated until it has ``frames`` frames, on a continuous clock."""
    run = read_run(EXPERIMENT / "498_125", robot)
    reps = -(-frames // run.n_frames)
    dt = float(np.median(np.diff(run.time)))
    span = run.time[-1] - run.time[0] + dt
    time_ = (run.time[None, :] + span * np.arange(reps)[:, None]).ravel()[:frames]
    tile = {name: np.tile(getattr(run, name), (reps, 1))[:frames]
            for name in ("q", "v", "a", "tau", "wrench_l", "wrench_r")}
    return dataclasses.replace(run, time=time_, chair_force=None, **tile)


def run_once(robot, run, mode, clock=time.process_time):
    """CPU seconds of the three stages (process time: robust to other load on a shared machine)."""
    t0 = clock()
    fq = compute_frame_quantities(robot, run, mode)
    t1 = clock()
    table = per_frame_metrics(robot, run, fq, mode)
    t2 = clock()
    aggregate_pis(RunResult(robot=robot, run=run, quantities=fq, mode=mode, table=table))
    t3 = clock()
    return t1 - t0, t2 - t1, t3 - t2


def baseline_lines(revision: str, frames: int, mode: str) -> list[str]:
    """This script's output with the package of ``revision`` (a ``git archive`` of it first on
    PYTHONPATH), or the reason there is none.
    """
    with tempfile.TemporaryDirectory(prefix="pibench_throughput_") as folder:
        archive = subprocess.run(["git", "-C", str(REPO), "archive", revision],
                                 capture_output=True)
        if archive.returncode != 0:
            return [f"baseline {revision}: not measured ({archive.stderr.decode().strip()})"]
        subprocess.run(["tar", "-x", "-C", folder], input=archive.stdout, check=True)
        run = subprocess.run(
            [sys.executable, __file__, "--frames", str(frames), "--mode", mode, "--baseline", ""],
            capture_output=True, text=True, cwd=folder, env={**os.environ, "PYTHONPATH": folder})
    if run.returncode != 0:
        return [f"baseline {revision}: failed ({run.stderr.strip()[-500:]})"]
    return [f"baseline {revision}: {line}" for line in run.stdout.splitlines()]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100_000)
    parser.add_argument("--mode", choices=("physical", "reference"), default="physical")
    parser.add_argument("--baseline", default=BASELINE,
                        help='git revision measured beside ("" for none)')
    args = parser.parse_args()
    robot = RobotModel.from_config(EXPERIMENT / "robot.yaml")
    run = tiled_run(robot, args.frames)
    n = run.n_frames
    wall = time.perf_counter()
    dynamics, metrics, aggregates = run_once(robot, run, args.mode)
    wall = time.perf_counter() - wall
    total = dynamics + metrics + aggregates
    peak_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    tracemalloc.start()
    run_once(robot, run, args.mode)
    peak_heap = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    print(f"REEM-C ({robot.nv} DoF), {n} frames, mode {args.mode}, 1 thread, CPU time "
          f"(wall {wall:.2f} s, load average {os.getloadavg()[0]:.1f})")
    print(f"  Pinocchio pass (+ feet)          {dynamics:7.3f} s  {n / dynamics:10,.0f} frames/s")
    print(f"  per-frame metrics (vectorized)  {metrics:7.3f} s  {n / metrics:10,.0f} frames/s")
    print(
        f"  aggregate PIs                   {aggregates:7.3f} s  {n / aggregates:10,.0f} frames/s"
    )
    print(f"  total                           {total:7.3f} s  {n / total:10,.0f} frames/s"
          f"  ({1e6 * total / n:.1f} µs/frame)")
    print(f"  peak RSS {peak_rss:.0f} MiB; peak traced heap (tracemalloc) {peak_heap:.0f} MiB",
          flush=True)
    if args.baseline:
        print("\n".join(baseline_lines(args.baseline, args.frames, args.mode)))


if __name__ == "__main__":
    main()

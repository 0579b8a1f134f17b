"""Throughput of the full per-frame balance metric set on the REEM-C model.

Tiles a real sit-to-stand trial to at least ``--frames`` frames (default 100,000), then times
``compute_frame_quantities`` (the Pinocchio pass) + ``per_frame_metrics`` (ZMP, CoP, CP, FPE,
BoS distances, torque usage, ...) + the aggregate PIs, on one thread. Prints frames/s per stage
and in total (CPU time of this process), the peak RSS (resource) and the peak traced
Python/numpy heap (tracemalloc, second pass).

    python3 benchmarks/pi_throughput.py [--frames 100000] [--mode physical|reference]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import resource  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from pi_algorithms.dynamics import compute_frame_quantities  # noqa: E402
from pi_algorithms.ingest import read_run  # noqa: E402
from pi_algorithms.model import RobotModel  # noqa: E402
from pi_algorithms.pipeline import RunResult, aggregate_pis, per_frame_metrics  # noqa: E402

EXPERIMENT = Path(__file__).resolve().parents[1] / "sample_data" / "reemc_sts"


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100_000)
    parser.add_argument("--mode", choices=("physical", "reference"), default="physical")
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
    print(f"  Pinocchio pass (centroidal+feet) {dynamics:7.3f} s  {n / dynamics:10,.0f} frames/s")
    print(f"  per-frame metrics (vectorized)  {metrics:7.3f} s  {n / metrics:10,.0f} frames/s")
    print(
        f"  aggregate PIs                   {aggregates:7.3f} s  {n / aggregates:10,.0f} frames/s"
    )
    print(f"  total                           {total:7.3f} s  {n / total:10,.0f} frames/s"
          f"  ({1e6 * total / n:.1f} µs/frame)")
    print(f"  peak RSS {peak_rss:.0f} MiB; peak traced heap (tracemalloc) {peak_heap:.0f} MiB")


if __name__ == "__main__":
    main()

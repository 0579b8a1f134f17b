"""``pibench generate all``: every scenario into one folder, sharing one process pool.

Writes ``OUT/sit_to_stand_P1``, ``OUT/sit_to_stand_P2`` (the two ladders),
``OUT/push_recovery/<controller>`` and ``OUT/heavy_interaction/<task>``, the layout of
``sample_data/generated``, each with its ``summary.yaml``; every run folder has its
``ground_truth.csv``. Sizes:

- ``--full``: every level of both ladders (8 each, not stopping at the first failed one) × 3
  repetitions at 200 Hz, every controller's push series (5–60 N s, 3 s runs), both load ladders;
- default: the same, the ladders stopping at their first failed level (as ``sit-to-stand``);
- ``--quick``: the sizes of ``sample_data/generated`` (3 repetitions at 50 Hz, short series).

All runs are submitted at once to ``--jobs`` workers, so the cores stay busy across scenarios.
Each experiment shows its progress bar, then its runs' count and CPU time and the runs done of
all; at the end the runs' count, the wall time, the CPU time (workers included, and each
worker's) and the load average.
"""

from __future__ import annotations

import argparse
import importlib
import os
import resource
import time
from pathlib import Path
from typing import Callable

from simulation.parallel import Runner, add_run_arguments
from simulation.scenarios.push_recovery import DEFAULT_ROBOT

HELP = "every scenario (both sit-to-stand ladders, push series, heavy interaction) in one folder"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``pibench generate all``: output folder, robot, jobs, time step."""
    parser.add_argument("--out", type=Path, required=True, help="folder receiving every experiment")
    parser.add_argument(
        "--robot", type=Path, default=DEFAULT_ROBOT, help="robot.yaml (URDF beside it)"
    )
    parser.add_argument("--seed", type=int, default=0, help="sit-to-stand perturbations")
    parser.add_argument("--no-plot", action="store_true",
                        help="no ladder figures (default: OUT/sit_to_stand_P1.png, ..._P2.png)")
    size = parser.add_mutually_exclusive_group()
    size.add_argument("--full", action="store_true",
                      help="every level x 3 repetitions, every controller's full push series")
    size.add_argument("--quick", action="store_true", help="the sizes of sample_data/generated")
    add_run_arguments(parser)


def scenario_arguments(args: argparse.Namespace) -> dict[str, list[list[str]]]:
    """Module name -> the command lines (one per experiment) of its ``pibench generate`` parser."""
    common = ["--robot", str(args.robot), "--timestep", str(args.timestep)]
    size = ["--quick"] if args.quick else []
    ladders = [["--protocol", protocol, "--out", str(args.out / f"sit_to_stand_{protocol}"),
                "--seed", str(args.seed), *common, *size, *(["--all-levels"] if args.full else []),
                *(["--no-plot"] if args.no_plot else [])]
               for protocol in ("P1", "P2")]
    return {"sit_to_stand": ladders,
            "push_recovery": [["--out", str(args.out / "push_recovery"), *common, *size]],
            "heavy_interaction": [["--out", str(args.out / "heavy_interaction"), *common, *size]]}


def run(args: argparse.Namespace) -> int:
    """Generate every scenario's experiment into ``--out`` through one process pool; prints wall and
    CPU time.
    """
    start, cpu, load = time.perf_counter(), _cpu_seconds(), os.getloadavg()[0]
    with Runner(args.jobs) as runner:
        experiments = []  # (folder, index of its first task, of the next one's, its finisher)
        for name, command_lines in scenario_arguments(args).items():
            for argv in command_lines:
                first = runner.submitted
                finish = start_command(runner, name, argv)
                experiments.append((argv[argv.index("--out") + 1], first, runner.submitted, finish))
        for folder, first, stop, finish in experiments:
            finish()
            simulated = sum(measure is not None for measure in runner.measures()[first:stop])
            print(f"{Path(folder).name}: {simulated} runs, {runner.task_cpu(first, stop):.1f} s "
                  f"CPU; {runner.finished}/{runner.submitted} runs done, "
                  f"{time.perf_counter() - start:.0f} s", flush=True)
    runs = sum(1 for _ in args.out.rglob("condition.yaml"))
    shares = " + ".join(f"{seconds:.1f}" for seconds in runner.worker_cpu.values())
    print(f"{runs} runs in {args.out}: {time.perf_counter() - start:.1f} s wall, "
          f"{_cpu_seconds() - cpu:.1f} s CPU (workers included{f': {shares} s' if shares else ''})"
          f" on {args.jobs} worker(s), load average {load:.1f} at the start, "
          f"{os.getloadavg()[0]:.1f} at the end")
    return 0


def start_command(runner: Runner, name: str, argv: list[str]) -> Callable[[], None]:
    """Submit the runs of ``pibench generate <name> ARGV`` (``name``: a module of
    ``simulation.scenarios``) to ``runner``; returns the function that collects them and writes
    the experiment's summary.
    """
    module = importlib.import_module(f"simulation.scenarios.{name}")
    parser = argparse.ArgumentParser(prog=f"pibench generate {name}")
    module.add_arguments(parser)
    return module.start(runner, parser.parse_args(argv))


def _cpu_seconds() -> float:
    """CPU time [s] of this process and its finished children (the pool's workers)."""
    own, children = (
        resource.getrusage(resource.RUSAGE_SELF),
        resource.getrusage(resource.RUSAGE_CHILDREN),
    )
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime

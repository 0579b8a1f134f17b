"""Wall and CPU time of whole generated series, serial against a process pool, in the same run.

    python3 benchmarks/ladder_parallel.py          # P1 ladder 8 levels x 3; Hyon pushes 5..60 N s
    python3 benchmarks/ladder_parallel.py --quick  # 3 levels x 2; 6 pushes (a loaded machine)
    python3 benchmarks/ladder_parallel.py --jobs 2 --timestep 0.001

Each scenario is a ``pibench generate`` command (the sit-to-stand ladder with ``--all-levels``,
every level at 200 Hz output; the push series of one controller) run in this process, once with
one job and once with ``--jobs N`` workers (default: all cores), each into its own folder; the
modules are imported before either, as by ``pibench generate`` before its pool starts. One line
per scenario: wall and CPU time of both (the pool's workers included) with the load average
before each, the speed-up, the CPU time of each worker, and whether both folders hold the same
bytes (the pool must not change the data).

On a machine shared with other sessions the wall-time speed-up is bounded by the scheduler, not
by the pool: Linux's autogroup scheduling (``/proc/sys/kernel/sched_autogroup_enabled``) shares
the CPU between sessions, so all the processes of this one together get one session's share.
``bound`` is the speed-up if every worker had a core: serial CPU time over the busiest worker's
plus the submitting process's CPU time.
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
from pathlib import Path

from simulation.parallel import Runner, default_jobs
from simulation.scenarios.all import start_command


def scenarios(args: argparse.Namespace) -> dict[str, tuple[str, list[str]]]:
    """Scenario label -> its ``simulation.scenarios`` module and arguments (without --out)."""
    levels, reps = (3, 2) if args.quick else (args.levels, args.repetitions)
    pushes = [str(i) for i in (range(10, 70, 10) if args.quick else range(5, 65, 5))]
    step = ["--timestep", str(args.timestep)]
    return {
        f"sit-to-stand {args.protocol} ladder ({levels} levels x {reps})":
            ("sit_to_stand", ["--protocol", args.protocol, "--all-levels", "--no-plot",
                              "--repetitions", str(reps), "--max-levels", str(levels), *step]),
        f"push series {args.controller} ({len(pushes)} pushes)":
            ("push_recovery", ["--controller", args.controller,
                               *[arg for impulse in pushes for arg in ("--impulse", impulse)],
                               *step]),
    }


def cpu_seconds() -> tuple[float, float]:
    """CPU time [s] of this process, and of it with its finished children (the pool's workers)."""
    own, children = (resource.getrusage(who) for who in (resource.RUSAGE_SELF,
                                                         resource.RUSAGE_CHILDREN))
    self_cpu = own.ru_utime + own.ru_stime
    return self_cpu, self_cpu + children.ru_utime + children.ru_stime


def generate(name: str, argv: list[str], out: Path, jobs: int) -> dict:
    """Run one scenario command on ``jobs`` workers: wall, CPU, own CPU [s], load, worker CPUs."""
    load, (own, cpu), start = os.getloadavg()[0], cpu_seconds(), time.perf_counter()
    with Runner(jobs) as runner:
        start_command(runner, name, [*argv, "--out", str(out)])()
    wall, (own_end, cpu_end) = time.perf_counter() - start, cpu_seconds()
    return {"wall": wall, "cpu": cpu_end - cpu, "own": own_end - own, "load": load,
            "workers": sorted(runner.worker_cpu.values())}


def files(root: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--protocol", choices=("P1", "P2"), default="P1")
    parser.add_argument("--levels", type=int, default=8)
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--controller", default="hyon", help="push-recovery controller")
    parser.add_argument("--quick", action="store_true", help="3 levels x 2 repetitions, 6 pushes")
    parser.add_argument("--timestep", type=float, default=0.002, help="physics step [s]")
    parser.add_argument("--jobs", type=int, default=default_jobs())
    args = parser.parse_args()
    for label, (name, argv) in scenarios(args).items():
        with tempfile.TemporaryDirectory() as tmp:
            serial = generate(name, argv, Path(tmp) / "serial", 1)
            pool = generate(name, argv, Path(tmp) / "pool", args.jobs)
            same = files(Path(tmp) / "serial") == files(Path(tmp) / "pool")
            runs = sum(1 for _ in (Path(tmp) / "serial").rglob("condition.yaml"))
        bound = serial["cpu"] / (pool["own"] + max(pool["workers"]))
        print(f"{label}, {runs} runs, {args.timestep * 1e3:g} ms step: serial {serial['wall']:.1f} "
              f"s wall, {serial['cpu']:.1f} s CPU (load {serial['load']:.1f}); {args.jobs} workers "
              f"{pool['wall']:.1f} s wall, {pool['cpu']:.1f} s CPU (load {pool['load']:.1f}; "
              f"workers {' + '.join(f'{w:.1f}' for w in pool['workers'])} s): "
              f"{serial['wall'] / pool['wall']:.2f}x wall on {os.cpu_count()} cores (bound "
              f"{bound:.2f}x); identical files: {same}", flush=True)


if __name__ == "__main__":
    main()

"""Wall time of whole generated series, serial against a process pool, in the same run.

    python3 benchmarks/ladder_parallel.py          # P1 ladder 8 levels x 3; Hyon pushes 5..60 N s
    python3 benchmarks/ladder_parallel.py --quick  # 3 levels x 1; 4 pushes (a loaded machine)
    python3 benchmarks/ladder_parallel.py --jobs 2 --timestep 0.001

Each scenario is a ``pibench generate`` command (the sit-to-stand ladder with ``--all-levels``,
every level at 200 Hz output; the push series of one controller), run once with ``--jobs 1``
and once with ``--jobs N`` (default: all cores), each into its own folder. One line per
scenario: both wall times, the speed-up, the load average before each, and whether both folders
hold the same bytes (the pool must not change the data).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from pi_algorithms.cli import main as pibench
from simulation.parallel import default_jobs


def scenarios(args: argparse.Namespace) -> dict[str, list[str]]:
    """Scenario label -> its ``pibench generate`` arguments (without --out and --jobs)."""
    levels, reps = (3, 1) if args.quick else (args.levels, args.repetitions)
    pushes = ["10", "20", "30", "40"] if args.quick else [str(i) for i in range(5, 65, 5)]
    step = ["--timestep", str(args.timestep)]
    return {
        f"sit-to-stand {args.protocol} ladder ({levels} levels x {reps})":
            ["sit-to-stand", "--protocol", args.protocol, "--all-levels", "--no-plot",
             "--repetitions", str(reps), "--max-levels", str(levels), *step],
        f"push series {args.controller} ({len(pushes)} pushes)":
            ["push-recovery", "--controller", args.controller,
             *[arg for impulse in pushes for arg in ("--impulse", impulse)], *step],
    }


def generate(command: list[str], out: Path, jobs: int) -> float:
    """Wall seconds of one ``pibench generate`` command."""
    start = time.perf_counter()
    pibench(["generate", *command, "--out", str(out), "--jobs", str(jobs)])
    return time.perf_counter() - start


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
    parser.add_argument("--quick", action="store_true", help="3 levels x 1 repetition, 4 pushes")
    parser.add_argument("--timestep", type=float, default=0.002, help="physics step [s]")
    parser.add_argument("--jobs", type=int, default=default_jobs())
    args = parser.parse_args()
    lines = []
    for label, command in scenarios(args).items():
        with tempfile.TemporaryDirectory() as tmp:
            load_serial = os.getloadavg()[0]
            serial = generate(command, Path(tmp) / "serial", 1)
            load_pool = os.getloadavg()[0]
            pooled = generate(command, Path(tmp) / "pool", args.jobs)
            same = files(Path(tmp) / "serial") == files(Path(tmp) / "pool")
            runs = sum(1 for _ in (Path(tmp) / "serial").rglob("condition.yaml"))
        lines.append(
            f"{label}, {runs} runs, {args.timestep * 1e3:g} ms step: serial {serial:.1f} s wall "
            f"(load {load_serial:.1f}), {args.jobs} workers {pooled:.1f} s wall (load "
            f"{load_pool:.1f}): {serial / pooled:.2f}x on {os.cpu_count()} cores; "
            f"identical files: {same}"
        )
    print("\n".join(lines))


if __name__ == "__main__":
    main()

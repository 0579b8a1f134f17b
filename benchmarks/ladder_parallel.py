"""Wall time of a whole generated ladder, serial against a process pool, in the same run.

    python3 benchmarks/ladder_parallel.py      # sit-to-stand P1, 8 levels x 3 repetitions
    python3 benchmarks/ladder_parallel.py --repetitions 1 --jobs 2 --timestep 0.001

The ladder is ``pibench generate sit-to-stand --all-levels`` (every level, 200 Hz output), once
with ``--jobs 1`` and once with ``--jobs N`` (default: all cores), each into its own folder; the
script prints both wall times, the speed-up, the load average, and checks that both folders hold
the same bytes (the pool does not change the data).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from pi_algorithms.cli import main as pibench
from simulation.parallel import default_jobs


def generate(out: Path, jobs: int, args: argparse.Namespace) -> float:
    """Wall seconds of one ``pibench generate sit-to-stand`` run."""
    start = time.perf_counter()
    pibench(["generate", "sit-to-stand", "--protocol", args.protocol, "--all-levels", "--out",
             str(out), "--repetitions", str(args.repetitions), "--max-levels", str(args.levels),
             "--timestep", str(args.timestep), "--jobs", str(jobs)])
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
    parser.add_argument("--timestep", type=float, default=0.002, help="physics step [s]")
    parser.add_argument("--jobs", type=int, default=default_jobs())
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        load_before = os.getloadavg()[0]
        serial = generate(Path(tmp) / "serial", 1, args)
        load_mid = os.getloadavg()[0]
        pooled = generate(Path(tmp) / "pool", args.jobs, args)
        same = files(Path(tmp) / "serial") == files(Path(tmp) / "pool")
        runs = sum(1 for _ in (Path(tmp) / "serial").rglob("condition.yaml"))
    print(f"sit-to-stand {args.protocol}, {runs} runs ({args.levels} levels x {args.repetitions}), "
          f"{args.timestep * 1e3:g} ms step: serial {serial:.1f} s wall (load {load_before:.1f}), "
          f"{args.jobs} workers {pooled:.1f} s wall (load {load_mid:.1f} -> "
          f"{os.getloadavg()[0]:.1f}): {serial / pooled:.2f}x on {os.cpu_count()} cores; "
          f"identical files: {same}")


if __name__ == "__main__":
    main()

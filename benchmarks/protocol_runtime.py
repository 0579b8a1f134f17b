"""Runtime of a whole protocol: 24 sit-to-stand runs of 2 s at 200 Hz (target < 3 s).

The experiment is synthesized from the real REEM-C trial 498_125 (sample_data): the 2.02 s around
its sit-to-stand motion, resampled to 200 Hz, the chair force put on the kinematic clock
(``chair.csv``), labelled with the 8 levels x 3 repetitions of protocol P1. The timed part is what
``pibench protocol sts_chair_height`` does: every PI program of the protocol on every run
(sit_to_stand, wrench_cone_margin), the inter-run aggregates, the score and the report files.

Each measurement runs in a fresh process (nothing imported or cached before it): serial and with
the runs over every core (``--jobs``, a process pool; the same PI values), the CPU time counting
the workers'. Beside them, the same script of the baseline revision (``--baseline``, a
``git archive`` of it) on the same experiment, serial; every line carries the 1-minute load
average.

    python3 benchmarks/protocol_runtime.py [--jobs N ...] [--keep DIR] [--baseline REV | --no-baseline]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from pi_algorithms.ingest import read_run
from pi_algorithms.ingest.run import interpolate_rows
from pi_algorithms.model import RobotModel
from pi_algorithms.protocol import load_protocol, summarize_experiment
from pi_algorithms.protocol.report import write_report
from pi_algorithms.protocol.runner import compute_runs, find_runs

REPO = Path(__file__).resolve().parents[1]
SOURCE = REPO / "sample_data" / "reemc_sts"
TRIAL, WINDOW, MOTION_START = "498_125", (12.60, 14.62), 12.74
RATE = 200.0
LEVELS = (120, 115, 110, 105, 100, 95, 90, 85)
REPETITIONS = 3
#: main before this round's protocol speed-ups (cone cache, robot cache, Pillow summary plot)
BASELINE = "d8244fe"


def synthesize(out: Path) -> int:
    """Write the experiment folder; returns the number of frames per run."""
    out.mkdir(parents=True, exist_ok=True)
    for name in ("robot.yaml", "reemc_identified.urdf"):
        shutil.copy(SOURCE / name, out)
    grid = np.arange(WINDOW[0], WINDOW[1], 1.0 / RATE)
    tables = {}
    for name in ("pos", "vel", "acc", "trq", "ftl", "ftr"):
        frame = pd.read_csv(SOURCE / TRIAL / f"{name}.csv", sep=";")
        values = interpolate_rows(
            frame["time"].to_numpy(), frame.drop(columns="time").to_numpy(), grid, 0.0
        )
        tables[name] = pd.DataFrame(values, columns=frame.columns[1:]).assign(time=grid - grid[0])
    chair = read_run(SOURCE / TRIAL, RobotModel.from_config(SOURCE / "robot.yaml")).chair_force
    pos_time = pd.read_csv(SOURCE / TRIAL / "pos.csv", sep=";", usecols=["time"])["time"].to_numpy()
    force = np.interp(grid, pos_time, np.nan_to_num(chair, nan=float(np.nanmin(chair))))
    tables["chair"] = pd.DataFrame({"time": grid - grid[0], "force_z": force})
    for level in LEVELS:
        for rep in range(1, REPETITIONS + 1):
            run = out / f"P1_{level:03d}_rep{rep}"
            run.mkdir()
            for name, table in tables.items():
                cols = ["time", *[c for c in table.columns if c != "time"]]
                table[cols].to_csv(run / f"{name}.csv", sep=";", index=False)
            condition = {
                "protocol": "P1",
                "chair_height_pct": level,
                "foot_position_pct": 25,
                "repetition": rep,
                "motion_start_time": round(MOTION_START - WINDOW[0], 4),
            }
            (run / "condition.yaml").write_text(yaml.safe_dump(condition, sort_keys=False))
    return len(grid)


def cpu_seconds() -> float:
    """CPU time (s) of this process and of its children that have ended (the workers)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(
        resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def run_protocol(experiment: Path, results: Path, jobs: int) -> str:
    """Time what ``pibench protocol`` does on ``experiment``; the line to print."""
    protocol = load_protocol("sts_chair_height")
    start, cpu = time.perf_counter(), cpu_seconds()
    runs = compute_runs(protocol, find_runs(experiment, protocol), results, jobs=jobs)
    summary = summarize_experiment(protocol, [(r.condition, r.pis) for r in runs])
    write_report(summary, protocol, results, {r.name: r.errors for r in runs if r.errors})
    elapsed, cpu = time.perf_counter() - start, cpu_seconds() - cpu
    frames = len(
        np.loadtxt(experiment / runs[0].name / "pos.csv", delimiter=";", skiprows=1, usecols=0)
    )
    return (
        f"{len(runs)} runs x {frames} frames ({frames / RATE:.2f} s at {RATE:g} Hz), "
        f"programs {', '.join(a.name for a in protocol.pi_algo)}, {jobs} job(s): "
        f"{elapsed:.2f} s wall, {cpu:.2f} s CPU (this process and its workers) "
        f"({elapsed / len(runs) * 1000:.0f} ms per run; target < 3 s); "
        f"score {summary['score']['value']} (load {os.getloadavg()[0]:.1f})"
    )


def measured_line(tree: Path, experiment: Path, results: Path, jobs: int) -> str:
    """``run_protocol`` of the ``pi_algorithms`` in ``tree`` in a fresh process (nothing imported
    or cached before), or why it failed.
    """
    # this script's timing code on the tree's pi_algorithms (PYTHONPATH precedes the editable
    # install)
    code = (
        "import importlib.util, pathlib, pi_algorithms\n"
        f"assert pathlib.Path(pi_algorithms.__file__).is_relative_to({str(tree)!r})\n"
        f"spec = importlib.util.spec_from_file_location('timing', {__file__!r})\n"
        "timing = importlib.util.module_from_spec(spec); spec.loader.exec_module(timing)\n"
        f"print(timing.run_protocol(pathlib.Path({str(experiment)!r}), "
        f"pathlib.Path({str(results)!r}), {jobs}))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tree,
        env={**os.environ, "PYTHONPATH": str(tree)},
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        return f"failed: {done.stderr.strip().splitlines()[-1:]}"
    return done.stdout.strip().splitlines()[-1]


def baseline_line(revision: str, experiment: Path, results: Path, jobs: int, work: Path) -> str:
    """``run_protocol`` of the baseline revision's code on the same experiment (a fresh process)."""
    tree = work / "baseline"
    archive = subprocess.run(["git", "-C", str(REPO), "archive", revision], capture_output=True)
    if archive.returncode != 0:
        return f"baseline {revision}: not available ({archive.stderr.decode().strip()})"
    tree.mkdir()
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive.stdout, check=True)
    return f"baseline {revision}: {measured_line(tree, experiment, results, jobs)}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--keep", type=Path, help="write the experiment and results here (kept)")
    parser.add_argument(
        "--jobs",
        type=int,
        nargs="+",
        default=sorted({1, os.cpu_count() or 1}),
        help="runs in parallel (pibench protocol --jobs), one measurement each (default: 1 and "
        "the number of cores)",
    )
    parser.add_argument(
        "--baseline", default=BASELINE, help="git revision measured in the same run (serial)"
    )
    parser.add_argument("--no-baseline", action="store_true")
    args = parser.parse_args()
    root = args.keep or Path(tempfile.mkdtemp(prefix="pibench_protocol_"))
    experiment = root / "experiment"
    synthesize(experiment)
    for jobs in args.jobs:
        line = measured_line(REPO, experiment, root / f"results_{jobs}_jobs", jobs)
        print(f"now:      {line}", flush=True)
    if not args.no_baseline:
        print(
            baseline_line(args.baseline, experiment, root / "results_baseline", 1, root),
            flush=True,
        )
    if args.keep is None:
        shutil.rmtree(root)


if __name__ == "__main__":
    main()

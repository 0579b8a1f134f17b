"""End-to-end speed of the command line, each figure beside its baseline measured in the same run.

- ``pibench compute`` on a REEM-C run of ``--frames`` frames (the real trial 498_125 repeated on a
  continuous clock, written as CSV): wall and CPU time of the whole command with every output
  (PI files, metrics.csv, balance.png), one core, peak RSS; beside it the core alone (dynamics +
  metrics + aggregates in this process) and the same command of the baseline revision
  (``--baseline``, default ``BASELINE``) run from a ``git archive`` of it.
- one real trial (477_104, 774 frames) through ``pibench compute``, and ``pibench --help`` and
  ``pibench list-pis``: wall and CPU, best of ``--repeat``, now and baseline.
- the read path of the big run (``open_run`` + ``frames`` of every chunk, as ``pibench compute``
  reads it), CPU, beside that of ``READ_BASELINE``.
- the per-frame table of the big run written as metrics.csv (values/s) and Parquet, beside the
  same text by the formatter of ``FIXED_POINT_BASELINE``, the 15-digit text of
  ``WRITER_BASELINE`` and pandas' ``DataFrame.to_csv``, on the same table.
- ``--sizes``: ``pibench compute`` at several sizes (e.g. 100000,300000,1000000), time and peak
  RSS per size, to show how the cost grows (linear: µs per frame constant; RSS bounded by the
  chunks of ``pipeline.compute_run_streamed``), each beside the baseline's up to
  ``--baseline-max-frames`` (the baseline holds the whole run in memory).

One core: the BLAS and polars thread pools are set to one thread.

Every line carries the 1-minute load average (the machine may be shared).

    python3 benchmarks/compute_e2e.py [--frames 100000] [--sizes 100000,300000] [--no-baseline]
    python3 benchmarks/compute_e2e.py --short-only --repeat 3   # the one-trial lines only
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "POLARS_MAX_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import importlib.util  # noqa: E402
import shutil  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SAMPLE = REPO / "sample_data" / "reemc_sts"
ROBOT = SAMPLE / "robot.yaml"
#: main before this round's work on issue 12 (numpy reading, arrays for the table, Pillow picture,
#: PI catalog); ``--baseline 2cf09e8`` measures against main before any of issue 12
BASELINE = "d8244fe"
#: main before this round's fixed-point metrics.csv (the 15-significant-digit vectorised text)
WRITER_BASELINE = "24ba588"
#: main with the first fixed-point writer (the same text as now, a fresh array for every step)
FIXED_POINT_BASELINE = "21b24b0"
#: main before this round's reading (16 MiB blocks, every long table stored on disk, row-major)
READ_BASELINE = "21b24b0"
TABLES = ("pos", "vel", "acc", "trq", "ftl", "ftr")


def load() -> str:
    return f"load {os.getloadavg()[0]:.1f}"


def tiled_run_folder(frames: int, out: Path) -> Path:
    """The trial 498_125 repeated to ``frames`` frames on a continuous clock, as CSV files."""
    from pi_algorithms.ingest.csv_reader import read_table
    from pi_algorithms.outputs.float_text import format_block

    out.mkdir(parents=True, exist_ok=True)
    for name in TABLES:
        table = read_table(SAMPLE / "498_125" / f"{name}.csv")
        time_ = table.time
        reps = -(-frames // len(time_))
        span = time_[-1] - time_[0] + float(np.median(np.diff(time_)))
        values = np.tile(table.values, (reps, 1))[:frames]
        values[:, table.index("time")] = (time_[None, :] + span * np.arange(reps)[:, None]).ravel()[
            :frames
        ]
        with open(out / f"{name}.csv", "wb") as handle:
            handle.write((",".join(table.columns) + "\n").encode())
            for start in range(0, frames, 4096):
                handle.write(format_block(values[start : start + 4096]))
    return out


def baseline_tree(revision: str, into: Path) -> Path | None:
    """The repository at ``revision`` (``git archive``), None if git cannot give it."""
    archive = subprocess.run(["git", "-C", str(REPO), "archive", revision], capture_output=True)
    if archive.returncode != 0:
        return None
    into.mkdir(parents=True)
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive.stdout, check=True)
    return into


#: runs ``pi_algorithms.cli`` and writes its peak resident memory (VmHWM of its own address space,
#: kB) to the file ``PIBENCH_PEAK_FILE`` at exit: the child's ``ru_maxrss`` would include the peak
#: of this (large) process, which a child started by vfork() inherits at its exec
RUN_CLI = """
import atexit, os, runpy
def peak():
    with open("/proc/self/status") as status, open(os.environ["PIBENCH_PEAK_FILE"], "w") as out:
        out.write(next(line for line in status if line.startswith("VmHWM:")).split()[1])
atexit.register(peak)
runpy.run_module("pi_algorithms.cli", run_name="__main__", alter_sys=True)
"""


def compile_bytecode(*trees: Path) -> None:
    """Byte-compile the packages of ``trees``, as ``pip install`` does: a command then loads them
    instead of compiling its modules on every start (PYTHONDONTWRITEBYTECODE may be set here).
    """
    for tree in trees:
        subprocess.run([sys.executable, "-m", "compileall", "-q", str(tree / "pi_algorithms")],
                       check=True)


def timed(argv: list[str], pythonpath: Path | None = None) -> dict:
    """Run ``pibench ARGV`` (``RUN_CLI``): wall s, CPU s (user + sys) and peak RSS (MiB)."""
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    with tempfile.TemporaryFile() as stderr, tempfile.NamedTemporaryFile() as peak:
        env["PIBENCH_PEAK_FILE"] = peak.name
        start = time.perf_counter()
        proc = subprocess.Popen(  # stderr to a file: a long progress bar would fill a pipe
            [sys.executable, "-c", RUN_CLI, *argv],
            env=env,
            cwd=pythonpath or REPO,
            stdout=subprocess.DEVNULL,
            stderr=stderr,
        )
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        if os.waitstatus_to_exitcode(status) != 0:
            stderr.seek(0)
            raise SystemExit(f"{' '.join(argv)} failed:\n{stderr.read().decode()[-2000:]}")
        rss = int(Path(peak.name).read_text()) / 1024
    return {"wall": wall, "cpu": usage.ru_utime + usage.ru_stime, "rss": rss}


def best(argv: list[str], repeat: int, pythonpath: Path | None = None) -> dict:
    runs = [timed(argv, pythonpath) for _ in range(repeat)]
    return {key: min(r[key] for r in runs) for key in runs[0]}


#: reads a run as ``pibench compute`` does (``open_run`` with a store folder, then ``frames`` of
#: every chunk) and prints the CPU seconds, polars' import included (the reader imports it)
READ_PATH = """
import sys, tempfile, time
from pathlib import Path
from pi_algorithms.ingest.run import find_run_files, open_run
from pi_algorithms.pipeline import CHUNK_FRAMES, load_robot
robot, files = load_robot(sys.argv[1]), find_run_files(sys.argv[2])
start = time.process_time()
with tempfile.TemporaryDirectory() as store:
    source = open_run(files, robot, store_dir=Path(store))
    for span in source.spans(CHUNK_FRAMES):
        source.frames(*span)
print(time.process_time() - start)
"""


def read_path(run_dir: Path, tree: Path) -> float:
    """CPU s of ``READ_PATH`` on ``run_dir`` with the ``pi_algorithms`` of ``tree``."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    done = subprocess.run([sys.executable, "-c", READ_PATH, str(ROBOT), str(run_dir)], env=env,
                          cwd=tree, capture_output=True, text=True, check=True)
    return float(done.stdout.split()[-1])


def core_only(run_dir: Path) -> tuple[float, int]:
    """CPU s of reading + dynamics + metrics + aggregates in this process, and the frames."""
    from pi_algorithms.pipeline import compute_run

    start = time.process_time()
    result = compute_run(ROBOT, run_dir)
    return time.process_time() - start, result.run.n_frames


def previous_formatter(revision: str, work: Path):
    """``format_block`` of ``outputs/float_text.py`` at ``revision`` (None if it has none)."""
    shown = subprocess.run(
        ["git", "-C", str(REPO), "show", f"{revision}:pi_algorithms/outputs/float_text.py"],
        capture_output=True,
    )
    if shown.returncode != 0:
        return None
    source = work / f"float_text_{revision}.py"
    source.write_bytes(shown.stdout)
    spec = importlib.util.spec_from_file_location(f"float_text_{revision}", source)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.format_block


def write_blocks(path: Path, format_block, block: np.ndarray, rows: int) -> None:
    """The rows of ``block`` as text by ``format_block``, ``rows`` at a time, to ``path``."""
    with open(path, "wb") as handle:
        for start in range(0, len(block), rows):
            handle.write(format_block(block[start:start + rows]))


def table_writers(run_dir: Path, work: Path) -> list[str]:
    """metrics.csv (vectorised), metrics.parquet, the same fixed-point text by the formatter of
    ``FIXED_POINT_BASELINE``, the 15-digit text of ``WRITER_BASELINE`` and pandas' to_csv on the
    same table, each CPU time on one core.
    """
    import pandas as pd

    from pi_algorithms.outputs import write_metrics_csv, write_metrics_parquet
    from pi_algorithms.outputs.metrics_table import BLOCK_VALUES
    from pi_algorithms.pipeline import compute_run

    table = compute_run(ROBOT, run_dir).table
    values = len(table) * len(table["time"])
    writers = [
        ("metrics.csv (9 decimals)", lambda p: write_metrics_csv(p, table)),
        ("metrics.parquet (pyarrow)", lambda p: write_metrics_parquet(p, table)),
    ]
    block = np.column_stack(list(table.values()))
    rows = BLOCK_VALUES // block.shape[1]
    for revision, label in ((FIXED_POINT_BASELINE, "9 decimals"), (WRITER_BASELINE, "15 digits")):
        previous = previous_formatter(revision, work)
        if previous is not None:
            writers.append((f"baseline {revision} ({label})",
                            lambda path, previous=previous: write_blocks(path, previous, block,
                                                                         rows)))
    writers.append(("baseline: DataFrame.to_csv",
                    lambda p: pd.DataFrame(table).to_csv(p, index=False, na_rep="nan")))
    lines = []
    for label, write in writers:
        path = work / "table.out"
        start, wall = time.process_time(), time.perf_counter()
        write(path)
        cpu, wall = time.process_time() - start, time.perf_counter() - wall
        lines.append(
            f"  {label:32s} {values / cpu / 1e6:7.2f} M values/s CPU ({cpu:.2f} s CPU, "
            f"{wall:.2f} s wall, {path.stat().st_size / 2**20:.0f} MiB; {load()})"
        )
    return lines


def scale_figures(result: dict, frames: int) -> str:
    """Wall and CPU time, CPU per frame and peak RSS of one ``timed`` run of ``frames`` frames."""
    return (f"{result['wall']:7.2f} s wall, {result['cpu']:7.2f} s CPU "
            f"({1e6 * result['cpu'] / frames:.1f} µs/frame CPU), peak RSS {result['rss']:.0f} MiB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100_000)
    parser.add_argument(
        "--sizes", default="", help="comma-separated frame counts for the scaling lines"
    )
    parser.add_argument(
        "--repeat", type=int, default=3, help="runs of the short commands (best kept)"
    )
    parser.add_argument("--baseline", default=BASELINE, help="git revision of the baseline")
    parser.add_argument("--no-baseline", action="store_true")
    parser.add_argument("--short-only", action="store_true",
                        help="only the one-trial, list-pis and --help lines")
    parser.add_argument("--baseline-max-frames", type=int, default=300_000,
                        help="largest --sizes run also measured for the baseline")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="pibench_e2e_"))
    try:
        base = None if args.no_baseline else baseline_tree(args.baseline, work / "baseline")
        compile_bytecode(REPO, *([base] if base else []))
        trial = SAMPLE / "477_104"
        print(
            f"pibench compute, one core, {os.cpu_count()} CPUs on the machine; baseline "
            f"{args.baseline if base else 'skipped'}"
        )
        for label, argv in (
            ("pibench --help", ["--help"]),
            ("pibench list-pis", ["list-pis"]),
            (
                "compute, one trial (774 frames)",
                ["compute", "--robot", str(ROBOT), str(trial), str(work / "trial")],
            ),
        ):
            now = best(argv, args.repeat)
            line = f"  {label:32s} {now['wall']:6.2f} s wall, {now['cpu']:5.2f} s CPU"
            if base:
                then = best(argv, args.repeat, base)
                line += f"  | baseline {then['wall']:6.2f} s wall, {then['cpu']:5.2f} s CPU"
            print(f"{line} ({load()})", flush=True)
        if args.short_only:
            return

        run_dir = tiled_run_folder(args.frames, work / f"run{args.frames}")
        argv = ["compute", "--robot", str(ROBOT), str(run_dir), str(work / "out")]
        now = timed(argv)
        n = args.frames
        print(
            f"  compute, {n} frames, every output {n / now['wall']:9,.0f} frames/s wall "
            f"({now['wall']:.2f} s; {n / now['cpu']:,.0f} frames/s CPU; peak RSS {now['rss']:.0f} "
            "MiB; "
            f"{load()})",
            flush=True,
        )
        read_base = None if args.no_baseline else baseline_tree(READ_BASELINE, work / "read_base")
        now_read = n / read_path(run_dir, REPO)
        line = f"  read path (open_run + frames)   {now_read:9,.0f} frames/s CPU"
        if read_base:
            then = read_path(run_dir, read_base)
            line += f"  | baseline {READ_BASELINE} {n / then:9,.0f} frames/s CPU"
        print(f"{line} ({load()})", flush=True)
        cpu, _ = core_only(run_dir)
        print(
            f"  core only (read+dynamics+metrics+aggregates) {n / cpu:9,.0f} frames/s CPU "
            f"({cpu:.2f} s; target of the whole command: 25,000 frames/s wall; {load()})",
            flush=True,
        )
        if base:
            then = timed(argv, base)
            print(
                f"  baseline compute, {n} frames    {n / then['wall']:9,.0f} frames/s wall "
                f"({then['wall']:.2f} s; {n / then['cpu']:,.0f} frames/s CPU; peak RSS "
                f"{then['rss']:.0f} MiB; {load()})",
                flush=True,
            )
        for line in table_writers(run_dir, work):
            print(line, flush=True)
        shutil.rmtree(run_dir)

        for size in [int(s) for s in args.sizes.split(",") if s]:
            run_dir = tiled_run_folder(size, work / f"run{size}")
            result = timed(
                ["compute", "--robot", str(ROBOT), str(run_dir), str(work / f"out{size}")]
            )
            line = f"  scale: {size:>9,} frames  {scale_figures(result, size)}"
            if base and size <= args.baseline_max_frames:
                then = timed(
                    ["compute", "--robot", str(ROBOT), str(run_dir), str(work / f"out{size}")],
                    base,
                )
                line += f"  | baseline {scale_figures(then, size)}"
            print(f"{line} ({load()})", flush=True)
            shutil.rmtree(run_dir)
            shutil.rmtree(work / f"out{size}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()

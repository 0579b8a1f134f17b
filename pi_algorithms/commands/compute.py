"""``pibench compute --robot ROBOT_YAML RUN_DIR OUT_DIR``: all balance PIs of one run."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from pi_algorithms.commands._errors import report_input_errors
from pi_algorithms.errors import InputError

HELP = "compute every balance PI of one run folder: <pi>.yaml files and metrics.csv in OUT_DIR"
#: --format -> per-frame table file name (pipeline.TABLE_FORMATS; kept here so --help imports
#: nothing)
TABLE_FILES = {"csv": "metrics.csv", "parquet": "metrics.parquet"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``pibench compute``: robot.yaml, run folder, output folder, phases, format."""
    parser.add_argument("--robot", required=True, type=Path, help="robot.yaml (names the URDF)")
    parser.add_argument("run_dir", type=Path,
                        help="run folder: pos/vel/acc.csv [trq, ftl, ftr, chair*, condition.yaml]")
    parser.add_argument("out_dir", type=Path, help="output folder (created)")
    parser.add_argument("--mode", choices=("physical", "reference"), default="physical",
                        help="physical (default): ZMP at sole height, contact-aware BoS; "
                             "reference: as the original EUROBENCH tool (plane z = 0)")
    parser.add_argument(
        "--phase",
        dest="phases",
        action="append",
        default=[],
        metavar="NAME=T0:T1",
        help="also aggregate over this time interval (s), e.g. --phase before=0:9.6; repeatable",
    )
    parser.add_argument(
        "--crop-to-common",
        action="store_true",
        help="cut the clock to the time span every input file covers instead of refusing "
        "a file shorter than pos.csv (the PI notes say what was cut)",
    )
    parser.add_argument("--format", choices=tuple(TABLE_FILES), default="csv", dest="table_format",
                        help="per-frame table: metrics.csv (default; 9 decimals, within 6.2e-10) "
                             "or metrics.parquet (float64, lossless)")
    parser.add_argument(
        "--no-plot",
        action="store_true",
        help="do not draw OUT_DIR/balance.png (trajectories over the BoS, distances)",
    )


def parse_phases(items: list[str]) -> dict[str, tuple[float, float]]:
    """``NAME=T0:T1`` strings -> {name: (t0, t1)}; ``InputError`` (key ``--phase``) otherwise."""
    phases = {}
    for item in items:
        name, _, interval = item.partition("=")
        t0, _, t1 = interval.partition(":")
        try:
            phases[name.strip()] = (float(t0), float(t1))
        except ValueError:
            raise InputError(
                f"expected NAME=T0:T1 (seconds), got {item!r}", key="--phase"
            ) from None
    return phases


def main(args: argparse.Namespace) -> int:
    """Compute every PI of one run folder into the output folder; input errors exit 2 with the file,
    row and column.
    """
    def work() -> int:
        from pi_algorithms.outputs import open_table_writer
        from pi_algorithms.pipeline import compute_run_streamed, write_run_outputs

        start = time.perf_counter()
        result = compute_run_streamed(
            args.robot, args.run_dir, lambda: open_table_writer(args.out_dir, args.table_format),
            mode=args.mode, phases=parse_phases(args.phases), progress=True,
            crop_to_common=args.crop_to_common or None)
        paths = write_run_outputs(result, args.out_dir, metrics_csv=False)
        picture = ""
        if not args.no_plot:
            from pi_algorithms.outputs.run_plot import plot_run

            picture = f", {plot_run(result, Path(args.out_dir) / 'balance.png').name}"
        print(
            f"{result.n_frames} frames, {len(paths)} PI files + "
            f"{TABLE_FILES[args.table_format]}"
            f"{picture} in "
            f"{args.out_dir} ({time.perf_counter() - start:.2f} s, mode {args.mode})",
            file=sys.stderr,
        )
        return 0

    return report_input_errors(work)

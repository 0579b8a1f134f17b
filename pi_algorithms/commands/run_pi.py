"""``run_pi PI_NAME <input files...> OUT_DIR``: the EUROBENCH call form of one PI program."""

from __future__ import annotations

import argparse
from pathlib import Path

from pi_algorithms.commands._errors import report_input_errors

HELP = "run one PI program EUROBENCH-style: inputs recognised by file name, output folder last"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``run_pi``: the PI program, its input files, the output folder."""
    parser.add_argument("pi_name", help="PI program (see 'pibench list-pis')")
    parser.add_argument(
        "files",
        nargs="+",
        type=Path,
        help="input files (pos/vel/acc/trq/ftl/ftr.csv, chair*.csv, reference*.csv, "
        "condition.yaml, robot.yaml, *.urdf) followed by the output folder",
    )


def main(args: argparse.Namespace) -> int:
    """Run one PI program on files named by their EUROBENCH roles; input errors exit 2."""
    def work() -> int:
        from pi_algorithms.errors import InputError
        from pi_algorithms.registry import check_inputs, classify_inputs, get_program

        if len(args.files) < 2:
            raise InputError("give the input files and then the output folder", key="OUT_DIR")
        *files, out_dir = args.files
        program = get_program(args.pi_name)
        inputs = classify_inputs(files)
        check_inputs(program, inputs)
        program.run(inputs, Path(out_dir))
        return 0

    return report_input_errors(work)

"""``pibench list-pis``: the PI programs ``run_pi`` offers, with their inputs and outputs."""

from __future__ import annotations

import argparse

HELP = "list the PI programs (name, inputs, outputs)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``pibench list-pis``."""
    parser.add_argument("--names", action="store_true", help="print the names only")


def main(args: argparse.Namespace) -> int:
    """Print the PI programs with their inputs and outputs (or their names only)."""
    from pi_algorithms.registry import program_catalog

    for program in program_catalog():
        if args.names:
            print(program.name)
            continue
        print(f"{program.name}: {program.description}")
        print(f"    required: {' '.join(program.required_inputs)}")
        print(f"    optional: {' '.join(program.optional_inputs)}")
        print(f"    outputs:  {' '.join(program.outputs)}")
    return 0

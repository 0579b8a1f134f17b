"""The ``pibench`` command line: one dispatcher, each sub-command in its own module.

Sub-command modules are imported lazily so that ``pibench compute`` does not pay for
MuJoCo or FastAPI. Each module listed in ``COMMANDS`` exposes

- ``HELP``: a one-line description,
- ``add_arguments(parser: argparse.ArgumentParser) -> None``,
- ``main(args: argparse.Namespace) -> int``: the exit code.

A sub-command of an optional part (``COMMAND_EXTRAS``) whose extra is not installed, or a
setting that selects one (the Celery backend, the docker runner), ends with exit code 2 and the
``pip install 'pibench[<extra>]'`` line to run (``pi_algorithms.extras``).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from pi_algorithms.extras import MissingExtra, require_extra

#: sub-command name -> module implementing it
COMMANDS: dict[str, str] = {
    "compute": "pi_algorithms.commands.compute",
    "run_pi": "pi_algorithms.commands.run_pi",
    "list-pis": "pi_algorithms.commands.list_pis",
    "protocol": "pi_algorithms.commands.protocol",
    "generate": "simulation.command",
    "serve": "app.commands.serve",
    "worker": "app.commands.worker",
    "admin": "app.commands.admin",
}

#: sub-command -> the extra its module needs
COMMAND_EXTRAS: dict[str, str] = {"generate": "sim", "serve": "service", "worker": "service",
                                  "admin": "service"}
MISSING_EXTRA_EXIT = 2


def _load(name: str):
    if name in COMMAND_EXTRAS:
        require_extra(COMMAND_EXTRAS[name], f"pibench {name}")
    return importlib.import_module(COMMANDS[name])


def build_parser(selected: str | None = None) -> argparse.ArgumentParser:
    """Build the parser; with ``selected`` given, only that sub-command's module is imported."""
    parser = argparse.ArgumentParser(prog="pibench", description="Humanoid benchmarking PIs.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        if selected is not None and name != selected:
            sub.add_parser(name, help=f"see 'pibench {name} --help'", add_help=False)
            continue
        module = _load(name)
        sub_parser = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(sub_parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    """``pibench``: run the sub-command (its module imported only when chosen); the exit code."""
    try:
        return _run(list(sys.argv[1:] if argv is None else argv))
    except MissingExtra as exc:
        print(f"error: {exc}", file=sys.stderr)
        return MISSING_EXTRA_EXIT


def _run(argv: list[str]) -> int:
    # Import only the chosen sub-command's module; with none chosen, list them all cheaply.
    selected = argv[0] if argv and argv[0] in COMMANDS else ""
    parser = build_parser(selected)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    return int(_load(args.command).main(args) or 0)


def run_pi_main() -> int:
    """Entry point of the EUROBENCH-style ``run_pi PI_NAME <inputs...> <out_dir>`` program."""
    return main(["run_pi", *sys.argv[1:]])


if __name__ == "__main__":
    sys.exit(main())

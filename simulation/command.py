"""``pibench generate SCENARIO ...``: MuJoCo reference datasets in the unified format.

Each scenario module (imported only when chosen) exposes ``HELP``, ``add_arguments(parser)`` and
``run(args) -> int`` and writes an experiment folder: the robot files, one folder per run
(pos/vel/acc/trq/ftl/ftr CSV, condition.yaml, ground_truth.csv, ...) and a summary.
"""

from __future__ import annotations

import argparse
import importlib

from simulation.parallel import single_threaded_libraries

# before a scenario module loads numpy: forked workers inherit BLAS/OpenMP thread pools as loaded
single_threaded_libraries()

HELP = "generate MuJoCo reference datasets (sit-to-stand, push-recovery, heavy-interaction, all)"

#: scenario name -> module exposing HELP (its description), add_arguments(parser) and
#: run(args) -> int
SCENARIOS: dict[str, str] = {
    "sit-to-stand": "simulation.scenarios.sit_to_stand",
    "push-recovery": "simulation.scenarios.push_recovery",
    "heavy-interaction": "simulation.scenarios.heavy_interaction",
    "all": "simulation.scenarios.all",
}


class _LazyScenarioAction(argparse.Action):
    """Parse the rest of the command line with the chosen scenario's own parser."""

    def __call__(self, parser, namespace, values, option_string=None):
        if not values or values[0] not in SCENARIOS:
            parser.error(f"choose a scenario: {', '.join(SCENARIOS)}")
        name, rest = values[0], values[1:]
        module = importlib.import_module(SCENARIOS[name])
        sub = argparse.ArgumentParser(prog=f"{parser.prog} {name}", description=module.HELP)
        module.add_arguments(sub)
        sub.parse_args(rest, namespace)
        namespace.scenario_module = module


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``pibench generate``: the scenario, then that scenario's own options."""
    parser.add_argument("scenario", nargs=argparse.REMAINDER, action=_LazyScenarioAction,
                        metavar="SCENARIO ...",
                        help=f"one of {', '.join(SCENARIOS)}, then its options "
                             "(pibench generate SCENARIO --help)")


def main(args: argparse.Namespace) -> int:
    """Run the chosen scenario's ``run``; its exit code."""
    return int(args.scenario_module.run(args) or 0)

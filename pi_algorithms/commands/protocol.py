"""``pibench protocol PROTOCOL_ID EXPERIMENT_DIR OUT_DIR``: a whole experiment under one protocol.

Every PI program of the protocol runs on every run folder (a folder with ``condition.yaml``);
then the inter-run aggregates per condition, the score, EUROBENCH YAML, summary.csv/json and a PNG
plot are written to OUT_DIR (layout: ``pi_algorithms.protocol.report``).
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from pi_algorithms.commands._errors import report_input_errors

HELP = (
    "compute every PI of an experiment (runs x conditions), the inter-run aggregates and the score"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``pibench protocol``: protocol, experiment folder, robot, output folder, jobs,
    quota.
    """
    parser.add_argument(
        "protocol", help="protocol id (protocols/<id>.yaml) or a protocol YAML path"
    )
    parser.add_argument("experiment_dir", type=Path, help="robot.yaml + URDF + one folder per run")
    parser.add_argument("out_dir", type=Path, help="output folder")
    parser.add_argument(
        "--jobs", "-j", type=int, default=1, help="runs computed in parallel (processes)"
    )
    parser.add_argument(
        "--min-successes",
        default=None,
        metavar="K|all",
        help="override the protocol's quota of successful runs per level: an integer, "
        "or 'all' (every run of a level; the default unless the protocol file "
        "sets min_successes)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def main(args: argparse.Namespace) -> int:
    """Compute a whole experiment (runs x conditions), the inter-run aggregates and the score."""
    def work() -> int:
        from tqdm import tqdm

        from pi_algorithms.errors import InputError
        from pi_algorithms.protocol import load_protocol, summarize_experiment
        from pi_algorithms.protocol.report import write_report
        from pi_algorithms.protocol.runner import compute_runs, find_runs
        from pi_algorithms.protocol.schema import parse_min_successes

        protocol = load_protocol(args.protocol)
        if args.min_successes is not None:
            text = args.min_successes.strip()
            quota = parse_min_successes(int(text) if text.lstrip("-").isdigit() else text,
                                        lambda message: InputError(message, key="--min-successes"))
            protocol = replace(protocol, scoring=replace(protocol.scoring, min_successes=quota))
        runs = find_runs(args.experiment_dir, protocol)
        with tqdm(total=len(runs), desc=protocol.id, unit="run", disable=args.no_progress) as bar:
            runs = compute_runs(
                protocol, runs, args.out_dir, jobs=args.jobs, progress=lambda run: bar.update()
            )
        summary = summarize_experiment(protocol, [(r.condition, r.pis) for r in runs])
        write_report(summary, protocol, args.out_dir, {r.name: r.errors for r in runs if r.errors})
        for run in runs:
            for error in run.errors:
                print(f"warning: {run.name}: {error}")
        score = summary["score"]
        groups = "".join(f"\n  {g['group']}: {g['value']}" for g in score["groups"])
        print(f"{protocol.id}: {len(runs)} runs, {len(summary['conditions'])} conditions, "
              f"score {score['value']} {score['unit']} ({score_interval(summary)}){groups}\n"
              f"results in {Path(args.out_dir)}")
        return 0

    return report_input_errors(work)


def score_interval(summary: dict) -> str:
    """The score's bootstrap interval as text: "95 % interval [100, 110], 3 runs per level" or
    "n=1: no interval" (``summarize_experiment``'s ``score.statistics``).
    """
    stats, method = summary["score"]["statistics"], summary["statistics"]
    if stats["ci"] is None:
        return f"n={stats['n']}: no interval"
    low, high = ("no level" if b is None else f"{b:g}" for b in stats["ci"])
    return (f"{method['confidence']:.0%} interval [{low}, {high}], {method['method']}, "
            f">= {stats['n']} runs per level")

"""Experiment runner: every PI program of a protocol on every run of an experiment folder.

An experiment folder holds ``robot.yaml`` (+ its URDF) and one folder per run, found at any depth
as the folders containing a ``condition.yaml`` (e.g. ``<controller>/<run>/`` as the generator
writes them). The nearest ``robot.yaml`` from the run folder up to the experiment folder is used.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from pi_algorithms.errors import InputError
from pi_algorithms.ingest import find_run_files
from pi_algorithms.ingest.run import read_condition
from pi_algorithms.protocol.schema import Protocol
from pi_algorithms.registry import check_inputs, get_program


@dataclass
class ExperimentRun:
    """One run: its name (path relative to the experiment), condition and input files by role."""

    name: str
    condition: dict
    inputs: dict[str, Path]
    pis: dict[str, dict] = field(default_factory=dict)
    errors: list[str] = field(default_factory=list)


def find_runs(experiment_dir: str | Path, protocol: Protocol | None = None) -> list[ExperimentRun]:
    """The runs of an experiment folder, sorted by name; InputError when there are none.

    With ``protocol``, runs whose condition.yaml names another ``protocol`` (not its id or one of
    its aliases) are left out.
    """
    root = Path(experiment_dir)
    if not root.is_dir():
        raise InputError("experiment folder not found", file=root)
    runs = []
    for condition_file in sorted(root.rglob("condition.yaml")):
        folder = condition_file.parent
        between = [folder, *folder.relative_to(root).parents]  # the run folder up to the experiment
        robot = next(
            (root / d / "robot.yaml" for d in between if (root / d / "robot.yaml").is_file()), None
        )
        if robot is None:
            raise InputError(
                "no robot.yaml in the run folder or above it in the experiment", file=folder
            )
        condition = read_condition(condition_file)
        if protocol is not None and condition.get("protocol", protocol.id) not in protocol.names():
            continue
        inputs = find_run_files(folder)
        inputs["robot"] = robot
        runs.append(ExperimentRun(folder.relative_to(root).as_posix(), condition, inputs))
    if not runs:
        raise InputError(
            "no run folder (a folder with condition.yaml)"
            + (f" for protocol {protocol.id}" if protocol else "")
            + " in the experiment",
            file=root,
        )
    return runs


def compute_run_pis(protocol: Protocol, run: ExperimentRun, out_dir: str | Path) -> ExperimentRun:
    """Run each ``pi_algo`` program of ``protocol`` on ``run``, writing ``out_dir/<run>/<pi>.yaml``;
    the protocol's PIs among the values the programs wrote go to ``run.pis``. A program whose
    required inputs are missing, or that raises InputError, is recorded in ``run.errors`` and the
    others go on.
    """
    run_out = Path(out_dir) / run.name
    written: dict[str, dict] = {}
    for algo in protocol.pi_algo:
        program = get_program(algo.name)
        try:
            check_inputs(program, run.inputs)
            written.update(program.run(run.inputs, run_out))
        except InputError as exc:
            run.errors.append(f"{algo.name}: {exc}")
    run.pis = {spec.name: written[spec.name] for spec in protocol.pis if spec.name in written}
    return run


def compute_runs(protocol: Protocol, runs: list[ExperimentRun], out_dir: str | Path, jobs: int = 1,
                 progress: Callable[[ExperimentRun], None] | None = None) -> list[ExperimentRun]:
    """:func:`compute_run_pis` for every run, in ``jobs`` processes; ``progress`` is called as each
    run finishes. Returns the runs in their order, the same values whatever ``jobs``.

    With ``jobs`` > 1 this process imports what the PI programs use (``pi_algorithms.preload``)
    before it starts the workers, which inherit it where processes are forked (Linux) instead of
    each importing it again.
    """
    if jobs <= 1:
        done = []
        for run in runs:
            done.append(compute_run_pis(protocol, run, out_dir))
            if progress:
                progress(run)
        return done
    import pi_algorithms.preload  # noqa: F401  (see above)

    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(compute_run_pis, protocol, run, out_dir) for run in runs]
        for future in as_completed(futures):
            if progress:
                progress(future.result())
        return [f.result() for f in futures]

"""Experiment summaries (inter-run aggregates + protocol score) and protocol leaderboards."""

from __future__ import annotations

from collections import Counter
from typing import Any

from sqlalchemy import ColumnElement, select, true
from sqlalchemy.orm import Session

from app.db.models import Experiment, JobStatus, Robot, Run
from app.services.experiments import get_experiment
from app.services.protocols import get_protocol, parsed_protocol
from app.services.results import merged_results
from app.services.runs import run_status
from pi_algorithms.errors import InputError
from pi_algorithms.protocol import Protocol, summarize_experiment
from pi_algorithms.protocol.ranking import rank_scores
from pi_algorithms.protocol.statistics import METHOD as STATISTICS


def _finished_runs(session: Session, experiment_id: int, protocol: Protocol
                   ) -> tuple[list[tuple[dict, dict]], dict, list[dict]]:
    """``(condition, pis)`` of the experiment's succeeded runs, counts of runs by status, and the
    runs skipped because their stored condition does not fit the protocol (``{run_id, reason}``:
    one bad stored value never makes a summary or a leaderboard fail). Retracted runs are
    neither used nor counted.
    """
    runs = list(session.scalars(select(Run).where(Run.experiment_id == experiment_id,
                                                  Run.retracted_at.is_(None)).order_by(Run.id)))
    statuses = [run_status(run.jobs) for run in runs]
    counts = dict(Counter(statuses))
    finished, skipped = [], []
    for run, status in zip(runs, statuses, strict=True):
        problem = _condition_problem(protocol, run.condition)
        if problem:
            skipped.append({"run_id": run.id, "reason": problem})
        elif status == JobStatus.SUCCEEDED:
            finished.append(run)
    pis = merged_results(session, finished)
    return [(run.condition, pis[run.id]) for run in finished], counts, skipped


def _condition_problem(protocol: Protocol, condition) -> str | None:
    """Why a stored condition cannot be summarised, or None."""
    if not isinstance(condition, dict):
        return "the condition is not a mapping"
    missing = [
        n for n in (protocol.scoring.variable, *protocol.scoring.group_by) if n not in condition
    ]
    if missing:
        return f"the condition lacks {missing[0]!r}"
    try:
        protocol.check_condition(condition)
    except InputError as exc:
        return f"condition {exc.key}: {exc.message}"
    return None


def experiment_summary(session: Session, experiment_id: int) -> dict[str, Any]:
    """``summarize_experiment`` over the runs whose jobs all succeeded; others are counted, runs
    with a condition that does not fit the protocol are listed in ``skipped``.
    """
    experiment = get_experiment(session, experiment_id)
    protocol = parsed_protocol(get_protocol(session, experiment.protocol_id))
    runs, counts, skipped = _finished_runs(session, experiment_id, protocol)
    summary = summarize_experiment(protocol, runs)
    return {
        "experiment_id": experiment.id,
        "robot_id": experiment.robot_id,
        "runs": counts,
        "complete": set(counts) <= {JobStatus.SUCCEEDED} and not skipped,
        "skipped": skipped,
        **summary,
    }


def leaderboard(session: Session, protocol_id: str,
                visible: ColumnElement[bool] = true()) -> dict[str, Any]:
    """Robots ranked by their best experiment's score, with its bootstrap statistics and the PI
    aggregates of that level, over the experiments matching ``visible``
    (app.services.access.visible). Ranks follow ``pi_algorithms.protocol.ranking``: equal scores
    or overlapping intervals share a rank (``tie``); a robot without a score has rank None.
    """
    protocol_row = get_protocol(session, protocol_id)
    protocol = parsed_protocol(protocol_row)
    harder_lower = protocol.scoring.harder == "lower"
    best: dict[int, dict] = {}
    experiments = session.scalars(
        select(Experiment)
        .where(Experiment.protocol_id == protocol_id, visible)
        .order_by(Experiment.id)
    )
    for experiment in experiments:
        summary = experiment_summary(session, experiment.id)
        score = summary["score"]["value"]
        entry = {
            "robot_id": experiment.robot_id,
            "experiment_id": experiment.id,
            "score": score,
            "unit": summary["score"]["unit"],
            "statistics": summary["score"]["statistics"],
            "explained_by": next((c for c in summary["conditions"] if c["level"] == score), None),
        }
        current = best.get(experiment.robot_id)
        if current is None or _better(score, current["score"], harder_lower):
            best[experiment.robot_id] = entry
    names = dict(session.execute(select(Robot.id, Robot.name).where(Robot.id.in_(best))).all())
    entries = list(best.values())
    ranks = rank_scores([e["score"] for e in entries], [e["statistics"]["ci"] for e in entries],
                        protocol.scoring.harder)
    for entry, (rank, tie) in zip(entries, ranks, strict=True):
        entry.update(rank=rank, tie=tie, robot_name=names[entry["robot_id"]])
    ranked = sorted(entries, key=lambda e: (e["rank"] is None, e["rank"] or 0,
                                            _rank_key(e["score"], harder_lower), e["robot_id"]))
    return {"protocol_id": protocol_id, "difficulty": {"variable": protocol.scoring.variable,
                                                       "harder": protocol.scoring.harder},
            "statistics": STATISTICS, "entries": ranked}


def _better(score, other, harder_lower: bool) -> bool:
    return _rank_key(score, harder_lower) < _rank_key(other, harder_lower)


def _rank_key(score, harder_lower: bool) -> tuple:
    """Sort key: robots with a score first, the hardest level first."""
    if score is None:
        return (1, 0.0)
    return (0, score if harder_lower else -score)

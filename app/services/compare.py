"""Runs side by side: per-frame series on a common time base aligned at an event, each run's base
of support, and their scalar PIs with the differences to a reference run.

Alignment: each run's clock is shifted so that its event is at t = 0 (``ALIGN_EVENTS``): seat-off
(PI ``sts_seat_off_time``), motion start (``sts_motion_start``), the push (the condition's
``push_time``, else the first frame, as the push-recovery PI program takes it) or the first frame.
``auto`` takes, per run, seat-off when it has one, else the push when its condition gives
``push_time``, else the first frame.

Common time base: one grid ``k * time_step`` (s, integer k, so t = 0 is a grid point) spanning
every run's aligned clock with at most ``points`` points and no step finer than the finest frame
period; each run's columns are linearly interpolated onto it (NaN where the run has no frame, or
next to an undefined frame). The trajectories (x, y) are the same samples; the base of support
is each run's own polygon(s) in its world frame (``app.services.overlay``), not shifted.
"""

from __future__ import annotations

import math
from numbers import Real
from typing import Any

import numpy as np
from sqlalchemy.orm import Session

from app.core.errors import Invalid, NotFound
from app.db.models import Experiment, Robot
from app.services import protocols, results, runs
from app.services.access import Principal, readable_run
from app.services.overlay import base_of_support
from app.storage.filestore import FileStore
from pi_algorithms.outputs.metrics_table import read_metrics_csv

MAX_RUNS = 12
DEFAULT_POINTS = 600
MAX_POINTS = 5000
#: alignment events: name -> what it is (docs, the page's select)
ALIGN_EVENTS = {
    "auto": "seat-off, else the push, else the first frame (per run)",
    "seat_off": "seat-off (PI sts_seat_off_time)",
    "motion_start": "start of the sit-to-stand motion (PI sts_motion_start)",
    "push": "start of the push (condition push_time, else the first frame)",
    "start": "first frame of the run",
}
#: metrics.csv columns the comparison returns, with their units (world frame, z up)
SERIES_UNITS = {
    "com_x": "m",
    "com_y": "m",
    "com_z": "m",
    "com_vx": "m/s",
    "com_vy": "m/s",
    "com_vz": "m/s",
    "zmp_x": "m",
    "zmp_y": "m",
    "cop_x": "m",
    "cop_y": "m",
    "d_bos_zmp": "m",
    "d_bos_cop": "m",
    "d_bos_cp": "m",
    "d_bos_fpe": "m",
    "am_x": "1/s",
    "am_y": "1/s",
    "am_z": "1/s",
}
#: decimals of the returned series (1 µm, 1 µ(1/s)): what a plot can show
DECIMALS = 6
PI_SETS = ("protocol", "all")


def parse_run_ids(text: str) -> list[int]:
    """``"1,5,9"`` -> ``[1, 5, 9]``; 422 naming the bad item, a repeated id or a count out of
    range (2 to ``MAX_RUNS``).
    """
    items = [item.strip() for item in text.split(",") if item.strip()]
    ids = []
    for item in items:
        if not item.isdigit() or len(item) > 18:
            raise Invalid(
                f"runs: {item!r} is not a run id (give ids separated by commas, e.g. runs=1,5,9)",
                key="runs",
                field="runs",
            )
        ids.append(int(item))
    repeated = sorted({i for i in ids if ids.count(i) > 1})
    if repeated:
        raise Invalid(f"runs: run {repeated[0]} is listed twice", key="runs", field="runs")
    if not 2 <= len(ids) <= MAX_RUNS:
        raise Invalid(
            f"runs: compare 2 to {MAX_RUNS} runs, got {len(ids)}", key="runs", field="runs"
        )
    return ids


def _finite(value: Any) -> float | None:
    if isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value):
        return float(value)
    return None


def _scalar(pis: dict[str, dict], name: str) -> float | None:
    pi = pis.get(name) or {}
    return _finite(pi.get("value")) if pi.get("type") == "scalar" else None


#: events read from a scalar PI of the run: align name -> (PI name, what it is)
PI_EVENTS = {"seat_off": ("sts_seat_off_time", "seat-off time"),
             "motion_start": ("sts_motion_start", "motion start")}


def alignment_event(
    align: str, run_id: int, pis: dict[str, dict], condition: dict, first_frame: float
) -> dict:
    """``{"name", "time" (s, the run's clock), "source"}`` of the run's event; 422 when the run
    has no such event (naming the run and what is missing).
    """
    push = _finite(condition.get("push_time")) if isinstance(condition, dict) else None
    if align == "auto":
        seat_off = _scalar(pis, PI_EVENTS["seat_off"][0])
        align = "seat_off" if seat_off is not None else "push" if push is not None else "start"
    if align in PI_EVENTS:
        name, what = PI_EVENTS[align]
        time = _scalar(pis, name)
        if time is None:
            raise Invalid(f"run {run_id} has no {what} (PI {name}): align it by another event, "
                          f"e.g. align=auto", key="align", field="align", run_id=run_id)
        return {"name": align, "time": time, "source": f"PI {name}"}
    if align == "push" and push is not None:
        return {"name": align, "time": push, "source": "condition push_time"}
    return {
        "name": align,
        "time": first_frame,
        "source": "first frame" + (" (no push_time in the condition)" if align == "push" else ""),
    }


def time_grid(spans: list[tuple[float, float]], finest_step: float, points: int) -> np.ndarray:
    """``k * step`` (s) for the integers k covering every ``(start, end)`` span, at most ``points``
    values, ``step`` no finer than ``finest_step``: t = 0 is on the grid.
    """
    start, end = min(s for s, _ in spans), max(e for _, e in spans)
    step = max((end - start) / max(points - 2, 1), finest_step)
    first, last = math.floor(start / step), math.ceil(end / step)
    return np.arange(first, last + 1) * step


def resample(time: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """``values`` (N, C) sampled at ``time`` (N,) linearly interpolated at ``grid`` (M,) ->
    (M, C); NaN outside ``[time[0], time[-1]]`` and where a neighbour frame is NaN (an exact
    frame time takes that frame's value).
    """
    i = np.clip(np.searchsorted(time, grid, side="right") - 1, 0, len(time) - 2)
    span = time[i + 1] - time[i]
    w = np.where(span > 0, (grid - time[i]) / np.where(span > 0, span, 1.0), 0.0)[:, None]
    left, right = values[i], values[i + 1]
    out = np.where(w == 0, left, np.where(w == 1, right, (1 - w) * left + w * right))
    out[(grid < time[0]) | (grid > time[-1])] = np.nan
    return out


def _pi_names(items: list[dict], which: str) -> list[tuple[str, str]]:
    """``(name, protocol unit)`` of the table's rows: the PIs of the runs' protocols (in the order
    of the runs, each name once), plus, with ``all``, every other scalar PI of any run.
    """
    names: dict[str, str] = {}
    for item in items:
        for spec in item["protocol"].get("pis", []):
            names.setdefault(spec["name"], spec.get("unit", ""))
    if which == "all":
        for item in items:
            for name, pi in sorted(item["pis"].items()):
                if pi.get("type") == "scalar":
                    names.setdefault(name, "")
    return list(names.items())


def pi_table(items: list[dict], names: list[tuple[str, str]], reference: int) -> list[dict]:
    """One row per PI: ``values`` per run (scalar, None when not computed or not finite),
    ``differences`` to the reference run's value (same unit) and ``relative`` (%, of the
    reference's magnitude; None when it is 0 or either value is missing).
    """
    ref = next(i for i, item in enumerate(items) if item["run_id"] == reference)
    rows = []
    for name, unit in names:
        values = [_scalar(item["pis"], name) for item in items]
        base = values[ref]
        rows.append(
            {
                "name": name,
                "unit": next(
                    (
                        item["pis"][name].get("unit")
                        for item in items
                        if (item["pis"].get(name) or {}).get("unit")
                    ),
                    unit,
                )
                or unit,
                "values": values,
                "differences": [None if v is None or base is None else v - base for v in values],
                "relative": [
                    None if v is None or not base else 100.0 * (v - base) / abs(base)
                    for v in values
                ],
            }
        )
    return rows


def _run_item(session: Session, principal: Principal, run_id: int) -> dict:
    """What the comparison needs of one run, after the access check (404 when not readable)."""
    run = readable_run(session, principal, run_id)
    experiment = session.get_one(Experiment, run.experiment_id)
    robot = session.get_one(Robot, experiment.robot_id)
    protocol = protocols.get_protocol(session, experiment.protocol_id)
    try:
        metrics_key = results.metrics_file(session, run.id).storage_key
    except NotFound:  # no program has written it yet
        metrics_key = None
    return {
        "run_id": run.id,
        "experiment_id": experiment.id,
        "experiment_name": experiment.name,
        "protocol_id": experiment.protocol_id,
        "robot_id": robot.id,
        "robot_name": robot.name,
        "condition": run.condition,
        "status": runs.run_status(run.jobs),
        "retracted": run.retracted_at is not None,
        "pis": results.run_results(session, run.id)[0],
        "protocol": protocol.definition,
        "metrics_key": metrics_key,
        "robot_files": tuple(robot.file_keys()),
        "run_files": tuple(run.input_keys()),
    }


def compare_runs(
    session: Session,
    store: FileStore,
    principal: Principal,
    run_ids: list[int],
    align: str = "auto",
    reference: int | None = None,
    points: int = DEFAULT_POINTS,
    pis: str = "protocol",
) -> dict[str, Any]:
    """The comparison document of ``run_ids`` (see the module docstring and docs/service.md):
    ``time`` (s, the common aligned grid), per run its event, aligned ``series`` (None before
    its per-frame table exists) and ``bos``, and the PI table against ``reference`` (default: the
    first run). A run the principal may not read is a 404, as a missing one.
    """
    if align not in ALIGN_EVENTS:
        raise Invalid(
            f"align: {align!r} is not one of {', '.join(ALIGN_EVENTS)}", key="align", field="align"
        )
    if pis not in PI_SETS:
        raise Invalid(f"pis: {pis!r} is not one of {', '.join(PI_SETS)}", key="pis", field="pis")
    reference = run_ids[0] if reference is None else reference
    if reference not in run_ids:
        raise Invalid(
            f"reference: run {reference} is not one of the compared runs",
            key="reference",
            field="reference",
        )
    items = [_run_item(session, principal, run_id) for run_id in run_ids]
    frames = {}
    for item in items:
        if item["metrics_key"] is not None:
            frame = read_metrics_csv(store.path(item["metrics_key"]))
            time = frame["time"].to_numpy(dtype=float)
            item["event"] = alignment_event(
                align, item["run_id"], item["pis"], item["condition"], float(time[0])
            )
            frames[item["run_id"]] = (time - item["event"]["time"], frame)
        else:
            item["event"] = None
    grid = np.zeros(1)
    if frames:
        finest = min(float(np.min(np.diff(t))) if len(t) > 1 else 1.0 for t, _ in frames.values())
        grid = time_grid([(t[0], t[-1]) for t, _ in frames.values()], max(finest, 1e-6), points)
    out_runs = []
    for item in items:
        entry = {
            k: item[k]
            for k in (
                "run_id",
                "experiment_id",
                "experiment_name",
                "protocol_id",
                "robot_id",
                "robot_name",
                "condition",
                "status",
                "retracted",
                "event",
            )
        }
        if item["run_id"] in frames:
            time, frame = frames[item["run_id"]]
            names = [c for c in SERIES_UNITS if c in frame]
            values = resample(time, frame[names].to_numpy(dtype=float), grid).round(DECIMALS)
            entry.update(
                frames=len(time),
                time_range=[float(time[0]), float(time[-1])],
                series={
                    name: np.ascontiguousarray(column)
                    for name, column in zip(names, values.T, strict=True)
                },
                bos=list(
                    base_of_support(
                        store, item["metrics_key"], item["robot_files"], item["run_files"]
                    )
                ),
            )
        else:
            entry.update(
                frames=0,
                time_range=None,
                series=None,
                bos=[],
                note=f"run {item['run_id']} has no per-frame metrics table yet "
                f"(status {item['status']})",
            )
        out_runs.append(entry)
    return {
        "align": align,
        "reference_run_id": reference,
        "time": grid.round(9),
        "time_step": float(grid[1] - grid[0]) if len(grid) > 1 else None,
        "units": {"time": "s", **SERIES_UNITS},
        "runs": out_runs,
        "pis": pi_table(items, _pi_names(items, pis), reference),
    }

"""Read one recorded run (a folder in the unified format) onto the kinematic clock.

Files (see REFERENCE.md §1): ``pos.csv``, ``vel.csv``, ``acc.csv`` (required), ``trq.csv``,
``ftl.csv``, ``ftr.csv`` (optional), a chair force ``chair_z_pre.csv`` (``secs;nsecs;force_z``,
wall clock) or ``chair.csv`` (``time;force_z``, kinematic clock), a reference joint trajectory
``reference*.csv`` (pos.csv-like, any subset of the joint and base columns, its own clock from its
first ``time``), external wrenches ``ext_wrench.csv`` (``ingest.ext_wrench``) and
``condition.yaml``.

The clock is ``pos.csv``'s ``time``. Other files are interpolated onto it (linearly) whenever their
stamps differ. A per-frame file (vel, acc, trq, ftl, ftr) that does not cover the clock's span (to
one median step) is an ``InputError`` naming it and both spans, unless the clock is cropped to the
common span on request (``crop_to_common``). The chair force is NaN outside its recording.
Joint columns are matched to the model by name, in any order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pi_algorithms.errors import InputError
from pi_algorithms.ingest.base_motion import (
    base_configuration,
    base_velocity_acceleration,
    velocity_derivative,
)
from pi_algorithms.ingest.chair_alignment import ChairFit, fit_chair_offset
from pi_algorithms.ingest.csv_reader import (
    StoredTable,
    Table,
    as_slice,
    check_increasing,
    read_table,
)
from pi_algorithms.ingest.ext_wrench import ExternalWrenches, read_ext_wrench
from pi_algorithms.roles import KINEMATIC_ROLES, OPTIONAL_FRAME_ROLES, PREFIX_ROLES
from pi_algorithms.safe_yaml import load_yaml_mapping

if TYPE_CHECKING:  # the model package depends on ingest, not the other way round
    from pi_algorithms.model import RobotModel

WRENCH_COLUMNS = ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z")
#: |angle| above this (rad) is taken as a unit error (degrees recorded instead of radians)
MAX_ANGLE = 2.0 * np.pi
#: |base translation| above this (m) is taken as a unit error (mm instead of m)
MAX_TRANSLATION = 100.0
#: frames per span when run-wide facts are gathered from the (possibly stored) tables
SCAN_FRAMES = 65536


@dataclass
class RunData:
    """A run on the kinematic clock (N frames).

    ``q`` (N, nq), ``v`` (N, nv), ``a`` (N, nv): Pinocchio free-flyer coordinates (base position
    in world, quaternion xyzw; velocities in the base frame, spatial acceleration), joints in model
    order. ``tau`` (N, nj): joint torques (N·m) in model joint order. ``wrench_l``/``wrench_r``
    (N, 6): F/T readings [fx, fy, fz, tx, ty, tz] (N, N·m) in the sensor frame. ``chair_force``
    (N,): vertical chair force (N). ``reference``: the reference trajectory table (rad, m; its
    own clock). ``ext_wrench``: external wrenches per source (``ingest.ext_wrench``). Missing
    optional inputs are ``None``. ``chair_alignment`` and ``clock_note`` say how the chair was
    aligned and whether the clock was cropped to the span all files cover; ``chair_fit`` is the
    own-signal fit (offset, residual), None when the chair was placed otherwise.
    ``base_acc_from_velocity`` (N, 6): the base acceleration as the time derivative of the base
    velocity over the whole run (``base_motion.velocity_derivative``), given when acc.csv's base
    columns are all zero (``base_acc_all_zero``) and the base moves.
    """

    files: dict[str, Path]
    time: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray | None = None
    wrench_l: np.ndarray | None = None
    wrench_r: np.ndarray | None = None
    chair_force: np.ndarray | None = None
    chair_alignment: str = ""
    chair_fit: ChairFit | None = None
    clock_note: str = ""
    reference: Table | None = None
    ext_wrench: ExternalWrenches | None = None
    condition: dict = field(default_factory=dict)
    base_acc_all_zero: bool = False
    base_acc_from_velocity: np.ndarray | None = None

    @property
    def n_frames(self) -> int:
        """Number of frames N (rows of pos.csv on the run's clock)."""
        return len(self.time)


def find_run_files(run_dir: str | Path) -> dict[str, Path]:
    """Map roles (pos, vel, acc, trq, ftl, ftr, ext_wrench, chair, reference, condition) to the
    files present in ``run_dir`` (the first ``chair*.csv`` and ``reference*.csv`` in name order).
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise InputError("run folder not found", file=run_dir)
    files = {role: run_dir / f"{role}.csv" for role in (*KINEMATIC_ROLES, *OPTIONAL_FRAME_ROLES)}
    files = {role: path for role, path in files.items()
             if path.is_file() or role in KINEMATIC_ROLES}
    for role in PREFIX_ROLES:
        found = sorted(run_dir.glob(f"{role}*.csv"))
        if found:
            files[role] = found[0]
    if (run_dir / "condition.yaml").is_file():
        files["condition"] = run_dir / "condition.yaml"
    return files


def read_run(
    run_dir: str | Path, robot: "RobotModel", crop_to_common: bool | None = None
) -> RunData:
    """Read the run folder ``run_dir`` for ``robot`` (see ``read_run_files``)."""
    return read_run_files(find_run_files(run_dir), robot, crop_to_common)


def read_run_files(
    files: dict[str, Path], robot: "RobotModel", crop_to_common: bool | None = None
) -> RunData:
    """Read a run given as role -> file (roles as in ``find_run_files``); raise ``InputError``.

    Every per-frame file (vel, acc, trq, ftl, ftr) must cover ``pos.csv``'s time span (to one
    median step), else an ``InputError`` names the file and both spans; with ``crop_to_common``
    (None: condition.yaml ``crop_to_common``, default false) the clock is cut to the span all of
    them cover instead, and ``RunData.clock_note`` says so.
    """
    source = open_run(files, robot, crop_to_common)
    return source.frames(0, source.n_frames)


@dataclass
class RunSource:
    """A run's validated input tables and its run-wide facts, from which ``frames`` builds the
    ``RunData`` of any span of frames of the kinematic clock: the values of that span in the
    ``RunData`` of the whole run, bit for bit, so that a long run can be computed chunk by chunk.

    ``tables``: role -> table of the per-frame files (pos, vel, acc, trq, ftl, ftr); ``time`` (N,)
    the clock, s: pos.csv's ``time`` from its row ``first_row`` on; ``same_clock[role]``: the
    file has exactly the clock's stamps (taken row by row, else interpolated with
    ``tolerance`` s). The other fields are those of ``RunData`` for the whole run.
    """

    robot: "RobotModel"
    files: dict[str, Path]
    tables: dict[str, Table | StoredTable]
    time: np.ndarray
    first_row: int
    same_clock: dict[str, bool]
    tolerance: float
    condition: dict
    clock_note: str = ""
    base_acc_all_zero: bool = False
    base_acc_from_velocity: np.ndarray | None = None
    chair_force: np.ndarray | None = None
    chair_alignment: str = ""
    chair_fit: ChairFit | None = None
    ext_wrench: ExternalWrenches | None = None
    reference: Table | None = None

    @property
    def n_frames(self) -> int:
        """Frames N of the clock."""
        return len(self.time)

    def on_clock(self, role: str, names, start: int, stop: int) -> np.ndarray:
        """Columns ``names`` of the ``role`` table at the frames ``start`` to ``stop`` (excluded)
        of the clock, (stop - start, len(names)): its rows when it has the clock's stamps, else
        linearly interpolated (``interpolate_rows``).
        """
        table, names = self.tables[role], list(names)
        if role == "pos":
            return table.block(self.first_row + start, self.first_row + stop).select(names)
        if self.same_clock[role]:
            return table.block(start, stop).select(names)
        t_src, t_dst = table.time, self.time[start:stop]
        index = interpolation_index(t_src, t_dst)
        low = int(index.min()) if len(index) else 0
        high = int(index.max()) + 2 if len(index) else 0
        values = table.block(low, high).select(names)
        return interpolate_rows(t_src, values, t_dst, self.tolerance, index - low)

    def frames(self, start: int, stop: int) -> RunData:
        """The ``RunData`` of the frames ``start`` to ``stop`` (excluded) of the clock."""
        robot, cfg = self.robot, self.robot.config
        joints = [*cfg.base_columns, *robot.joint_names]
        pos, vel, acc = (self.on_clock(role, joints, start, stop) for role in KINEMATIC_ROLES)
        v_base, a_base = base_velocity_acceleration(pos[:, :6], vel[:, :6], acc[:, :6],
                                                    cfg.base_rotation_order)
        n = stop - start
        q = np.zeros((n, robot.nq))
        q[:, :7] = base_configuration(pos[:, :6], cfg.base_rotation_order)
        q[:, as_slice(robot.joint_q_indices)] = pos[:, 6:]
        v, a = np.zeros((n, robot.nv)), np.zeros((n, robot.nv))
        v[:, :6], a[:, :6] = v_base, a_base
        joints_v = as_slice(robot.joint_v_indices)
        v[:, joints_v], a[:, joints_v] = vel[:, 6:], acc[:, 6:]
        span = slice(start, stop)
        optional = {role: self.on_clock(role, names, start, stop)
                    for role, names in (("trq", robot.joint_names), ("ftl", WRENCH_COLUMNS),
                                        ("ftr", WRENCH_COLUMNS))
                    if role in self.tables}
        return RunData(
            files=dict(self.files), time=self.time[span], q=q, v=v, a=a,
            tau=optional.get("trq"), wrench_l=optional.get("ftl"), wrench_r=optional.get("ftr"),
            chair_force=None if self.chair_force is None else self.chair_force[span],
            chair_alignment=self.chair_alignment, chair_fit=self.chair_fit,
            clock_note=self.clock_note, reference=self.reference,
            ext_wrench=None if self.ext_wrench is None else self.ext_wrench.span(start, stop),
            condition=self.condition, base_acc_all_zero=self.base_acc_all_zero,
            base_acc_from_velocity=(None if self.base_acc_from_velocity is None
                                    else self.base_acc_from_velocity[span]),
        )

    def spans(self, frames: int = SCAN_FRAMES):
        """(start, stop) of consecutive spans of at most ``frames`` frames covering the clock."""
        return [(i, min(i + frames, self.n_frames)) for i in range(0, self.n_frames, frames)]

    def column_on_clock(self, role: str, names) -> np.ndarray:
        """``on_clock`` of the whole clock, gathered span by span, (N, len(names))."""
        return np.concatenate([self.on_clock(role, names, *span) for span in self.spans()])


def open_run(
    files: dict[str, Path], robot: "RobotModel", crop_to_common: bool | None = None,
    store_dir: Path | None = None,
) -> RunSource:
    """Read and check every file of a run (as ``read_run_files``) into a ``RunSource``; with
    ``store_dir`` the long per-frame tables are kept there on disk (``csv_reader.StoredTable``).
    """
    for role in KINEMATIC_ROLES:
        if role not in files:
            raise InputError(f"required input {role}.csv not given", file=f"{role}.csv")
    cfg = robot.config
    columns = ["time", *cfg.base_columns, *robot.joint_names]
    pos = _read_joint_table(files["pos"], columns, robot, store_dir=store_dir)
    for start in range(0, pos.n_rows, SCAN_FRAMES):
        _check_units(pos.block(start, start + SCAN_FRAMES), cfg.base_columns, robot.joint_names,
                     start)
    condition = read_condition(files["condition"]) if "condition" in files else {}
    tables = {
        role: _read_joint_table(files[role], columns, robot, store_dir=store_dir)
        for role in ("vel", "acc", "trq")
        if role in files
    }
    tables.update(
        {
            role: read_table(files[role], ("time", *WRENCH_COLUMNS), store_dir)
            for role in ("ftl", "ftr")
            if role in files
        }
    )
    if crop_to_common is None:
        crop_to_common = _condition_flag(condition, "crop_to_common", files.get("condition"))
    first, stop, clock_note = common_clock(pos, list(tables.values()), crop_to_common)
    time = pos.time[first:stop]
    source = RunSource(
        robot=robot, files=dict(files), tables={"pos": pos, **tables}, time=time,
        first_row=first,
        same_clock={role: len(t.time) == len(time)
                    and np.allclose(t.time, time, rtol=0.0, atol=1e-9)
                    for role, t in tables.items()},
        tolerance=float(np.median(np.diff(time))) if len(time) > 1 else np.nan,
        condition=condition, clock_note=clock_note,
    )
    source.base_acc_all_zero = not any(
        np.any(source.on_clock("acc", cfg.base_columns, *span)) for span in source.spans())
    if source.base_acc_all_zero:
        source.base_acc_from_velocity = base_acceleration_from_velocity(source)
    if "chair" in files:
        weight = cfg.mass * float(np.linalg.norm(cfg.gravity))
        source.chair_force, source.chair_alignment, source.chair_fit = _read_chair(
            files["chair"], source, weight
        )
    if "ext_wrench" in files:
        source.ext_wrench = read_ext_wrench(files["ext_wrench"], time, robot.model.existFrame)
    if "reference" in files:
        source.reference = _read_joint_table(files["reference"], columns, robot,
                                             require_all=False)
    return source


def base_acceleration_from_velocity(source: RunSource) -> np.ndarray | None:
    """``base_motion.velocity_derivative`` of the free-flyer base velocity over the whole clock
    of ``source``.
    """
    cfg = source.robot.config
    base_velocity = np.concatenate([
        base_velocity_acceleration(
            source.on_clock("pos", cfg.base_columns, *span),
            source.on_clock("vel", cfg.base_columns, *span),
            source.on_clock("acc", cfg.base_columns, *span), cfg.base_rotation_order)[0]
        for span in source.spans()])
    return velocity_derivative(source.time, base_velocity)


def _condition_flag(condition: dict, key: str, path: Path | None) -> bool:
    """condition.yaml boolean ``key`` (false when absent); ``InputError`` naming it otherwise."""
    value = condition.get(key, False)
    if not isinstance(value, bool):
        raise InputError(f"expected true or false, got {value!r}", file=path, key=key)
    return value


def _span(table: Table | StoredTable) -> str:
    return f"{table.path.name} {table.time[0]:.3f}-{table.time[-1]:.3f} s ({len(table.time)} rows)"


def common_clock(pos: Table | StoredTable, others: list[Table | StoredTable],
                 crop: bool) -> tuple[int, int, str]:
    """The rows (first, stop) of ``pos`` that make the clock and a note: all of them when every
    table of ``others`` covers its time span to one median step, else an ``InputError`` naming the
    first short file and both spans; with ``crop`` the rows of ``pos`` inside the span every table
    covers to the same one median step (so that F/T stamps a millisecond late do not cost a
    frame), and a note saying so.
    """
    time = pos.time
    tolerance = float(np.median(np.diff(time))) if len(time) > 1 else 0.0
    short = [
        t for t in others if t.time[0] > time[0] + tolerance or t.time[-1] < time[-1] - tolerance
    ]
    if not short:
        return 0, len(time), ""
    if not crop:
        raise InputError(
            f"shorter than pos.csv: {_span(short[0])} against {_span(pos)}; give files of "
            f"equal length, or crop to the common span (pibench compute --crop-to-common, or "
            f"crop_to_common: true in condition.yaml)",
            file=short[0].path,
            column="time",
        )
    start = max(t.time[0] for t in others) - tolerance
    end = min(t.time[-1] for t in others) + tolerance
    keep = (time >= start) & (time <= end)
    if keep.sum() < 2:
        raise InputError(f"no common time span: {', '.join(_span(t) for t in [pos, *others])}",
                         file=short[0].path, column="time")
    rows = np.flatnonzero(keep)  # one span: time increases
    note = (
        "clock cropped to the span every file covers, "
        f"{time[rows[0]]:.3f}-{time[rows[-1]]:.3f} s "
        f"({int(keep.sum())} of {len(time)} pos.csv rows; shortest: "
        f"{', '.join(_span(t) for t in short)})"
    )
    return int(rows[0]), int(rows[-1]) + 1, note


def read_condition(path: Path) -> dict:
    """``condition.yaml`` as a dict (testbed settings such as ``chair_height``,
    ``chair_start_time``).
    """
    if not Path(path).is_file():
        raise InputError("file not found", file=path)
    return load_yaml_mapping(Path(path).read_bytes(), path, empty_ok=True)


def condition_number(run: "RunData | RunSource", key: str, default: float | None = None) -> float:
    """condition.yaml ``key`` of ``run`` as a finite float (its unit is the key's, e.g. s or N);
    ``default`` when the key is absent, an ``InputError`` naming the key when it is absent without
    a default or not a finite number.
    """
    value = run.condition.get(key, default)
    if (
        value is None
        or isinstance(value, bool)
        or not isinstance(value, (int, float))
        or not np.isfinite(value)
    ):
        raise InputError(
            f"expected a number, got {value!r}", file=run.files.get("condition"), key=key
        )
    return float(value)


def condition_windows(run: RunData, key: str) -> np.ndarray:
    """condition.yaml ``key`` of ``run`` as time windows (K, 2) s, ``[[t_start, t_end], ...]`` with
    t_start <= t_end (e.g. ``disturbance_windows``); (0, 2) when absent; an ``InputError`` naming
    the key (``key[i]``) otherwise.
    """
    value = run.condition.get(key)
    if value is None:
        return np.zeros((0, 2))
    file = run.files.get("condition")
    if not isinstance(value, list):
        raise InputError(
            f"expected a list of [t_start, t_end] windows (s), got {value!r}", file=file, key=key
        )
    windows = []
    for i, window in enumerate(value):
        ok = (
            isinstance(window, list)
            and len(window) == 2
            and all(
                isinstance(t, (int, float)) and not isinstance(t, bool) and np.isfinite(t)
                for t in window
            )
        )
        if not ok or window[0] > window[1]:
            raise InputError(
                f"expected [t_start, t_end] in s with t_start <= t_end, got {window!r}",
                file=file,
                key=f"{key}[{i}]",
            )
        windows.append([float(window[0]), float(window[1])])
    return np.array(windows).reshape(-1, 2)


def _read_joint_table(
    path: Path, columns: list[str], robot: "RobotModel", require_all: bool = True,
    store_dir: Path | None = None,
) -> Table | StoredTable:
    """Read a pos/vel/acc/trq table (``read_table``, ``store_dir``); every column must be time, a
    base column or a model joint, and with ``require_all`` every one of ``columns`` must be there.
    """
    table = read_table(path, ("time",), store_dir)
    known = set(columns)
    for name in table.columns:
        if name not in known:
            raise InputError(
                f"joint not in the URDF {robot.config.urdf_path.name}", file=path, column=name
            )
    for name in columns if require_all else ():
        if name not in table.columns:
            raise InputError("missing column", file=path, column=name)
    return table


def _check_units(pos: Table, base_columns: tuple[str, ...], joint_names: list[str],
                 rows_before: int = 0) -> None:
    """Reject angles above 2π rad (degrees?) and base translations above 100 m (mm?) in the rows
    of ``pos`` (the rows of pos.csv after its first ``rows_before`` data rows).
    """
    checks = [(list(base_columns[3:]) + list(joint_names), MAX_ANGLE, "rad expected (degrees?)"),
              (list(base_columns[:3]), MAX_TRANSLATION, "m expected (mm?)")]
    for names, bound, hint in checks:
        values = np.abs(pos.select(names))
        bad = values > bound
        if bad.any():
            row, col = np.argwhere(bad)[0]
            raise InputError(
                f"implausible value {pos.values[row, pos.index(names[col])]!r}: {hint}",
                file=pos.path,
                row=int(row) + 2 + rows_before,
                column=names[col],
            )


def interpolation_index(t_src: np.ndarray, t_dst: np.ndarray) -> np.ndarray:
    """Index (N,) of the source interval [t_src[i], t_src[i + 1]] each of ``t_dst`` (N,) is
    interpolated in (the first or last interval beyond the ends; 0 for a single source row).
    """
    if len(t_src) < 2:
        return np.zeros(len(t_dst), dtype=np.intp)
    return np.clip(np.searchsorted(t_src, t_dst) - 1, 0, len(t_src) - 2)


def interpolate_rows(t_src: np.ndarray, values: np.ndarray, t_dst: np.ndarray,
                     tolerance: float, rows: np.ndarray | None = None) -> np.ndarray:
    """Linear interpolation of the rows of ``values`` (M, C) from ``t_src`` (M,) onto ``t_dst``
    (N,).

    Destination times outside [t_src[0] − tolerance, t_src[-1] + tolerance] give NaN; inside the
    tolerance band the edge value is held. ``rows``: when ``values`` holds only some rows of the
    source, the row of ``values`` at each ``interpolation_index`` (N,).
    """
    idx = interpolation_index(t_src, t_dst)
    rows = idx if rows is None else rows
    if len(t_src) < 2:
        out = np.repeat(values[:1], len(t_dst), axis=0).astype(float)
    else:
        t0, t1 = t_src[idx], t_src[idx + 1]
        w = np.clip((t_dst - t0) / (t1 - t0), 0.0, 1.0)[:, None]
        out = values[rows] * (1.0 - w) + values[rows + 1] * w
    outside = (t_dst < t_src[0] - tolerance) | (t_dst > t_src[-1] + tolerance)
    out[outside] = np.nan
    return out


def _read_chair(path: Path, run: RunSource,
                weight: float) -> tuple[np.ndarray, str, ChairFit | None]:
    """Chair force (N) on the kinematic clock, a sentence saying how it was aligned and the fit
    when it was aligned by its own signal; ``weight`` m·g (N) scales the fit (``chair_alignment``).
    """
    table = read_table(path, required=("force_z",))
    force = table.column("force_z")
    if "secs" in table.columns and "nsecs" in table.columns:
        stamps = table.column("secs") - table.column("secs")[0] + table.column("nsecs") * 1e-9
        check_increasing(stamps, path, "nsecs")
        own_clock = True
    elif "time" in table.columns:
        stamps, own_clock = table.time, False
    else:
        raise InputError("missing column (time, or secs and nsecs)", file=path, column="time")
    fit = None
    if run.condition.get("chair_start_time") is not None:
        start = condition_number(run, "chair_start_time")
        t_kin = stamps - stamps[0] + start
        how = f"chair_start_time {start:.4f} s from condition.yaml"
    elif not own_clock:
        t_kin, how = stamps, "chair 'time' column taken as the kinematic clock"
    else:
        if "ftl" not in run.tables or "ftr" not in run.tables:
            raise InputError(
                "chair stamps are on another clock: give chair_start_time in condition.yaml "
                "or the foot F/T files to align by the chair's own signal",
                file=path,
                column="secs",
            )
        feet = (run.column_on_clock("ftl", ["force_z"])[:, 0]
                + run.column_on_clock("ftr", ["force_z"])[:, 0])
        ok = np.isfinite(feet)
        fit = fit_chair_offset(stamps, force, run.time[ok], feet[ok], weight, path)
        t_kin, how = stamps + fit.offset, fit.note()
    tolerance = float(np.median(np.diff(stamps))) if len(stamps) > 1 else 0.0
    return interpolate_rows(t_kin, force[:, None], run.time, tolerance)[:, 0], how, fit

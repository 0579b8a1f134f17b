"""One run end to end: ingest -> model -> dynamics -> metrics -> aggregates -> outputs.

Modes (``MODES``):

- ``physical`` (default): ZMP and combined CoP on the ground plane through the sole centres of the
  feet in contact (normal = −g/|g|); a foot is in contact when its sole centre is at most
  ``CONTACT_HEIGHT`` above the lowest one; base accelerations are derived from the base velocity
  when acc.csv has none (see ``dynamics.base_acceleration``).
- ``reference``: what the original EUROBENCH tool computes where it is right: accelerations as
  given, ZMP and CoP on the plane z = 0, both feet always in contact.

In both modes the base of support is the convex hull of the usable sole polygons
(``bos_polygon_*`` / ``bos_scale`` of robot.yaml, else the soles) of the feet in contact.

The CoP sums the foot wrenches in world axes before taking the zero tangential
moment point (correct in double support), the capture point uses the full horizontal CoM
velocity and the CP/FPE ground height is that of the contact sole centres (as the original tool).

``compute_run_streamed`` computes a run chunk by chunk in bounded memory (``pibench compute``):
every per-frame quantity depends on its frame only once the run-wide facts are known
(``ingest.RunSource``: clock, interpolation, derived base acceleration, chair alignment), the
per-frame table goes to a writer chunk by chunk, and the aggregates are taken over the whole-run
columns it keeps (``KEPT_COLUMNS``) and the running peak torque usage: the same values as
``compute_run``, bit for bit.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pi_algorithms import aggregates
from pi_algorithms.dynamics import MODES, FrameQuantities, compute_frame_quantities
from pi_algorithms.dynamics.frame_quantities import progress_bar
from pi_algorithms.ingest import RunData, find_run_files, read_run, read_run_files
from pi_algorithms.ingest.run import open_run
from pi_algorithms.metrics import (
    capture_point,
    cop_in_sensor_frame,
    cop_of_wrenches,
    foot_placement_estimator,
    signed_distance_to_hull,
    torque_usage,
    wrench_to_world,
    zmp_on_plane,
)
from pi_algorithms.model import SIDES, RobotModel
from pi_algorithms.outputs import (
    scalar,
    string,
    vector,
    write_metrics_csv,
    write_metrics_parquet,
    write_pi,
)

if TYPE_CHECKING:  # imported where used: ``pibench list-pis`` and ``--help`` do not load pandas
    import pandas as pd

#: a foot whose sole centre is at most this far (m) above the lowest sole centre is in contact
CONTACT_HEIGHT = 0.03

#: a foot carries load when its sensor normal force exceeds this fraction of the robot's weight;
#: unloaded feet (incl. sensor offsets below it, e.g. REEM-C's left sensor reads −61 N when seated)
#: are left out of the combined CoP
LOADED_FRACTION = 0.02

#: aggregated metric name -> (metrics.csv column, unit, is a signed BoS distance)
AGGREGATED = {
    "zmp_bos_distance": ("d_bos_zmp", "m", True),
    "cop_bos_distance": ("d_bos_cop", "m", True),
    "cp_bos_distance": ("d_bos_cp", "m", True),
    "fpe_bos_distance": ("d_bos_fpe", "m", True),
    "com_velocity_norm": ("com_v_norm", "m/s", False),
    "angular_momentum_norm": ("am_norm", "1/s", False),
    "torque_usage_max": ("torque_usage_max", "1", False),
}

#: per-frame columns a streamed result keeps for the whole run: the aggregated ones and what the
#: run's picture draws (``outputs.run_plot``); the rest of the table only goes to the writer
KEPT_COLUMNS = (
    "time", *(column for column, _, _ in AGGREGATED.values()),
    *(f"{point}_{axis}" for point in ("zmp", "cop", "cp", "fpe") for axis in "xy"),
    "am_x", "am_y", "am_z", "contact_l", "contact_r", "chair_force",
)
#: frames per chunk of ``compute_run_streamed`` (about 10 kB of working arrays per frame)
CHUNK_FRAMES = 32_768


@dataclass
class RunResult:
    """Result of ``compute_run``: the per-frame table ``table`` (column name -> (N,) float array,
    SI units, one row per frame of the kinematic clock; ``metrics`` is the same as a DataFrame)
    and the EUROBENCH PI values ``pis`` (name -> dict). ``torque_peak``: the peak torque usage
    per joint (``tu_<joint>`` -> its maximum over the run, NaN where never defined).

    A result of ``compute_run_streamed`` holds only the ``KEPT_COLUMNS`` of the table (whole run)
    and the ``run`` and ``quantities`` of the first chunk (``n_frames`` is the whole run's).
    """

    robot: RobotModel
    run: RunData
    quantities: FrameQuantities
    mode: str
    table: dict[str, np.ndarray]
    pis: dict[str, dict] = field(default_factory=dict)
    torque_peak: dict[str, float] = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        """Frames of the run."""
        return len(self.table["time"])

    @cached_property
    def metrics(self) -> pd.DataFrame:
        """``table`` as a DataFrame, built on first use (``pibench compute`` never imports
        pandas).
        """
        import pandas as pd

        return pd.DataFrame(self.table)


def load_robot(robot: RobotModel | str | Path) -> RobotModel:
    """A ``RobotModel`` as is, or one built from a robot.yaml path."""
    return robot if isinstance(robot, RobotModel) else RobotModel.from_config(robot)


def compute_run(robot: RobotModel | str | Path, run: RunData | str | Path | dict[str, Path],
                mode: str = "physical",
                phases: dict[str, tuple[float, float]] | None = None,
                progress: bool = False, crop_to_common: bool | None = None) -> RunResult:
    """Compute every per-frame metric and the aggregate PIs of one run.

    Args:
        robot: a ``RobotModel`` or the path of robot.yaml.
        run: a run folder, a role -> file mapping (see ``ingest.find_run_files``) or ``RunData``.
        mode: ``physical`` or ``reference`` (module docstring).
        phases: ``name: (t0, t1)`` intervals in s on the kinematic clock; each aggregate is
            also given per phase (suffix ``_<name>``).
        progress: show a progress bar of the Pinocchio pass on stderr.
        crop_to_common: cut the clock to the span all files cover (``ingest.read_run_files``;
            None: condition.yaml decides) instead of refusing a short file.
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    robot = load_robot(robot)
    if not isinstance(run, RunData):
        run = (read_run_files(run, robot, crop_to_common) if isinstance(run, dict)
               else read_run(run, robot, crop_to_common))
    quantities = compute_frame_quantities(robot, run, mode, progress=progress)
    table = per_frame_metrics(robot, run, quantities, mode)
    result = RunResult(robot=robot, run=run, quantities=quantities, mode=mode, table=table,
                       torque_peak=torque_peaks(table))
    result.pis = aggregate_pis(result, phases)
    return result


def compute_run_streamed(robot: RobotModel | str | Path, run: str | Path | dict[str, Path],
                         open_writer, mode: str = "physical",
                         phases: dict[str, tuple[float, float]] | None = None,
                         progress: bool = False, crop_to_common: bool | None = None,
                         chunk_frames: int = CHUNK_FRAMES) -> RunResult:
    """``compute_run`` of a run folder or role -> file mapping, ``chunk_frames`` frames at a
    time, in memory bounded by the chunk (module docstring). ``open_writer()`` is called once
    every input is read and checked (nothing is written for bad input) and must return a writer
    of the per-frame table (e.g. ``outputs.open_table_writer``): each chunk goes to its
    ``write``, then it is closed.

    The long input tables are kept as float64 in a temporary folder meanwhile. Returns a
    ``RunResult`` with the PIs of ``compute_run`` and the ``KEPT_COLUMNS`` of the table.
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    robot = load_robot(robot)
    _check_phases(phases or {})  # before anything is written
    files = run if isinstance(run, dict) else find_run_files(run)
    with tempfile.TemporaryDirectory(prefix="pibench_run_") as store:
        source = open_run(files, robot, crop_to_common, store_dir=Path(store))
        bar = progress_bar(source.n_frames) if progress else None
        kept: dict[str, list[np.ndarray]] = {}
        peaks: dict[str, float] = {}
        first = None
        with open_writer() as writer:
            for start, stop in source.spans(chunk_frames):
                chunk = source.frames(start, stop)
                quantities = compute_frame_quantities(robot, chunk, mode, bar=bar)
                table = per_frame_metrics(robot, chunk, quantities, mode)
                writer.write(table)
                for name in KEPT_COLUMNS:
                    if name in table:
                        kept.setdefault(name, []).append(table[name])
                peaks = {name: float(np.fmax(peaks.get(name, np.nan), peak))
                         for name, peak in torque_peaks(table).items()}
                first = first or (chunk, quantities)
        if bar is not None:
            bar.close()
    result = RunResult(robot=robot, run=first[0], quantities=first[1], mode=mode,
                       table={name: np.concatenate(parts) for name, parts in kept.items()},
                       torque_peak=peaks)
    result.pis = aggregate_pis(result, phases)
    return result


def _check_phases(phases: dict[str, tuple[float, float]]) -> None:
    """The ``InputError`` ``aggregate_pis`` would raise for a bad phase interval or name."""
    aggregates.phase_masks(np.zeros(0), phases)
    for name in phases:
        aggregates.pi_name("metric", "stat", name)


def torque_peaks(table: dict[str, np.ndarray]) -> dict[str, float]:
    """The maximum (NaN-ignoring) of each ``tu_<joint>`` column of ``table``, NaN where the column
    is all NaN.
    """
    return {name: float(np.fmax.reduce(values)) for name, values in table.items()
            if name.startswith("tu_")}


def per_frame_metrics(
    robot: RobotModel, run: RunData, fq: FrameQuantities, mode: str
) -> dict[str, np.ndarray]:
    """The per-frame table, column name -> (N,) array (see ``outputs.metrics_table``; extra columns
    documented in docs/pi_core.md).
    """
    cfg = robot.config
    g_norm = float(np.linalg.norm(cfg.gravity))
    up = -cfg.gravity / g_norm
    n = run.n_frames
    sole = {s: fq.foot_points(s, cfg.sole_pos[None])[:, 0] for s in SIDES}
    if mode == "reference":
        contact = {s: np.ones(n, dtype=bool) for s in SIDES}
    else:
        height = {s: sole[s] @ up for s in SIDES}
        lowest = np.minimum(height["l"], height["r"])
        contact = {s: height[s] <= lowest + CONTACT_HEIGHT for s in SIDES}
    weight = np.stack([contact[s] for s in SIDES], axis=1).astype(float)
    ground = (
        np.einsum("ns,snk->nk", weight, np.stack([sole[s] for s in SIDES])) / weight.sum(1)[:, None]
    )
    plane = np.zeros(3) if mode == "reference" else ground

    zmp = zmp_on_plane(fq.com, fq.com_acc, fq.ang_mom_rate, fq.mass, cfg.gravity, plane, up,
                       external_wrench=fq.external_wrench)
    cop, cop_feet = _centre_of_pressure(robot, run, fq, contact, plane, up)
    cp = capture_point(fq.com, fq.com_vel, g_norm, ground[:, 2])
    fpe = foot_placement_estimator(fq.com, fq.com_vel, fq.ang_mom, fq.inertia_com, fq.mass, g_norm,
                                   ground[:, 2])
    support = np.concatenate(
        [
            np.where(
                contact[s][:, None, None],
                fq.foot_points(s, robot.bos_polygons[s])[:, :, :2],
                np.nan,
            )
            for s in SIDES
        ],
        axis=1,
    )

    am = fq.ang_mom / (cfg.mass * cfg.leg_length**2)
    table = {"time": run.time}
    table.update(_columns("com", fq.com, "xyz"))
    table.update(_columns("com_v", fq.com_vel, "xyz", sep=""))
    table.update(_columns("am", am, "xyz"))
    table.update(_columns("zmp", zmp[:, :2], "xy"))
    table.update(_columns("cop", cop[:, :2], "xy"))
    table.update(_columns("cp", cp, "xy"))
    table.update(_columns("fpe", fpe, "xy"))
    points = {"zmp": zmp[:, :2], "cop": cop[:, :2], "cp": cp, "fpe": fpe}
    distances = signed_distance_to_hull(np.stack(list(points.values()), axis=1), support)
    table.update({f"d_bos_{name}": distances[:, k] for k, name in enumerate(points)})
    table.update(_columns("com_a", fq.com_acc, "xyz", sep=""))
    table.update(_columns("am_raw", fq.ang_mom, "xyz"))
    table.update(_columns("zmp", zmp[:, 2:], "z"))
    for side in SIDES:
        table.update(_columns(f"cop_{side}", cop_feet[side][:, :2], "xy"))
        table[f"contact_{side}"] = contact[side].astype(float)
    table["ground_z"] = ground[:, 2]
    # 1 where a point is undefined (no support force, CoM not above the ground, no F/T data)
    table.update({f"undefined_{name}": np.isnan(point).any(axis=1).astype(float)
                  for name, point in points.items()})
    table["com_v_norm"] = np.linalg.norm(fq.com_vel, axis=1)
    table["am_norm"] = np.linalg.norm(am, axis=1)
    if run.tau is not None:
        usage = torque_usage(run.tau, robot.effort_limit)
        limited = np.isfinite(usage).any(axis=0)
        table["torque_usage_max"] = (np.nanmax(usage[:, limited], axis=1) if limited.any()
                                     else np.full(n, np.nan))
        table.update({f"tu_{j}": usage[:, k] for k, j in enumerate(robot.joint_names)})
    if run.chair_force is not None:
        table["chair_force"] = run.chair_force
    return {name: np.asarray(values, dtype=float) for name, values in table.items()}


def _columns(prefix: str, values: np.ndarray, axes: str, sep: str = "_") -> dict[str, np.ndarray]:
    return {f"{prefix}{sep}{axis}": values[:, k] for k, axis in enumerate(axes)}


def _centre_of_pressure(robot, run, fq, contact, plane, up):
    """Combined CoP (N, 3) of the loaded feet in contact and per-foot CoPs {side: (N, 3)}, world, m.

    The F/T wrench of a side is expressed in its ``wrench_frames`` axes with the sensor origin
    ``ft_sensor_height`` above that frame's origin along its z axis. NaN without F/T data.
    """
    n = run.n_frames
    cfg = robot.config
    d = cfg.ft_sensor_height
    threshold = LOADED_FRACTION * cfg.mass * float(np.linalg.norm(cfg.gravity))
    wrenches = {"l": run.wrench_l, "r": run.wrench_r}
    world, feet = [], {s: np.full((n, 3), np.nan) for s in SIDES}
    for side in SIDES:
        if wrenches[side] is None:
            continue
        rot = fq.wrench_rotation[side]
        origin = fq.wrench_position[side] + rot[:, :, 2] * d
        local = cop_in_sensor_frame(wrenches[side], d, min_normal_force=threshold)
        loaded = contact[side] & (wrenches[side][:, 2] > threshold)
        feet[side] = origin + np.einsum("nij,nj->ni", rot, np.column_stack([local, np.full(n, -d)]))
        world.append(np.where(loaded[:, None],
                              wrench_to_world(wrenches[side], rot, origin), 0.0))
    if not world:
        return np.full((n, 3), np.nan), feet
    return cop_of_wrenches(world, plane, up), feet


def _stat_unit(unit: str, stat: str) -> str:
    if stat in ("percent_inside", "percent_outside"):
        return "%"
    if stat in ("n_frames", "n_nan"):
        return "frames"
    if stat == "duration":
        return "s"
    if stat == "integral":
        return "s" if unit == "1" else f"{unit}*s"
    if stat == "l2_per_duration":
        return "s^-1/2" if unit == "1" else f"{unit}*s^-1/2"
    return unit


def aggregate_pis(
    result: RunResult, phases: dict[str, tuple[float, float]] | None = None,
    suffixes: tuple[str, ...] | None = None,
) -> dict[str, dict]:
    """EUROBENCH PI values: the aggregates of ``AGGREGATED`` (per run and per phase), the peak
    torque usage per joint and a ``computation_notes`` string; with ``suffixes``, only the
    aggregates whose names end with one of them.
    """
    table, time = result.table, result.table["time"]
    pis: dict[str, dict] = {}
    for metric, (column, unit, bos) in AGGREGATED.items():
        if column not in table:
            continue
        stats = aggregates.SERIES_STATS + (aggregates.BOS_STATS if bos else ())
        stat_of = {aggregates.pi_name(metric, stat, phase): stat
                   for stat in stats for phase in (None, *(phases or {}))}
        flat = aggregates.aggregate_phases(metric, table[column], time, phases,
                                           bos_distance=bos)
        pis.update({name: scalar(value, unit=_stat_unit(unit, stat_of[name]))
                    for name, value in flat.items()
                    if suffixes is None or name.endswith(suffixes)})
    if suffixes is not None:
        return pis
    if result.torque_peak:
        pis["torque_usage_peak"] = vector(np.array(list(result.torque_peak.values())),
                                          label=[c[3:] for c in result.torque_peak], unit="1")
    pis["computation_notes"] = string(_notes(result))
    return pis


def _notes(result: RunResult) -> str:
    run, fq = result.run, result.quantities
    notes = [f"mode {result.mode}"]
    if fq.base_acc_differentiated:
        notes.append("base accelerations of acc.csv were all zero: derived from the base velocity")
    if run.wrench_l is None or run.wrench_r is None:
        notes.append("foot F/T data incomplete: CoP uses the feet given")
    if run.clock_note:
        notes.append(run.clock_note)
    if run.chair_force is not None:
        notes.append(f"chair force {run.chair_alignment}")
    if run.ext_wrench is not None:
        notes.append(
            "ZMP of the contact wrench: gravito-inertial minus the external wrenches of "
            "ext_wrench.csv "
            f"({', '.join(dict.fromkeys(run.ext_wrench.sources))})"
        )
    return "; ".join(notes)


#: per-frame table format -> (file name, writer)
TABLE_FORMATS = {"csv": ("metrics.csv", write_metrics_csv),
                 "parquet": ("metrics.parquet", write_metrics_parquet)}


def write_run_outputs(result: RunResult, out_dir: str | Path, names: list[str] | None = None,
                      metrics_csv: bool = True, table_format: str = "csv") -> list[Path]:
    """Write one ``<pi>.yaml`` per PI (all, or those in ``names``) and, with ``metrics_csv``, the
    per-frame table (``metrics.csv``, or ``metrics.parquet`` for ``table_format="parquet"``) to
    ``out_dir``.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    selected = result.pis if names is None else {k: result.pis[k] for k in names if k in result.pis}
    paths = [write_pi(out_dir, name, doc) for name, doc in selected.items()]
    if metrics_csv:
        file_name, write_table = TABLE_FORMATS[table_format]
        paths.append(write_table(out_dir / file_name, result.table))
    return paths

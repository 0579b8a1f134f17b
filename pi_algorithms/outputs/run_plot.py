"""One picture of a run's balance: what ``pibench compute`` draws beside the PI files.

Left: the ZMP, CoP, capture point and FPE trajectories (world x-y, m) over the base of support at
the first frame. Right, over time (s): the four signed distances to the base of support (m, > 0
inside), the normalized centroidal angular momentum (1/s) and, when recorded, the chair force (N).

Long runs are reduced to what the figure can show before drawing: each time series to its minimum
and maximum per column of ``TIME_BINS`` (the envelope a line of every sample would paint), each
trajectory to the points that move to another cell of a ``TRAJECTORY_GRID`` x ``TRAJECTORY_GRID``
grid over its range. Legends sit at fixed places (no search over the data).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pi_algorithms.metrics.support import convex_hull_vertices
from pi_algorithms.model import SIDES

#: (metrics column prefix, legend label) of the points drawn over the base of support
POINTS = (("zmp", "ZMP"), ("cop", "CoP"), ("cp", "capture point"), ("fpe", "FPE"))
#: time bins of the series (> the ~800 pixel columns of a time axis at 110 dpi)
TIME_BINS = 2000
#: cells per axis of the grid a trajectory is thinned on (> the ~650 pixels of the x-y axes)
TRAJECTORY_GRID = 2000


def envelope(
    time: np.ndarray, values: np.ndarray, bins: int = TIME_BINS
) -> tuple[np.ndarray, np.ndarray]:
    """``(time, values)`` reduced to 2 points per bin of equal sample count: the bin's minimum at
    its first time and its maximum at its last time (NaN where the bin is all NaN). Series of at
    most ``2 * bins`` samples are returned as they are.
    """
    n = len(time)
    if n <= 2 * bins:
        return time, values
    starts = np.linspace(0, n, bins + 1).astype(np.intp)[:-1]
    ends = np.r_[starts[1:], n] - 1
    low, high = np.fmin.reduceat(values, starts), np.fmax.reduceat(values, starts)
    return (np.column_stack([time[starts], time[ends]]).ravel(),
            np.column_stack([low, high]).ravel())


def thin_trajectory(
    x: np.ndarray, y: np.ndarray, grid: int = TRAJECTORY_GRID
) -> tuple[np.ndarray, np.ndarray]:
    """The points of the path ``(x, y)`` that lie in another grid cell than the point before
    (cells: ``grid`` per axis over the finite range); NaN points are kept (they break the line).
    """
    finite = np.isfinite(x) & np.isfinite(y)
    if finite.sum() <= 2 * grid:
        return x, y
    cells = []
    for axis in (x, y):
        low, high = np.min(axis[finite]), np.max(axis[finite])
        cells.append(np.floor((axis - low) / max(high - low, 1e-12) * (grid - 1)))
    moved = np.ones(len(x), dtype=bool)
    moved[1:] = (cells[0][1:] != cells[0][:-1]) | (cells[1][1:] != cells[1][:-1])
    moved[-1] = True
    return x[moved | ~finite], y[moved | ~finite]


def support_polygon_at(result, frame: int) -> np.ndarray:
    """Convex hull (M, 2), m, world x-y, of the usable soles in contact at ``frame`` (both feet
    when the contact columns say neither), from the feet placements of the Pinocchio pass.
    """
    fq, robot, table = result.quantities, result.robot, result.metrics
    sides = [s for s in SIDES if bool(table[f"contact_{s}"].iloc[frame])] or list(SIDES)
    corners = [fq.foot_points(s, robot.bos_polygons[s])[frame] for s in sides]
    return convex_hull_vertices(np.vstack(corners)[:, :2])


def plot_run(result, path: str | Path) -> Path:
    """Write the PNG at ``path`` (matplotlib, Agg backend) and return its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table, time = result.metrics, result.metrics["time"].to_numpy()
    fig = plt.figure(figsize=(12, 6.5), layout="constrained")
    grid = fig.add_gridspec(3, 2, width_ratios=(1, 1.4))
    over_bos = fig.add_subplot(grid[:, 0])
    hull = support_polygon_at(result, 0)
    over_bos.fill(hull[:, 0], hull[:, 1], color="0.88", edgecolor="0.4",
                  label=f"base of support at t = {time[0]:.2f} s")
    for prefix, label in POINTS:
        over_bos.plot(
            *thin_trajectory(table[f"{prefix}_x"].to_numpy(), table[f"{prefix}_y"].to_numpy()),
            lw=1,
            label=label,
        )
    over_bos.set(xlabel="x [m]", ylabel="y [m]", aspect="equal", title="Trajectories over the BoS")
    over_bos.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3)

    distances = fig.add_subplot(grid[0, 1])
    for prefix, label in POINTS:
        distances.plot(*envelope(time, table[f"d_bos_{prefix}"].to_numpy()), lw=1, label=label)
    distances.axhline(0.0, color="k", lw=0.8)
    distances.set(ylabel="distance to BoS [m]", title="> 0 inside the base of support")
    distances.legend(fontsize=8, ncol=4, loc="upper right")

    momentum = fig.add_subplot(grid[1, 1], sharex=distances)
    for axis in "xyz":
        momentum.plot(
            *envelope(time, table[f"am_{axis}"].to_numpy()), lw=1, label=f"L{axis} / (m l²)"
        )
    momentum.set(ylabel="[1/s]")
    momentum.legend(fontsize=8, ncol=3, loc="upper right")

    chair = fig.add_subplot(grid[2, 1], sharex=distances)
    if "chair_force" in table and np.isfinite(table["chair_force"]).any():
        chair.plot(*envelope(time, table["chair_force"].to_numpy()), color="k", lw=1)
    else:
        chair.text(0.5, 0.5, "no chair force recorded", ha="center", va="center",
                   transform=chair.transAxes)
    chair.set(xlabel="time [s]", ylabel="chair force [N]")
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
